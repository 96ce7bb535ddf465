# Runs COMMAND (a ;-list) and requires exit code 1 and stderr matching EXPECT (a regex).
# cmake -DCOMMAND=... -DEXPECT=... -P expect_failure.cmake
execute_process(COMMAND ${COMMAND} RESULT_VARIABLE rc OUTPUT_VARIABLE out ERROR_VARIABLE err)
if(NOT rc EQUAL 1)
  message(FATAL_ERROR "expected exit code 1, got ${rc}\nstdout: ${out}\nstderr: ${err}")
endif()
if(NOT err MATCHES "${EXPECT}")
  message(FATAL_ERROR "stderr does not match \"${EXPECT}\":\n${err}")
endif()
message(STATUS "exit 1 with: ${err}")
