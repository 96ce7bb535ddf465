cmake_minimum_required(VERSION 3.20)
project(romface VERSION 0.1.0 LANGUAGES C CXX
        DESCRIPTION "Drive bone-based faces from optical facial motion capture by range-of-motion matching")

set(CMAKE_C_STANDARD 99)
set(CMAKE_C_STANDARD_REQUIRED ON)
set(CMAKE_C_EXTENSIONS OFF)
set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)

if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()

option(ROMFACE_BUILD_TOOLS   "Build the romface command-line editor tools" ON)
option(ROMFACE_BUILD_SAMPLES "Build the sample host applications"         ON)
option(ROMFACE_BUILD_TESTS   "Build the test suite (Catch2 v2, CTest)"      ON)
option(ROMFACE_BUILD_BENCH   "Build the benchmarks (Google Benchmark)"      ON)
# The runtime as libromface.so (exporting only the C API) instead of libromface.a.
option(ROMFACE_BUILD_SHARED  "Build the runtime as a shared library" ${BUILD_SHARED_LIBS})
option(ROMFACE_WARNINGS_AS_ERRORS "Treat warnings in romface's own targets as errors" ON)
# Only the tools' core library (io + clean: the take readers, cleaning), none of the rest of
# editor_tools: no glTF, pipeline or CLI.
option(ROMFACE_BUILD_TOOLS_CORE_ONLY "Build only romface_tools_core of editor_tools" OFF)

# The sanitizer build (cmake/sanitize.cmake): every target with -fsanitize=<list>.
set(ROMFACE_SANITIZE "" CACHE STRING
    "Build every target with these sanitizers, e.g. address,undefined (empty: none)")

list(APPEND CMAKE_MODULE_PATH "${CMAKE_CURRENT_SOURCE_DIR}/cmake")
include(RomfaceWarnings)
include(sanitize)
include(GNUInstallDirs)

# Where the tests find the shared data set (read only by tests, never at run time).
set(ROMFACE_SHARED_DATA_DIR "${CMAKE_CURRENT_SOURCE_DIR}/../shared/data" CACHE PATH
    "Directory holding the shared reference data (tests only)")

# Installed programs find a shared runtime beside them ($ORIGIN/../lib), wherever the tree is.
if(ROMFACE_BUILD_SHARED AND NOT APPLE AND NOT IS_ABSOLUTE "${CMAKE_INSTALL_LIBDIR}")
  file(RELATIVE_PATH ROMFACE_BIN_TO_LIB "/${CMAKE_INSTALL_BINDIR}" "/${CMAKE_INSTALL_LIBDIR}")
  set(CMAKE_INSTALL_RPATH "$ORIGIN/${ROMFACE_BIN_TO_LIB}")
endif()

add_subdirectory(runtime)
if(ROMFACE_SANITIZE)
  romface_sanitize_link_interface(romface_runtime)  # consumers of the sanitized library
endif()

# The tools' libraries serve the samples too (TRC and glTF reading), so they build for either.
if((ROMFACE_BUILD_TOOLS OR ROMFACE_BUILD_SAMPLES OR ROMFACE_BUILD_TOOLS_CORE_ONLY) AND
   EXISTS "${CMAKE_CURRENT_SOURCE_DIR}/editor_tools/CMakeLists.txt")
  add_subdirectory(editor_tools)
endif()
if(ROMFACE_BUILD_SAMPLES AND EXISTS "${CMAKE_CURRENT_SOURCE_DIR}/samples/CMakeLists.txt")
  add_subdirectory(samples)
endif()
if(ROMFACE_BUILD_TESTS)
  enable_testing()
  add_subdirectory(tests)
endif()
if(ROMFACE_BUILD_BENCH AND EXISTS "${CMAKE_CURRENT_SOURCE_DIR}/bench/CMakeLists.txt")
  add_subdirectory(bench)
endif()

# ---- install: what the runtime installs (runtime/CMakeLists.txt), the tools and the viewer
# (their CMakeLists.txt), and here the documentation and the bundled sample data with its
# licence notes (the README's example and the demo run on it).
# share/doc/romface: README.md and docs/ (pages and images) as in the source tree, so its links
# hold.
install(FILES README.md DESTINATION ${CMAKE_INSTALL_DOCDIR})
install(DIRECTORY docs/ DESTINATION ${CMAKE_INSTALL_DOCDIR}/docs FILES_MATCHING PATTERN "*.md"
        PATTERN "*.png")
if(ROMFACE_BUILD_TOOLS OR ROMFACE_BUILD_SAMPLES)
  install(DIRECTORY samples/data/ DESTINATION ${CMAKE_INSTALL_DATADIR}/romface/samples)
endif()
