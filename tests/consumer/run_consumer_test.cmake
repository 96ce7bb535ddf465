# Installs the build tree to a temporary prefix, configures a C consumer against it with
# find_package(romface CONFIG), builds it and runs it. Also checks the pkg-config file.
# Inputs: BUILD_DIR, SOURCE_DIR, WORK_DIR, CONSUMER_SOURCE, CONSUMER_ARGS (optional),
#         EXPECT_REGEX (optional: the consumer's output must match it).
# CONSUMER_SOURCE may be README.md: its first ```c block is the program (the README's example).
file(REMOVE_RECURSE "${WORK_DIR}")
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
set(prefix "${WORK_DIR}/prefix")
execute_process(COMMAND ${CMAKE_COMMAND} --install "${BUILD_DIR}" --prefix "${prefix}"
                RESULT_VARIABLE rc OUTPUT_QUIET)
if(NOT rc EQUAL 0)
  message(FATAL_ERROR "install failed: ${rc}")
endif()
foreach(f include/romface/romface.h include/romface/romface.profile.schema.json
          include/romface/romface.mapping.schema.json)
  if(NOT EXISTS "${prefix}/${f}")
    message(FATAL_ERROR "installed tree lacks ${f}")
  endif()
endforeach()
file(GLOB pc "${prefix}/lib*/pkgconfig/romface.pc" "${prefix}/lib/*/pkgconfig/romface.pc")
if(NOT pc)
  message(FATAL_ERROR "installed tree lacks romface.pc")
endif()
execute_process(COMMAND ${CMAKE_COMMAND} -S "${SOURCE_DIR}" -B "${WORK_DIR}/build"
                        -DCMAKE_PREFIX_PATH=${prefix} -DCMAKE_BUILD_TYPE=Release
                        -DROMFACE_CONSUMER_SOURCE=${CONSUMER_SOURCE}
                RESULT_VARIABLE rc)
if(NOT rc EQUAL 0)
  message(FATAL_ERROR "consumer configure failed: ${rc}")
endif()
execute_process(COMMAND ${CMAKE_COMMAND} --build "${WORK_DIR}/build" RESULT_VARIABLE rc)
if(NOT rc EQUAL 0)
  message(FATAL_ERROR "consumer build failed: ${rc}")
endif()
separate_arguments(args UNIX_COMMAND "${CONSUMER_ARGS}")
execute_process(COMMAND "${WORK_DIR}/build/consumer" ${args} RESULT_VARIABLE rc
                OUTPUT_VARIABLE out ERROR_VARIABLE err)
message("${out}${err}")
if(NOT rc EQUAL 0)
  message(FATAL_ERROR "consumer exited with ${rc}")
endif()
if(EXPECT_REGEX AND NOT out MATCHES "${EXPECT_REGEX}")
  message(FATAL_ERROR "consumer output does not match ${EXPECT_REGEX}")
endif()
