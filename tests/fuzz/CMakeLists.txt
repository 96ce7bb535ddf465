# libFuzzer targets, one per parser of untrusted bytes (each file's comment says what it checks):
#   fuzz_take            the runtime's .take loader (docs/take-format.md)
#   fuzz_json_loaders    the runtime's profile and mapping JSON loaders
#   fuzz_solve           the solver, fed fuzzed frames
#   fuzz_trc, fuzz_c3d   the tools' TRC and C3D readers
#   fuzz_natnet          NatNet packets and the NatNet client
#   fuzz_stream          romface's UDP stream packets and the stream receiver (docs/stream.md)
#   fuzz_gltf            the glTF model readers, GLB and .gltf JSON (mapping check/limits, bake,
#                        the viewer)
#   fuzz_profile_tools   the tools' readers of a profile's JSON: the cleaning block, the
#                        preparation JSON, what bake and report read (pipeline/profile_cleaning)
#   fuzz_mapping_tools   the tools' readers of a mapping's JSON: mapping check's lint, mapping
#                        limits (pipeline/clip_limits), bake's drives
#   fuzz_legacy_mapping  the thesis' legacy mapping importer (pipeline/legacy_mapping)
#   fuzz_mapping_document the tuning panel's mapping document: edits, undo, redo
#                        (pipeline/mapping_document)
# Not part of the top-level build or of the test command: the long fuzz run is one command,
#
#   sh tests/fuzz/run_all.sh SECONDS [JOBS]
#
# which installs clang-14 if missing, configures and builds this folder into build-fuzz, writes
# the seeds (make_seeds.sh: the files of tests/data and samples/data, the shared real TRC/C3D
# files when present, and what the seed programs natnet_seeds, stream_seeds, take_seeds and
# gltf_seeds write), runs every target for SECONDS (one at a time, nice -n 19; the cores are
# shared) and prints a table: target, executions, exec/s, crashes, corpus size. Corpora grow in
# build-fuzz/corpus/<target>; crashing inputs land in build-fuzz/crashes/<target>/ (rerun one
# with `./build-fuzz/fuzz_trc build-fuzz/crashes/trc/crash-<sha1>` and add it to the reader's
# tests). ROMFACE_FUZZ_TARGETS="trc gltf" picks targets, ROMFACE_FUZZ_RUNS=N stops each after N
# executions. By hand:
#
#   cmake -S tests/fuzz -B build-fuzz -DROMFACE_BUILD_FUZZERS=ON \
#         -DCMAKE_C_COMPILER=clang-14 -DCMAKE_CXX_COMPILER=clang++-14
#   cmake --build build-fuzz -j2 --target fuzz_all
#   ROMFACE_FUZZ_BUILD=build-fuzz sh tests/fuzz/make_seeds.sh build-fuzz/seeds
#   mkdir -p build-fuzz/corpus/trc
#   ./build-fuzz/fuzz_trc -dict=tests/fuzz/trc.dict -max_len=16384 -runs=10000000 \
#       build-fuzz/corpus/trc build-fuzz/seeds/trc
#
# (the first corpus directory receives new inputs; the seed directory is only read.)
# Configured on its own with clang, this folder builds the runtime and the tools' libraries (io,
# clean, glTF, pipeline; no CLI, viewer or tests) from the source tree above, instrumented with
# -fsanitize=fuzzer-no-link,address,undefined -fno-sanitize-recover=all -fno-omit-frame-pointer
# (targets: -fsanitize=fuzzer,address,undefined; ROMFACE_FUZZ_SANITIZERS changes the list).
# Speeds on this project's 2-core VM, one core each: docs/testing.md "Fuzzing".
# Added with add_subdirectory() from a project that already defines romface::runtime (and
# romface_tools_core, romface_pipeline for the tools' targets), it only defines the targets
# (instrument that project yourself with -fsanitize=fuzzer-no-link).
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
  # The tools' libraries (io, clean, glTF, pipeline; the CLI is configured, never built: the
  # project is added EXCLUDE_FROM_ALL, so only what the fuzzers link is built).
  set(ROMFACE_BUILD_TOOLS ON CACHE BOOL "" FORCE)
  set(ROMFACE_BUILD_SAMPLES OFF CACHE BOOL "" FORCE)
  set(ROMFACE_BUILD_TOOLS_CORE_ONLY OFF CACHE BOOL "" FORCE)
  set(ROMFACE_BUILD_BENCH OFF CACHE BOOL "" FORCE)
  # Other compilers' warnings in files under development must not stop a fuzz run.
  set(ROMFACE_WARNINGS_AS_ERRORS OFF CACHE BOOL "" FORCE)
  add_subdirectory(${CMAKE_CURRENT_SOURCE_DIR}/../.. romface EXCLUDE_FROM_ALL)
endif()

# romface_add_fuzzer(NAME LIBRARIES...): NAME from NAME.cpp, linked with libFuzzer's main.
function(romface_add_fuzzer name)
  add_executable(${name} ${name}.cpp)
  target_compile_features(${name} PRIVATE cxx_std_17)
  target_link_libraries(${name} PRIVATE ${ARGN})
  target_compile_definitions(${name} PRIVATE ROMFACE_FUZZ_SOURCE_DIR="${ROMFACE_FUZZ_SOURCE_DIR}")
  target_compile_options(${name} PRIVATE -fsanitize=fuzzer,${ROMFACE_FUZZ_SANITIZERS})
  target_link_options(${name} PRIVATE -fsanitize=fuzzer,${ROMFACE_FUZZ_SANITIZERS})
  set_property(GLOBAL APPEND PROPERTY ROMFACE_FUZZERS ${name})
endfunction()
get_filename_component(ROMFACE_FUZZ_SOURCE_DIR "${CMAKE_CURRENT_SOURCE_DIR}/../.." ABSOLUTE)

# The runtime's loaders and solver.
romface_add_fuzzer(fuzz_take romface::runtime)
romface_add_fuzzer(fuzz_json_loaders romface::runtime)
romface_add_fuzzer(fuzz_solve romface::runtime)

# The editor tools' readers (when the project defines romface_tools_core).
if(TARGET romface_tools_core)
  foreach(fuzzer fuzz_trc fuzz_c3d fuzz_natnet fuzz_stream)
    romface_add_fuzzer(${fuzzer} romface_tools_core)
  endforeach()
  # Seeds of fuzz_natnet and fuzz_stream (packets and datagram sequences) and fuzz_take (.take
  # files written from the project's small TRC files).
  foreach(seeds natnet_seeds stream_seeds take_seeds)
    add_executable(${seeds} ${seeds}.cpp)
    target_link_libraries(${seeds} PRIVATE romface_tools_core)
  endforeach()
endif()

# The glTF readers and the pipeline's JSON readers (when the project defines them).
if(TARGET romface_pipeline)
  romface_add_fuzzer(fuzz_gltf romface_gltf)
  romface_add_fuzzer(fuzz_profile_tools romface_pipeline)
  romface_add_fuzzer(fuzz_legacy_mapping romface_pipeline)
  romface_add_fuzzer(fuzz_mapping_document romface_pipeline)
  # `mapping check`'s engine lives with the CLI (editor_tools/cli/mapping_check.cpp).
  romface_add_fuzzer(fuzz_mapping_tools romface_pipeline romface_runtime_shared)
  target_sources(fuzz_mapping_tools PRIVATE ${ROMFACE_FUZZ_SOURCE_DIR}/editor_tools/cli/mapping_check.cpp)
  target_include_directories(fuzz_mapping_tools PRIVATE ${ROMFACE_FUZZ_SOURCE_DIR}/editor_tools/cli)
  add_executable(gltf_seeds gltf_seeds.cpp)
  target_compile_features(gltf_seeds PRIVATE cxx_std_17)
  target_link_libraries(gltf_seeds PRIVATE romface_gltf)
endif()

# fuzz_all: every fuzzer and seed writer (what run_all.sh builds).
get_property(romface_fuzzers GLOBAL PROPERTY ROMFACE_FUZZERS)
add_custom_target(fuzz_all)
add_dependencies(fuzz_all ${romface_fuzzers})
foreach(seeds natnet_seeds stream_seeds take_seeds gltf_seeds)
  if(TARGET ${seeds})
    add_dependencies(fuzz_all ${seeds})
  endif()
endforeach()
