# Runs the real-files tests through CTest with the shared data set pointed at a missing folder
# (the environment variable ROMFACE_SHARED_DATA_DIR, tests/support/shared_data.h) and checks that
# none fails, EXPECT_SKIPPED report Skipped with a line naming the folder they looked for, and
# EXPECT_PASSED (the cases on the copies in tests/data) still run and pass.
# Arguments: CTEST, TEST_DIR (the build's tests/tools, which has its own CTestTestfile and keeps
# this inner run's Testing/ folder apart from the outer one), MISSING, EXPECT_SKIPPED, EXPECT_PASSED.
if(EXISTS "${MISSING}")
  message(FATAL_ERROR "${MISSING} exists: it must be missing for this test")
endif()
set(ENV{ROMFACE_SHARED_DATA_DIR} "${MISSING}")
execute_process(
  COMMAND ${CTEST} --test-dir ${TEST_DIR} -V -R "^tools_(c3d|trc)_real_files:"
  RESULT_VARIABLE result OUTPUT_VARIABLE out ERROR_VARIABLE err)
if(NOT result EQUAL 0)
  message(FATAL_ERROR "ctest exited ${result} (a real-files test failed without the shared data):\n${out}\n${err}")
endif()

# CTest -V prints each test's output as "<number>: <line>" and ends it with
# "<i>/<n> Test #<number>: <name> ....   Passed|***Skipped|***Failed".
string(REGEX MATCHALL "[0-9]+/[0-9]+ Test +#[0-9]+: [^\n]+" verdicts "${out}")
set(skipped 0)
set(passed 0)
foreach(line IN LISTS verdicts)
  string(REGEX MATCH "#([0-9]+): (.+) \\.+ *(\\**[A-Za-z]+)" _ "${line}")
  set(number ${CMAKE_MATCH_1})
  set(name "${CMAKE_MATCH_2}")
  set(status "${CMAKE_MATCH_3}")
  string(REGEX MATCHALL "\n${number}: [^\n]*" test_out "${out}")
  string(JOIN "" test_out ${test_out})
  if(name MATCHES "c3d_real_files")
    set(folder "${MISSING}/real-marker-files/c3d/")
  else()
    set(folder "${MISSING}/real-marker-files/trc/")
  endif()
  string(FIND "${test_out}" "romface-test: SKIPPED: the shared data set is missing: no directory ${folder} " at)
  if(status STREQUAL "***Skipped")
    if(at EQUAL -1)
      message(FATAL_ERROR "\"${name}\" is Skipped without naming the missing folder ${folder}:\n${test_out}")
    endif()
    math(EXPR skipped "${skipped} + 1")
  elseif(status STREQUAL "Passed")
    if(NOT at EQUAL -1)
      message(FATAL_ERROR "\"${name}\" says it is skipped but CTest reports it Passed:\n${test_out}")
    endif()
    math(EXPR passed "${passed} + 1")
  else()
    message(FATAL_ERROR "\"${name}\": ${status} without the shared data set:\n${test_out}")
  endif()
endforeach()
if(NOT skipped EQUAL EXPECT_SKIPPED OR NOT passed EQUAL EXPECT_PASSED)
  message(FATAL_ERROR "${skipped} Skipped and ${passed} Passed; expected ${EXPECT_SKIPPED} and ${EXPECT_PASSED}:\n${out}")
endif()
message(STATUS "without ${MISSING}: ${skipped} real-files tests Skipped (each naming the folder), ${passed} on the copies Passed, none failed")
