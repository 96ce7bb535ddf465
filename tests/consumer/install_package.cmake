# Makes an installed romface tree the way a user gets one, then moves it: the package tests'
# fixture (tests/CMakeLists.txt). Everything after it uses only the moved tree.
# Inputs: WORK_DIR; either BUILD_DIR (install that build) or PROJECT_DIR (configure and build the
#         project's runtime alone there, with CONFIGURE_ARGS, '|'-separated); EXPECT_FILES
#         ('|'-separated, relative to the prefix: each must be installed); EXPECT_VERSION (when
#         set, the installed bin/romface --version must print it, and romface_viewer --help
#         when it is installed).
# Result: WORK_DIR/moved is the install, first made in WORK_DIR/stage (which no longer exists).
file(REMOVE_RECURSE "${WORK_DIR}")
set(stage "${WORK_DIR}/stage")
set(moved "${WORK_DIR}/moved")

function(run what)
  execute_process(COMMAND ${ARGN} RESULT_VARIABLE rc OUTPUT_VARIABLE out ERROR_VARIABLE out)
  if(NOT rc EQUAL 0)
    message(FATAL_ERROR "${what} failed (${rc}):\n${out}")
  endif()
endfunction()

if(PROJECT_DIR)
  # A second build of the runtime alone (no tools, viewer or tests: it stays fast).
  string(REPLACE "|" ";" configure_args "${CONFIGURE_ARGS}")
  set(build "${WORK_DIR}/build")
  string(TIMESTAMP start "%s")
  run("configure" ${CMAKE_COMMAND} -S "${PROJECT_DIR}" -B "${build}" -DCMAKE_BUILD_TYPE=Release
      -DROMFACE_BUILD_TOOLS=OFF -DROMFACE_BUILD_SAMPLES=OFF -DROMFACE_BUILD_TESTS=OFF
      -DROMFACE_BUILD_BENCH=OFF ${configure_args})
  run("build" ${CMAKE_COMMAND} --build "${build}" --parallel 2)
  string(TIMESTAMP stop "%s")
  math(EXPR seconds "${stop} - ${start}")
  message("runtime-only build configured and built in ${seconds} s")
  set(BUILD_DIR "${build}")
endif()

run("install" ${CMAKE_COMMAND} --install "${BUILD_DIR}" --prefix "${stage}")
file(RENAME "${stage}" "${moved}")

file(GLOB_RECURSE installed LIST_DIRECTORIES false RELATIVE "${moved}" "${moved}/*")
list(SORT installed)
list(LENGTH installed count)
string(REPLACE ";" "\n  " listing "${installed}")
message("installed ${count} files:\n  ${listing}")
string(REPLACE "|" ";" expect_files "${EXPECT_FILES}")
foreach(f ${expect_files})
  if(NOT EXISTS "${moved}/${f}")
    message(FATAL_ERROR "the installed tree lacks ${f}")
  endif()
endforeach()

# Nothing installed may name the folder it was installed to (the tree has moved since).
file(GLOB_RECURSE text_files "${moved}/*.pc" "${moved}/*.cmake")
foreach(f ${text_files})
  file(READ "${f}" text)
  string(FIND "${text}" "${stage}" at)
  if(NOT at EQUAL -1)
    message(FATAL_ERROR "${f} names the install prefix ${stage}: it cannot be moved")
  endif()
endforeach()

# The installed programs run from the moved tree: romface --version, romface_viewer --help.
function(check_program program flag expected)
  execute_process(COMMAND "${moved}/bin/${program}" ${flag} RESULT_VARIABLE rc
                  OUTPUT_VARIABLE out ERROR_VARIABLE err)
  string(REGEX REPLACE "\n.*" "" first_line "${out}")
  message("installed ${program} ${flag}: ${first_line}")
  if(NOT rc EQUAL 0 OR NOT first_line STREQUAL "${expected}")
    message(FATAL_ERROR "the installed ${program} ${flag} exited ${rc} and printed "
                        "\"${first_line}\"${err}, not \"${expected}\"")
  endif()
endfunction()
if(EXPECT_VERSION)
  check_program(romface --version "romface ${EXPECT_VERSION}")
  if(EXISTS "${moved}/bin/romface_viewer")
    check_program(romface_viewer --help "romface_viewer (romface ${EXPECT_VERSION})")
  endif()
endif()
