# Runs COMMAND (a ;-list) and requires exit code 1 and stderr matching EXPECT (a regex), within
# MAX_SECONDS when given (whole seconds of the wall clock, so allow one more).
# cmake -DCOMMAND=... -DEXPECT=... [-DMAX_SECONDS=N] -P expect_failure.cmake
string(TIMESTAMP started "%s" UTC)
execute_process(COMMAND ${COMMAND} RESULT_VARIABLE rc OUTPUT_VARIABLE out ERROR_VARIABLE err)
string(TIMESTAMP ended "%s" UTC)
math(EXPR seconds "${ended} - ${started}")
if(DEFINED MAX_SECONDS AND seconds GREATER MAX_SECONDS)
  message(FATAL_ERROR "took ${seconds} s, more than ${MAX_SECONDS} s\nstderr: ${err}")
endif()
if(NOT rc EQUAL 1)
  message(FATAL_ERROR "expected exit code 1, got ${rc}\nstdout: ${out}\nstderr: ${err}")
endif()
if(NOT err MATCHES "${EXPECT}")
  message(FATAL_ERROR "stderr does not match \"${EXPECT}\":\n${err}")
endif()
message(STATUS "exit 1 with: ${err}")
