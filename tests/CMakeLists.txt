# romface test suite: Catch2 v2 executables registered with CTest, plus compile and package tests.
find_package(Catch2 2 REQUIRED)
include(Catch)

set(ROMFACE_TEST_DATA_DIR "${CMAKE_CURRENT_SOURCE_DIR}/data")
set(ROMFACE_SAMPLE_DATA_DIR "${PROJECT_SOURCE_DIR}/samples/data")

add_library(romface_test_main STATIC test_main.cpp)
target_link_libraries(romface_test_main PUBLIC Catch2::Catch2)
target_compile_definitions(romface_test_main PUBLIC
  ROMFACE_TEST_DATA_DIR="${ROMFACE_TEST_DATA_DIR}"
  ROMFACE_SAMPLE_DATA_DIR="${ROMFACE_SAMPLE_DATA_DIR}"
  ROMFACE_TEST_TMP_DIR="${CMAKE_CURRENT_BINARY_DIR}/tmp"
  ROMFACE_SHARED_DATA_DIR="${ROMFACE_SHARED_DATA_DIR}")
file(MAKE_DIRECTORY "${CMAKE_CURRENT_BINARY_DIR}/tmp")
if(NOT IS_DIRECTORY "${ROMFACE_SHARED_DATA_DIR}/real-marker-files")
  message(STATUS "romface: no shared data set at ${ROMFACE_SHARED_DATA_DIR}: the tests of the "
                 "real marker files will report Skipped (set ROMFACE_SHARED_DATA_DIR to run them)")
endif()

# Runtime tests: every file tests/runtime/*.cpp is one Catch2 executable.
file(GLOB ROMFACE_RUNTIME_TESTS CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/runtime/*.cpp)
find_package(glm REQUIRED)
find_package(nlohmann_json 3.9 REQUIRED)
foreach(src ${ROMFACE_RUNTIME_TESTS})
  get_filename_component(name ${src} NAME_WE)
  add_executable(${name} ${src})
  target_link_libraries(${name} PRIVATE romface_test_main romface::runtime glm::glm
                        nlohmann_json::nlohmann_json)
  target_include_directories(${name} PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/support)
  romface_target_warnings(${name})
  catch_discover_tests(${name} TEST_PREFIX "${name}: ")
endforeach()

# The public header compiles alone as strict C99 and as C++.
add_executable(header_compiles_as_c99 compile/header_c99.c)
target_include_directories(header_compiles_as_c99 PRIVATE ${PROJECT_SOURCE_DIR}/runtime/include)
target_compile_options(header_compiles_as_c99 PRIVATE -std=c99 -pedantic -Wall -Wextra -Werror)
target_link_libraries(header_compiles_as_c99 PRIVATE romface::runtime)
set_target_properties(header_compiles_as_c99 PROPERTIES C_EXTENSIONS OFF)
add_test(NAME "header: compiles alone as C99 and runs" COMMAND header_compiles_as_c99)
add_executable(header_compiles_as_cxx compile/header_cxx.cpp)
target_compile_options(header_compiles_as_cxx PRIVATE -pedantic -Wall -Wextra -Werror)
target_link_libraries(header_compiles_as_cxx PRIVATE romface::runtime)
add_test(NAME "header: compiles alone as C++ and runs" COMMAND header_compiles_as_cxx)

# Product code (runtime/, editor_tools/, samples/viewer/) follows .clang-format (clang-format-14;
# `sh cmake/bootstrap.sh test` installs it). Fix with `sh cmake/format.sh`.
find_program(ROMFACE_CLANG_FORMAT NAMES clang-format-14)
add_test(NAME "format: product code follows .clang-format"
  COMMAND ${CMAKE_COMMAND} -DCLANG_FORMAT=${ROMFACE_CLANG_FORMAT} -DSOURCE_DIR=${PROJECT_SOURCE_DIR}
    -P ${PROJECT_SOURCE_DIR}/cmake/check_format.cmake)

# The JSON Schemas against ajv (strict) and the loaders (tests/schema/CMakeLists.txt).
add_subdirectory(schema)

if(EXISTS "${CMAKE_CURRENT_SOURCE_DIR}/tools/CMakeLists.txt" AND TARGET romface_tools_core)
  add_subdirectory(tools)
endif()
if(EXISTS "${CMAKE_CURRENT_SOURCE_DIR}/samples/CMakeLists.txt" AND ROMFACE_BUILD_SAMPLES)
  add_subdirectory(samples)
endif()

include(${CMAKE_CURRENT_SOURCE_DIR}/consumer/package_tests.cmake)
