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

# The documentation: README.md at most 200 lines (the rest lives in docs/), and every relative link
# and #anchor in README.md and docs/*.md pointing at a file and heading that exist. The checker
# itself is tested on fixtures with broken links (tests/data/docs-check).
add_test(NAME "docs: README.md is at most 200 lines and every link in it and docs/*.md holds"
  COMMAND ${CMAKE_COMMAND} -DSOURCE_DIR=${PROJECT_SOURCE_DIR}
    -P ${PROJECT_SOURCE_DIR}/cmake/check_docs.cmake)
add_test(NAME "docs: the link checker names each broken link's file, line and link"
  COMMAND ${CMAKE_COMMAND} -DCHECKER=${PROJECT_SOURCE_DIR}/cmake/check_docs.cmake
    -DFIXTURES=${ROMFACE_TEST_DATA_DIR}/docs-check -DWORK_DIR=${CMAKE_CURRENT_BINARY_DIR}/tmp/docs-check
    -P ${CMAKE_CURRENT_SOURCE_DIR}/docs/check_docs_fixtures.cmake)

# No product function over 120 lines unless a comment above it says why (// romface:
# long-function: <why>); Universal Ctags measures them (`sh cmake/bootstrap.sh test` installs it).
# The check is itself checked on two fixture trees: over/ (a 121-line function with a lambda, a C
# one, a class member in a header, a marker a blank line away; a 120-line one not named) and
# within/ (120 lines; over it with a reason, listed).
find_program(ROMFACE_CTAGS NAMES ctags-universal universal-ctags ctags)
set(function_length_check ${CMAKE_COMMAND} -DCTAGS=${ROMFACE_CTAGS})
set(function_length_fixtures ${CMAKE_CURRENT_SOURCE_DIR}/data/function-length)
add_test(NAME "function length: no product function over 120 lines"
  COMMAND ${function_length_check} -DSOURCE_DIR=${PROJECT_SOURCE_DIR}
    -P ${PROJECT_SOURCE_DIR}/cmake/check_function_length.cmake)
add_test(NAME "function length: the check fails naming each function over 120 lines"
  COMMAND ${CMAKE_COMMAND}
    "-DCOMMAND=${CMAKE_COMMAND};-DCTAGS=${ROMFACE_CTAGS};-DSOURCE_DIR=${function_length_fixtures}/over;-P;${PROJECT_SOURCE_DIR}/cmake/check_function_length.cmake"
    "-DEXPECT=4 product functions are over 120 lines:[\r\n ]+editor_tools/over.cpp:5: long_steps, 121 lines[\r\n ]+editor_tools/over.cpp:251: parted, 150 lines[\r\n ]+runtime/over.c:4: c_steps, 125 lines[\r\n ]+samples/viewer/over.h:8: Panel::draw, 122 lines[\r\n ]+split each"
    -P ${CMAKE_CURRENT_SOURCE_DIR}/samples/expect_failure.cmake)
add_test(NAME "function length: the check passes 120 lines and lists a longer one with its reason"
  COMMAND ${function_length_check} -DSOURCE_DIR=${function_length_fixtures}/within
    -P ${PROJECT_SOURCE_DIR}/cmake/check_function_length.cmake)
set_tests_properties(
  "function length: the check passes 120 lines and lists a longer one with its reason"
  PROPERTIES PASS_REGULAR_EXPRESSION
  "with a reason given \\(// romface: long-function:\\), 1:[\r\n ]+editor_tools/within.cpp:128: exempt_long, 130 lines: one table, row by row, reads best whole[\r\n ]+-- 3 functions in 2 product files: none over 120 lines but the 1 listed above")

# The JSON Schemas against ajv (strict) and the loaders (tests/schema/CMakeLists.txt).
add_subdirectory(schema)

if(EXISTS "${CMAKE_CURRENT_SOURCE_DIR}/tools/CMakeLists.txt" AND TARGET romface_tools_core)
  add_subdirectory(tools)
endif()
if(EXISTS "${CMAKE_CURRENT_SOURCE_DIR}/samples/CMakeLists.txt" AND ROMFACE_BUILD_SAMPLES)
  add_subdirectory(samples)
endif()
if(ROMFACE_PYTHON_MODULE)
  add_subdirectory(python)
  add_subdirectory(blender)
endif()

include(${CMAKE_CURRENT_SOURCE_DIR}/consumer/package_tests.cmake)
