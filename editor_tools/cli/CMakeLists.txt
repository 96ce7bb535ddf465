# The `romface` command-line tool: one executable, one file per subcommand (cmd_*.cpp), each
# registering itself with the command registry (command.h).
find_package(CLI11 REQUIRED)
find_package(nlohmann_json 3.9 REQUIRED)
file(GLOB ROMFACE_CLI_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
add_executable(romface_cli ${ROMFACE_CLI_SOURCES})
set_target_properties(romface_cli PROPERTIES OUTPUT_NAME romface)
target_include_directories(romface_cli PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(romface_cli PRIVATE romface_pipeline romface::runtime
                      romface_runtime_shared CLI11::CLI11 nlohmann_json::nlohmann_json)
romface_target_warnings(romface_cli)
# A static executable: `romface` runs in pipelines of many short processes, and every shared
# library costs start-up time (loading, relocations, page faults: ~2 ms per process measured on
# this project's VM). Needs static libc/libstdc++ (Debian: libc6-dev, libstdc++-12-dev) and is
# off under sanitizers (they need the shared runtime) and with a shared romface runtime
# (ROMFACE_BUILD_SHARED); the fallback is a static C++ runtime only (with a static romface runtime).
include(CheckCXXSourceCompiles)
set(ROMFACE_STATIC_TOOLS_DEFAULT OFF)
if(CMAKE_SYSTEM_NAME STREQUAL "Linux" AND (CMAKE_CXX_COMPILER_ID STREQUAL "GNU" OR
   CMAKE_CXX_COMPILER_ID MATCHES "Clang") AND NOT CMAKE_CXX_FLAGS MATCHES "-fsanitize" AND
   ROMFACE_STB_STATIC_LIBRARY AND NOT ROMFACE_BUILD_SHARED)
  set(CMAKE_REQUIRED_LINK_OPTIONS -static -pthread)
  check_cxx_source_compiles("#include <thread>\nint main() { std::thread t([] {}); t.join(); }"
                            ROMFACE_CAN_LINK_STATIC)
  unset(CMAKE_REQUIRED_LINK_OPTIONS)
  set(ROMFACE_STATIC_TOOLS_DEFAULT ${ROMFACE_CAN_LINK_STATIC})
endif()
option(ROMFACE_STATIC_TOOLS "Link the romface tool statically" ${ROMFACE_STATIC_TOOLS_DEFAULT})
if(ROMFACE_STATIC_TOOLS AND ROMFACE_BUILD_SHARED)
  message(FATAL_ERROR "ROMFACE_STATIC_TOOLS links the tool statically: it needs the static runtime "
                      "(ROMFACE_BUILD_SHARED=OFF); configure with -DROMFACE_STATIC_TOOLS=OFF")
elseif(ROMFACE_STATIC_TOOLS)
  target_link_options(romface_cli PRIVATE -static -pthread)
elseif(NOT ROMFACE_BUILD_SHARED AND (CMAKE_CXX_COMPILER_ID STREQUAL "GNU" OR
                                      CMAKE_CXX_COMPILER_ID MATCHES "Clang"))
  target_link_options(romface_cli PRIVATE -static-libstdc++ -static-libgcc)
endif()
install(TARGETS romface_cli RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
