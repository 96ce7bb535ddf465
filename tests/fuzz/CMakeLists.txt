# libFuzzer targets: the .take loader (fuzz_take), the runtime's JSON loaders and solve, and the
# editor tools' TRC and C3D readers (fuzz_trc, fuzz_c3d). Not part of the top-level build:
# configure this folder on its own with clang; it builds the runtime and the tools' core library
# (romface_tools_core only: no CLI, glTF or tests) from the source tree above, instrumented with
# -fsanitize=fuzzer-no-link,address,undefined -fno-sanitize-recover=all -fno-omit-frame-pointer
# (targets: -fsanitize=fuzzer,address,undefined; ROMFACE_FUZZ_SANITIZERS changes the list):
#
#   cmake -S tests/fuzz -B build-fuzz -DROMFACE_BUILD_FUZZERS=ON \
#         -DCMAKE_C_COMPILER=clang-14 -DCMAKE_CXX_COMPILER=clang++-14
#   cmake --build build-fuzz -j2 --target fuzz_take fuzz_trc fuzz_c3d fuzz_natnet natnet_seeds
#
#   mkdir -p corpus && ./build-fuzz/fuzz_take -dict=tests/fuzz/take.dict -max_total_time=120 corpus
#
#   sh tests/fuzz/make_seeds.sh build-fuzz/seeds      # seeds from the real TRC and C3D files
#   mkdir -p build-fuzz/corpus-trc build-fuzz/corpus-c3d
#   (cd build-fuzz && nohup ./fuzz_trc -dict=../tests/fuzz/trc.dict -max_len=16384 -runs=10000000 \
#       -print_final_stats=1 corpus-trc seeds/trc > fuzz_trc.log 2>&1 &)
#   (cd build-fuzz && nohup ./fuzz_c3d -max_len=40000 -runs=10000000 -print_final_stats=1 \
#       corpus-c3d seeds/c3d > fuzz_c3d.log 2>&1 &)
#   mkdir -p build-fuzz/seeds/natnet build-fuzz/corpus-natnet
#   ./build-fuzz/natnet_seeds build-fuzz/seeds/natnet
#   (cd build-fuzz && nohup ./fuzz_natnet -max_len=4096 -runs=10000000 -print_final_stats=1 \
#       corpus-natnet seeds/natnet > fuzz_natnet.log 2>&1 &)
#
# (the first corpus directory receives new inputs; the seed directory is only read. One process
# (fuzz_trc runs a 2-thread pool inside); the machine's cores are shared, so no -jobs/-workers
# above 1. fuzz_trc does ~3,500 runs/s on one core of this VM: 10M runs in about an hour;
# fuzz_c3d ~1,300-2,600 runs/s (the header and parameters of every seed are in its first 40 kB):
# 10M runs in 1-2 hours.)
#
# Seeds: fuzz_take: any .take file (the test suite leaves some under <build>/tests/tmp/take_*/);
# fuzz_trc/fuzz_c3d: make_seeds.sh copies ../shared/data/real-marker-files/{trc,c3d} (and the
# project's own TRC test files). A crash writes crash-<sha1> in the working directory: rerun it
# with `./build-fuzz/fuzz_trc crash-<sha1>` and add it to the reader's tests.
# Added with add_subdirectory() from a project that already defines romface::runtime (and
# romface_tools_core for fuzz_trc/fuzz_c3d), it only defines the targets (instrument that
# project yourself with -fsanitize=fuzzer-no-link).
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
  set(ROMFACE_BUILD_TOOLS_CORE_ONLY ON CACHE BOOL "" FORCE)  # romface_tools_core for fuzz_trc/c3d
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

# The editor tools' readers (when the project defines romface_tools_core).
if(TARGET romface_tools_core)
  foreach(fuzzer fuzz_trc fuzz_c3d fuzz_natnet)
    add_executable(${fuzzer} ${fuzzer}.cpp)
    target_link_libraries(${fuzzer} PRIVATE romface_tools_core)
    target_compile_options(${fuzzer} PRIVATE -fsanitize=fuzzer,${ROMFACE_FUZZ_SANITIZERS})
    target_link_options(${fuzzer} PRIVATE -fsanitize=fuzzer,${ROMFACE_FUZZ_SANITIZERS})
  endforeach()
  # fuzz_natnet's seeds (frames, models and datagram sequences of every bitstream version).
  add_executable(natnet_seeds natnet_seeds.cpp)
  target_link_libraries(natnet_seeds PRIVATE romface_tools_core)
endif()
