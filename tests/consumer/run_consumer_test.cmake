# Installs the build tree to a temporary prefix, configures a C consumer against it with
# find_package(romface CONFIG), builds it and runs it. Also checks the pkg-config file.
# Inputs: BUILD_DIR, SOURCE_DIR, WORK_DIR, CONSUMER_SOURCE, CONSUMER_ARGS (optional)
file(REMOVE_RECURSE "${WORK_DIR}")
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
