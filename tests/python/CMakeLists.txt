# The Python module's tests (editor_tools/python): pytest over every call, and mypy's stubtest
# over the type stubs. The test command installs pytest and mypy from Debian (cmake/bootstrap.sh).
set(romface_python_env
  "PYTHONPATH=${CMAKE_BINARY_DIR}/python"
  "MYPYPATH=${CMAKE_BINARY_DIR}/python"
  "PYTHONDONTWRITEBYTECODE=1"
  "ROMFACE_SAMPLE_DATA=${ROMFACE_SAMPLE_DATA_DIR}"
  "ROMFACE_CLI=$<TARGET_FILE:romface_cli>")
add_test(NAME "python: the module reads takes, solves them and refuses bad input (pytest)"
  COMMAND ${ROMFACE_PYTHON_EXECUTABLE} -m pytest -q -p no:cacheprovider
          ${CMAKE_CURRENT_SOURCE_DIR}/test_module.py)
add_test(NAME "python: the type stubs match the module (mypy stubtest)"
  COMMAND ${ROMFACE_PYTHON_EXECUTABLE} -m mypy.stubtest romface --allowlist
          ${PROJECT_SOURCE_DIR}/editor_tools/python/stubtest_allowlist.txt)
set_tests_properties(
  "python: the module reads takes, solves them and refuses bad input (pytest)"
  "python: the type stubs match the module (mypy stubtest)"
  PROPERTIES ENVIRONMENT "${romface_python_env}")
