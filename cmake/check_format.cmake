# CTest script: fails when product code is not formatted as .clang-format says.
#   cmake -DCLANG_FORMAT=/usr/bin/clang-format-14 -DSOURCE_DIR=<repo> -P cmake/check_format.cmake
# Product code: runtime/, editor_tools/, samples/viewer/ (C and C++ sources and headers). Fix with
#   sh cmake/format.sh
if(NOT CLANG_FORMAT OR NOT EXISTS "${CLANG_FORMAT}")
  message(FATAL_ERROR "clang-format-14 not found (apt-get install clang-format-14; "
                      "sh cmake/bootstrap.sh test installs it)")
endif()
file(GLOB_RECURSE files LIST_DIRECTORIES false
  "${SOURCE_DIR}/runtime/*.c" "${SOURCE_DIR}/runtime/*.h" "${SOURCE_DIR}/runtime/*.cpp"
  "${SOURCE_DIR}/editor_tools/*.h" "${SOURCE_DIR}/editor_tools/*.cpp"
  "${SOURCE_DIR}/samples/viewer/*.h" "${SOURCE_DIR}/samples/viewer/*.cpp")
list(LENGTH files count)
set(unformatted "")
foreach(file ${files})
  execute_process(COMMAND "${CLANG_FORMAT}" --style=file --dry-run --Werror "${file}"
                  WORKING_DIRECTORY "${SOURCE_DIR}" RESULT_VARIABLE code
                  OUTPUT_QUIET ERROR_VARIABLE diagnostics)
  if(NOT code EQUAL 0)
    file(RELATIVE_PATH relative "${SOURCE_DIR}" "${file}")
    list(APPEND unformatted "${relative}")
  endif()
endforeach()
if(unformatted)
  list(LENGTH unformatted bad)
  list(JOIN unformatted "\n  " listing)
  message(FATAL_ERROR "${bad} of ${count} product files are not formatted (.clang-format):\n"
                      "  ${listing}\nfix: sh cmake/format.sh")
endif()
message(STATUS "${count} product files formatted as .clang-format says")
