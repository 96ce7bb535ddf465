# The sanitizer build: -DROMFACE_SANITIZE=address,undefined (any list -fsanitize= takes) compiles
# and links every target of the build (runtime, tools, viewer, tests, benchmarks) with
#   -fsanitize=<list> -fno-sanitize-recover=all -fno-omit-frame-pointer
# plus -fsanitize=float-cast-overflow with GCC when the list has "undefined" (GCC's undefined
# leaves it out; clang's includes it). Any report aborts the process, so a test that trips one
# fails. The whole CTest suite passes in this build (`sh cmake/bootstrap.sh test` runs it too
# with ROMFACE_CI_SANITIZE=1, in build-sanitize); docs/testing.md "Sanitizers" says which
# tests behave differently under it (the Xvfb renders: no leak check, tests/samples/CMakeLists.txt).
if(NOT ROMFACE_SANITIZE)
  return()
endif()
if(NOT CMAKE_CXX_COMPILER_ID MATCHES "GNU|Clang")
  message(FATAL_ERROR "ROMFACE_SANITIZE needs GCC or clang (not ${CMAKE_CXX_COMPILER_ID})")
endif()
if(NOT ROMFACE_SANITIZE MATCHES "^[a-z,-]+$")
  message(FATAL_ERROR "ROMFACE_SANITIZE=${ROMFACE_SANITIZE}: expected a list such as "
                      "address,undefined")
endif()
set(ROMFACE_SANITIZE_FLAGS -fsanitize=${ROMFACE_SANITIZE} -fno-sanitize-recover=all
    -fno-omit-frame-pointer)
if(CMAKE_CXX_COMPILER_ID STREQUAL "GNU" AND ROMFACE_SANITIZE MATCHES "(^|,)undefined(,|$)")
  list(APPEND ROMFACE_SANITIZE_FLAGS -fsanitize=float-cast-overflow)
endif()
# GCC's -Wmaybe-uninitialized sees phantom temporaries in the instrumented code (e.g. "'k.90' may
# be used uninitialized" for a loop counter in pipeline/legacy_mapping.cpp): with -Werror, off.
if(CMAKE_CXX_COMPILER_ID STREQUAL "GNU")
  add_compile_options(-Wno-maybe-uninitialized)
endif()
add_compile_options(${ROMFACE_SANITIZE_FLAGS})
add_link_options(${ROMFACE_SANITIZE_FLAGS})
# The sanitizers' runtimes are shared libraries: no static `romface` tool.
set(ROMFACE_STATIC_TOOLS OFF CACHE BOOL "Link the romface tool statically" FORCE)
message(STATUS "romface: sanitizers ${ROMFACE_SANITIZE} (${ROMFACE_SANITIZE_FLAGS})")

# A program that links the sanitized library (the installed package's consumers, the tests'
# consumer builds) needs the sanitizers' runtimes: romface_sanitize_link_interface(TARGET) puts
# the flags in TARGET's link interface, exported with it.
function(romface_sanitize_link_interface target)
  target_link_options(${target} INTERFACE ${ROMFACE_SANITIZE_FLAGS})
endfunction()
