# `ajv compile --strict=true --spec=draft2020 -s SCHEMA` (npm package ajv-cli, run with NODE from
# AJV_CLI_DIR). Fails, saying what to install, when node or ajv-cli is missing.
if(NOT NODE OR NOT EXISTS "${NODE}")
  message(FATAL_ERROR "node was not found when CMake configured the tests: install nodejs and "
                      "npm (`sh cmake/bootstrap.sh test` does), then configure again")
endif()
if(NOT EXISTS "${AJV_CLI_DIR}/dist/index.js")
  message(FATAL_ERROR "ajv-cli is not installed at ${AJV_CLI_DIR}: run `sh cmake/bootstrap.sh "
                      "test`, or `npm install --prefix <build>/npm ajv-cli@5`")
endif()
execute_process(
  COMMAND "${NODE}" "${AJV_CLI_DIR}/dist/index.js" compile --strict=true --spec=draft2020
          -s "${SCHEMA}"
  RESULT_VARIABLE result OUTPUT_VARIABLE out ERROR_VARIABLE err)
message("${out}${err}")
if(NOT result EQUAL 0 OR NOT "${out}${err}" MATCHES "is valid")
  message(FATAL_ERROR "ajv refuses ${SCHEMA} in strict mode (exit ${result})")
endif()
