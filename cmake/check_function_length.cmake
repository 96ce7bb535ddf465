# CTest script: fails naming every product function longer than 120 lines.
#   cmake -DCTAGS=/usr/bin/ctags -DSOURCE_DIR=<repo> -P cmake/check_function_length.cmake
# Product code: runtime/, editor_tools/, samples/viewer/ (C and C++ sources and headers), as the
# format check. Universal Ctags (Debian: universal-ctags; `sh cmake/bootstrap.sh test` installs
# it) gives each function's first line (its name's) and last (its closing brace); the length is
# both and all between, the lambdas inside included. A function may be longer when a comment line
# directly above it says why:
#   // romface: long-function: <why>
# the check lists such functions with their reason, so they stay in sight.
# -DMAX_LINES=<n> (default 120). The tests of this check run it on fixture trees:
# tests/data/function-length/.
cmake_minimum_required(VERSION 3.20)  # string(JSON); lists keep empty elements (source lines)
if(NOT CTAGS OR NOT EXISTS "${CTAGS}")
  message(FATAL_ERROR "ctags not found (apt-get install universal-ctags; "
                      "sh cmake/bootstrap.sh test installs it)")
endif()
if(NOT MAX_LINES)
  set(MAX_LINES 120)
endif()
file(GLOB_RECURSE files LIST_DIRECTORIES false
  "${SOURCE_DIR}/runtime/*.c" "${SOURCE_DIR}/runtime/*.h" "${SOURCE_DIR}/runtime/*.cpp"
  "${SOURCE_DIR}/editor_tools/*.c" "${SOURCE_DIR}/editor_tools/*.h"
  "${SOURCE_DIR}/editor_tools/*.cpp" "${SOURCE_DIR}/samples/viewer/*.c"
  "${SOURCE_DIR}/samples/viewer/*.h" "${SOURCE_DIR}/samples/viewer/*.cpp")
list(SORT files)
list(LENGTH files file_count)
if(file_count EQUAL 0)
  message(FATAL_ERROR "no product files under ${SOURCE_DIR} (runtime/, editor_tools/, "
                      "samples/viewer/)")
endif()

execute_process(COMMAND "${CTAGS}" --version OUTPUT_VARIABLE version ERROR_QUIET)
if(NOT version MATCHES "Universal Ctags")
  message(FATAL_ERROR "${CTAGS} is not Universal Ctags (apt-get install universal-ctags)")
endif()
# One JSON object a line per function definition (.h read as C++); no search patterns, so the
# output holds only names, paths and numbers.
execute_process(
  COMMAND "${CTAGS}" --output-format=json --sort=no --fields=NFneps --kinds-C=f --kinds-C++=f
          --langmap=C++:+.h -f - ${files}
  WORKING_DIRECTORY "${SOURCE_DIR}" RESULT_VARIABLE code OUTPUT_VARIABLE tags
  ERROR_VARIABLE diagnostics)
if(NOT code EQUAL 0)
  message(FATAL_ERROR "ctags failed (${code}): ${diagnostics}")
endif()

# The source lines of `file` as a list (";", "[" and "]" stood in for, so lists keep each line).
function(source_lines file out)
  file(READ "${file}" text)
  string(REPLACE ";" "<semicolon>" text "${text}")
  string(REPLACE "[" "<open>" text "${text}")
  string(REPLACE "]" "<close>" text "${text}")
  string(REPLACE "\n" ";" text "${text}")
  set(${out} "${text}" PARENT_SCOPE)
endfunction()

# The exemption's reason for the function whose name is on line `line` (1-based) of `file`: the
# marker in the lines directly above it (up to a blank line or the end of the code before), or "".
function(exemption_reason file line out)
  source_lines("${file}" lines)
  set(reason "")
  math(EXPR index "${line} - 2")
  while(index GREATER_EQUAL 0)
    list(GET lines ${index} text)
    string(STRIP "${text}" stripped)
    if(stripped STREQUAL "")
      break()
    endif()
    if(stripped MATCHES "^//")
      if(stripped MATCHES "^// romface: long-function:(.*)$")
        string(STRIP "${CMAKE_MATCH_1}" reason)
        break()
      endif()
    elseif(stripped MATCHES "(<semicolon>|{|}|:)$")
      break()
    endif()
    math(EXPR index "${index} - 1")
  endwhile()
  string(REPLACE "<semicolon>" ";" reason "${reason}")
  string(REPLACE "<open>" "[" reason "${reason}")
  string(REPLACE "<close>" "]" reason "${reason}")
  set(${out} "${reason}" PARENT_SCOPE)
endfunction()

string(REPLACE "[" "<open>" tags "${tags}")
string(REPLACE "]" "<close>" tags "${tags}")
string(REPLACE ";" "<semicolon>" tags "${tags}")
string(REPLACE "\n" ";" tags "${tags}")
set(function_count 0)
set(too_long "")
set(exempt "")
set(unmeasured "")
foreach(tag IN LISTS tags)
  if(tag STREQUAL "")
    continue()
  endif()
  string(JSON path GET "${tag}" path)
  string(JSON name GET "${tag}" name)
  string(JSON line GET "${tag}" line)
  string(JSON scope_kind ERROR_VARIABLE no_scope GET "${tag}" scopeKind)
  string(JSON end ERROR_VARIABLE no_end GET "${tag}" end)
  if(scope_kind STREQUAL "function")
    continue()  # a lambda in a function: part of that function
  endif()
  string(REPLACE "<open>" "[" name "${name}")
  string(REPLACE "<close>" "]" name "${name}")
  if(name MATCHES "^__anon")
    set(name "(a lambda)")
  elseif(scope_kind MATCHES "^(class|struct|union)$")
    string(JSON scope GET "${tag}" scope)
    string(REGEX REPLACE ".*::" "" scope "${scope}")
    set(name "${scope}::${name}")
  endif()
  if(IS_ABSOLUTE "${path}")
    set(file "${path}")
  else()
    set(file "${SOURCE_DIR}/${path}")
  endif()
  file(RELATIVE_PATH relative "${SOURCE_DIR}" "${file}")
  math(EXPR function_count "${function_count} + 1")
  if(no_end)
    list(APPEND unmeasured "${relative}:${line}: ${name} (ctags found no end)")
    continue()
  endif()
  math(EXPR length "${end} - ${line} + 1")
  if(length LESS_EQUAL MAX_LINES)
    continue()
  endif()
  exemption_reason("${file}" ${line} reason)
  if(reason STREQUAL "")
    list(APPEND too_long "${relative}:${line}: ${name}, ${length} lines")
  else()
    list(APPEND exempt "${relative}:${line}: ${name}, ${length} lines: ${reason}")
  endif()
endforeach()

if(exempt)
  list(LENGTH exempt count)
  list(JOIN exempt "\n  " listing)
  message(STATUS "over ${MAX_LINES} lines with a reason given (// romface: long-function:), "
                 "${count}:\n  ${listing}")
endif()
if(too_long OR unmeasured)
  set(report "")
  if(too_long)
    list(LENGTH too_long count)
    list(JOIN too_long "\n  " listing)
    string(APPEND report "${count} product functions are over ${MAX_LINES} lines:\n  ${listing}\n"
           "split each into named steps, or say why above it: // romface: long-function: <why>\n")
  endif()
  if(unmeasured)
    list(JOIN unmeasured "\n  " listing)
    string(APPEND report "functions ctags could not measure:\n  ${listing}\n")
  endif()
  message(FATAL_ERROR "${report}")
endif()
set(but "")
if(exempt)
  list(LENGTH exempt count)
  set(but " but the ${count} listed above with a reason")
endif()
message(STATUS "${function_count} functions in ${file_count} product files: none over "
               "${MAX_LINES} lines${but}")
