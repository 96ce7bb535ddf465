# The `romface` command-line tool: one executable, one file per subcommand (cmd_*.cpp), each
# registering itself with the command registry (command.h).
find_package(CLI11 REQUIRED)
find_package(nlohmann_json 3.9 REQUIRED)
file(GLOB ROMFACE_CLI_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
add_executable(romface_cli ${ROMFACE_CLI_SOURCES})
set_target_properties(romface_cli PROPERTIES OUTPUT_NAME romface)
target_include_directories(romface_cli PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(romface_cli PRIVATE romface_tools_core romface_gltf romface::runtime
                      CLI11::CLI11 nlohmann_json::nlohmann_json)
romface_target_warnings(romface_cli)
# A static C++ runtime: the tool's only shared libraries are then libc, libm and libstb (each
# shared library costs start-up time: loading, relocations, page faults; ~2 ms per process on a
# VM, where the tools run in pipelines of many short processes).
if(CMAKE_CXX_COMPILER_ID STREQUAL "GNU" OR CMAKE_CXX_COMPILER_ID MATCHES "Clang")
  target_link_options(romface_cli PRIVATE -static-libstdc++ -static-libgcc)
endif()
install(TARGETS romface_cli RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
