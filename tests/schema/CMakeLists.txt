# The JSON Schemas (runtime/schema) against ajv and the loaders, with ajv from the npm package
# ajv-cli (installed by `sh cmake/bootstrap.sh test` into <build>/npm, like the glTF Validator):
# both compile in strict mode, and every mapping and profile of the tests is valid by its schema
# exactly when the loader loads it, but for docs/formats.md's loader-only rules.
find_program(ROMFACE_NODE_EXECUTABLE NAMES node nodejs)
set(ROMFACE_AJV_CLI_DIR "${PROJECT_BINARY_DIR}/npm/node_modules/ajv-cli" CACHE PATH
    "The ajv-cli npm module the schema tests run")

foreach(format mapping profile)
  add_test(NAME "schema: romface.${format}.schema.json compiles with ajv --strict=true --spec=draft2020"
    COMMAND ${CMAKE_COMMAND} -DNODE=${ROMFACE_NODE_EXECUTABLE} -DAJV_CLI_DIR=${ROMFACE_AJV_CLI_DIR}
      -DSCHEMA=${PROJECT_SOURCE_DIR}/runtime/schema/romface.${format}.schema.json
      -P ${CMAKE_CURRENT_SOURCE_DIR}/ajv_compile.cmake)
endforeach()

add_executable(schema_agreement test_schema.cpp)
target_link_libraries(schema_agreement PRIVATE romface_test_main romface::runtime
                      nlohmann_json::nlohmann_json)
target_include_directories(schema_agreement PRIVATE ${PROJECT_SOURCE_DIR}/tests/support)
target_compile_definitions(schema_agreement PRIVATE
  ROMFACE_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
  ROMFACE_AJV_CLI_DIR="${ROMFACE_AJV_CLI_DIR}"
  ROMFACE_VALIDATE_SCHEMA_JS="${CMAKE_CURRENT_SOURCE_DIR}/validate_schema.js")
if(ROMFACE_NODE_EXECUTABLE)
  target_compile_definitions(schema_agreement PRIVATE ROMFACE_NODE="${ROMFACE_NODE_EXECUTABLE}")
endif()
romface_target_warnings(schema_agreement)
catch_discover_tests(schema_agreement TEST_PREFIX "schema: ")
