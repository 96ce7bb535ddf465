# Builds a C consumer against an installed (and moved) romface tree, as a user would, and runs it.
# Inputs: PREFIX (the installed tree: install_package.cmake's WORK_DIR/moved), LIBDIR (relative),
#         MODE (cmake: find_package(romface CONFIG), the project in SOURCE_DIR; pkg-config:
#         C_COMPILER SOURCE -o consumer $(PKG_CONFIG --cflags --libs romface)), LINKAGE (static
#         or shared: what the consumer must link, checked with READELF), WORK_DIR,
#         CONSUMER_SOURCE, CONSUMER_ARGS (optional), EXPECT_EXIT (default 0), EXPECT_REGEX or
#         EXPECT_OUTPUT (optional: the output, stdout then stderr, must match it / be it),
#         CONSUMER_FLAGS (optional: compile and link flags, e.g. the sanitizers of the library).
# CONSUMER_SOURCE may be README.md: its first ```c block is the program (the README's example).
file(REMOVE_RECURSE "${WORK_DIR}")
file(MAKE_DIRECTORY "${WORK_DIR}")
if(CONSUMER_SOURCE MATCHES "README\\.md$")
  file(READ "${CONSUMER_SOURCE}" readme)
  string(FIND "${readme}" "```c\n" start)
  if(start EQUAL -1)
    message(FATAL_ERROR "README.md has no ```c block")
  endif()
  math(EXPR start "${start} + 5")
  string(SUBSTRING "${readme}" ${start} -1 rest)
  string(FIND "${rest}" "```" stop)
  string(SUBSTRING "${rest}" 0 ${stop} example)
  file(WRITE "${WORK_DIR}/readme_example.c" "${example}")
  set(CONSUMER_SOURCE "${WORK_DIR}/readme_example.c")
endif()
if(NOT EXISTS "${PREFIX}/include/romface/romface.h")
  message(FATAL_ERROR "no installed romface in ${PREFIX} (the install fixture failed?)")
endif()

set(consumer "${WORK_DIR}/consumer")
if(MODE STREQUAL "cmake")
  execute_process(COMMAND ${CMAKE_COMMAND} -S "${SOURCE_DIR}" -B "${WORK_DIR}/build"
                          -DCMAKE_PREFIX_PATH=${PREFIX} -DCMAKE_BUILD_TYPE=Release
                          -DCMAKE_C_COMPILER=${C_COMPILER} "-DCMAKE_C_FLAGS=${CONSUMER_FLAGS}"
                          -DROMFACE_CONSUMER_SOURCE=${CONSUMER_SOURCE}
                  RESULT_VARIABLE rc)
  if(NOT rc EQUAL 0)
    message(FATAL_ERROR "consumer configure failed: ${rc}")
  endif()
  execute_process(COMMAND ${CMAKE_COMMAND} --build "${WORK_DIR}/build" RESULT_VARIABLE rc)
  if(NOT rc EQUAL 0)
    message(FATAL_ERROR "consumer build failed: ${rc}")
  endif()
  set(consumer "${WORK_DIR}/build/consumer")
elseif(MODE STREQUAL "pkg-config")
  set(ENV{PKG_CONFIG_PATH} "${PREFIX}/${LIBDIR}/pkgconfig")
  execute_process(COMMAND ${PKG_CONFIG} --cflags --libs romface RESULT_VARIABLE rc
                  OUTPUT_VARIABLE flags ERROR_VARIABLE err OUTPUT_STRIP_TRAILING_WHITESPACE)
  message("pkg-config --cflags --libs romface: ${flags}")
  if(NOT rc EQUAL 0)
    message(FATAL_ERROR "pkg-config --cflags --libs romface failed (${rc}): ${err}")
  endif()
  separate_arguments(flags UNIX_COMMAND "${flags}")
  separate_arguments(extra UNIX_COMMAND "${CONSUMER_FLAGS}")
  execute_process(COMMAND ${C_COMPILER} -std=c99 -Wall -Wextra -Werror ${extra}
                          "${CONSUMER_SOURCE}" -o "${consumer}" ${flags}
                  RESULT_VARIABLE rc OUTPUT_VARIABLE out ERROR_VARIABLE out)
  if(NOT rc EQUAL 0)
    message(FATAL_ERROR "cc ${CONSUMER_SOURCE} $(pkg-config --cflags --libs romface) failed:\n"
                        "${out}")
  endif()
  # Plain -L -lromface, no rpath: the loader is told where the moved library is, as a user would.
  set(ENV{LD_LIBRARY_PATH} "${PREFIX}/${LIBDIR}")
else()
  message(FATAL_ERROR "MODE must be cmake or pkg-config, not \"${MODE}\"")
endif()

# A static install links the runtime in; a shared one needs libromface by its SONAME.
execute_process(COMMAND ${READELF} -d "${consumer}" OUTPUT_VARIABLE dynamic RESULT_VARIABLE rc)
string(REGEX MATCH "\\(NEEDED\\)[^\n]*libromface[^\n]*" needed "${dynamic}")
if(LINKAGE STREQUAL "shared" AND NOT needed MATCHES "\\[libromface\\.so\\.0\\]")
  message(FATAL_ERROR "the consumer does not need libromface.so.0: \"${needed}\"")
elseif(LINKAGE STREQUAL "static" AND needed)
  message(FATAL_ERROR "a consumer of the static runtime needs a shared one: \"${needed}\"")
endif()

separate_arguments(args UNIX_COMMAND "${CONSUMER_ARGS}")
execute_process(COMMAND "${consumer}" ${args} RESULT_VARIABLE rc OUTPUT_VARIABLE out
                ERROR_VARIABLE err)
message("${out}${err}")
if(NOT DEFINED EXPECT_EXIT)
  set(EXPECT_EXIT 0)
endif()
if(NOT rc STREQUAL "${EXPECT_EXIT}")
  message(FATAL_ERROR "consumer exited with ${rc}, not ${EXPECT_EXIT}")
endif()
if(EXPECT_REGEX AND NOT "${out}${err}" MATCHES "${EXPECT_REGEX}")
  message(FATAL_ERROR "consumer output does not match ${EXPECT_REGEX}")
endif()
if(EXPECT_OUTPUT AND NOT "${out}${err}" STREQUAL "${EXPECT_OUTPUT}")
  message(FATAL_ERROR "consumer output is not \"${EXPECT_OUTPUT}\"")
endif()
