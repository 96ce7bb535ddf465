# Editor-tools core tests: every tests/tools/*.cpp is one Catch2 executable named tools_<file>.
find_package(nlohmann_json 3.9 REQUIRED)
# The tests that read the shared data set (ROMFACE_SHARED_DATA_DIR), skipped where it is missing.
set(ROMFACE_SHARED_DATA_TESTS c3d_real_files trc_real_files)
file(GLOB ROMFACE_TOOLS_TESTS CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
foreach(src ${ROMFACE_TOOLS_TESTS})
  get_filename_component(name ${src} NAME_WE)
  set(target tools_${name})
  add_executable(${target} ${src})
  target_link_libraries(${target} PRIVATE romface_test_main romface_tools_core romface_gltf
                        nlohmann_json::nlohmann_json)
  target_include_directories(${target} PRIVATE ${PROJECT_SOURCE_DIR}/tests/support)
  # CLI tests run the real executable.
  if(TARGET romface_cli)
    target_compile_definitions(${target} PRIVATE ROMFACE_CLI="$<TARGET_FILE:romface_cli>")
    add_dependencies(${target} romface_cli)
  endif()
  romface_target_warnings(${target})
  if(name IN_LIST ROMFACE_SHARED_DATA_TESTS)
    # A case whose shared data is missing prints this line and returns (tests/support/shared_data.h).
    catch_discover_tests(${target} TEST_PREFIX "tools_${name}: "
      PROPERTIES SKIP_REGULAR_EXPRESSION "romface-test: SKIPPED: ")
  else()
    catch_discover_tests(${target} TEST_PREFIX "tools_${name}: ")
  endif()
endforeach()

# Without the shared data set (a fresh clone) the real-files tests report Skipped, naming the
# folder they looked for, and none fails: run through CTest with ROMFACE_SHARED_DATA_DIR pointed
# at a missing folder. The copies in tests/data/real-c3d and real-trc still run and pass.
add_test(NAME "tools: without the shared data set the real-files tests report Skipped, naming the missing folder"
  COMMAND ${CMAKE_COMMAND} -DCTEST=${CMAKE_CTEST_COMMAND} -DTEST_DIR=${CMAKE_CURRENT_BINARY_DIR}
    -DMISSING=${CMAKE_CURRENT_BINARY_DIR}/no-shared-data -DEXPECT_SKIPPED=10 -DEXPECT_PASSED=7
    -P ${CMAKE_CURRENT_SOURCE_DIR}/shared_data_missing.cmake)

# The take writers' --sync test calls the pipeline (editor_tools/pipeline) in process.
if(TARGET tools_take_output_sync AND TARGET romface_pipeline)
  target_link_libraries(tools_take_output_sync PRIVATE romface_pipeline)
endif()
# The output set (editor_tools/pipeline/output_set.h) is tested in-process.
if(TARGET tools_output_set AND TARGET romface_pipeline)
  target_link_libraries(tools_output_set PRIVATE romface_pipeline)
endif()

# `romface bake` output is checked with the Khronos glTF Validator (npm package gltf-validator,
# installed by `sh cmake/bootstrap.sh test` into <build>/npm) through tests/tools/validate_gltf.js.
find_program(ROMFACE_NODE_EXECUTABLE NAMES node nodejs)
set(ROMFACE_GLTF_VALIDATOR_DIR "${PROJECT_BINARY_DIR}/npm/node_modules/gltf-validator" CACHE PATH
    "The gltf-validator npm module the bake tests run")
if(TARGET tools_cli_bake AND ROMFACE_NODE_EXECUTABLE)
  target_compile_definitions(tools_cli_bake PRIVATE
    ROMFACE_NODE="${ROMFACE_NODE_EXECUTABLE}"
    ROMFACE_GLTF_VALIDATOR_DIR="${ROMFACE_GLTF_VALIDATOR_DIR}"
    ROMFACE_VALIDATE_GLTF_JS="${CMAKE_CURRENT_SOURCE_DIR}/validate_gltf.js")
endif()

# The tools' JSON reader is tested directly (editor_tools/pipeline/json_input.h).
if(TARGET tools_json_input)
  target_link_libraries(tools_json_input PRIVATE romface_pipeline)
endif()

# The tuning panel's mapping document (editor_tools/pipeline/mapping_document.h) is tested directly.
if(TARGET tools_mapping_document)
  target_link_libraries(tools_mapping_document PRIVATE romface_pipeline)
endif()

# The round trip through the bundled MakeHuman head (tests/support/roundtrip.h).
include(${PROJECT_SOURCE_DIR}/tests/support/roundtrip.cmake)
if(TARGET tools_roundtrip_makehuman AND TARGET romface_roundtrip)
  target_link_libraries(tools_roundtrip_makehuman PRIVATE romface_roundtrip)
endif()
