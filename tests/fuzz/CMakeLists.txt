# libFuzzer target for the .take loader. Not part of the top-level build: configure this folder
# on its own with clang, and it builds the runtime (instrumented) from the source tree above:
#
#   cmake -S tests/fuzz -B build-fuzz -DROMFACE_BUILD_FUZZERS=ON \
#         -DCMAKE_C_COMPILER=clang-14 -DCMAKE_CXX_COMPILER=clang++-14
#   cmake --build build-fuzz -j2 --target fuzz_take
#   mkdir -p corpus && ./build-fuzz/fuzz_take -dict=tests/fuzz/take.dict -max_total_time=120 corpus
#
# Seeds: any .take file (the test suite leaves some under <build>/tests/tmp/take_*/).
# Added with add_subdirectory() from a project that already defines romface::runtime, it only
# defines the target (instrument that project yourself with -fsanitize=fuzzer-no-link).
cmake_minimum_required(VERSION 3.20)

if(CMAKE_SOURCE_DIR STREQUAL CMAKE_CURRENT_SOURCE_DIR)
  project(romface_fuzz LANGUAGES C CXX)
  set(ROMFACE_FUZZ_STANDALONE ON)
endif()

option(ROMFACE_BUILD_FUZZERS "Build the libFuzzer targets (clang only)" OFF)
if(NOT ROMFACE_BUILD_FUZZERS)
  return()
endif()
if(NOT CMAKE_CXX_COMPILER_ID MATCHES "Clang")
  message(WARNING "ROMFACE_BUILD_FUZZERS needs clang (libFuzzer); fuzzers not built with "
                  "${CMAKE_CXX_COMPILER_ID}")
  return()
endif()

set(ROMFACE_FUZZ_SANITIZERS "address,undefined" CACHE STRING
    "Sanitizers for the fuzz build (besides fuzzer)")

if(ROMFACE_FUZZ_STANDALONE)
  if(NOT CMAKE_BUILD_TYPE)
    set(CMAKE_BUILD_TYPE RelWithDebInfo CACHE STRING "Build type" FORCE)
  endif()
  # Instrument everything built below, the runtime included, for coverage and the sanitizers.
  add_compile_options(-fsanitize=fuzzer-no-link,${ROMFACE_FUZZ_SANITIZERS}
                      -fno-sanitize-recover=all -fno-omit-frame-pointer)
  add_link_options(-fsanitize=${ROMFACE_FUZZ_SANITIZERS})
  set(ROMFACE_BUILD_TESTS OFF CACHE BOOL "" FORCE)
  set(ROMFACE_BUILD_TOOLS OFF CACHE BOOL "" FORCE)
  set(ROMFACE_BUILD_SAMPLES OFF CACHE BOOL "" FORCE)
  set(ROMFACE_BUILD_BENCH OFF CACHE BOOL "" FORCE)
  # Other compilers' warnings in files under development must not stop a fuzz run.
  set(ROMFACE_WARNINGS_AS_ERRORS OFF CACHE BOOL "" FORCE)
  add_subdirectory(${CMAKE_CURRENT_SOURCE_DIR}/../.. romface EXCLUDE_FROM_ALL)
endif()

add_executable(fuzz_take fuzz_take.cpp)
target_link_libraries(fuzz_take PRIVATE romface::runtime)
target_compile_options(fuzz_take PRIVATE -fsanitize=fuzzer,${ROMFACE_FUZZ_SANITIZERS})
target_link_options(fuzz_take PRIVATE -fsanitize=fuzzer,${ROMFACE_FUZZ_SANITIZERS})

foreach(fuzzer fuzz_json_loaders fuzz_solve)
  add_executable(${fuzzer} ${fuzzer}.cpp)
  target_link_libraries(${fuzzer} PRIVATE romface::runtime)
  target_compile_options(${fuzzer} PRIVATE -fsanitize=fuzzer,${ROMFACE_FUZZ_SANITIZERS})
  target_link_options(${fuzzer} PRIVATE -fsanitize=fuzzer,${ROMFACE_FUZZ_SANITIZERS})
endforeach()
