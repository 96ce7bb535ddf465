# The romface Python module (docs/python.md): pybind11 and NumPy from Debian (pybind11-dev,
# python3-dev, python3-numpy), built when they are found. In the build tree it is importable with
# PYTHONPATH=build/python; `cmake --install` puts it into the prefix's Python package folder.
# Debian's interpreter (/usr/bin/python3) is preferred: it is the one Blender links.
# A sanitizer build's module could not be imported by an interpreter built without the
# sanitizers' runtime: the sanitizer suite (docs/testing.md) leaves it out.
if(ROMFACE_SANITIZE)
  message(STATUS "romface: the Python module is not built in a sanitizer build")
  set(ROMFACE_PYTHON_MODULE OFF PARENT_SCOPE)
  return()
endif()
if(NOT DEFINED Python3_EXECUTABLE AND EXISTS /usr/bin/python3)
  set(Python3_EXECUTABLE /usr/bin/python3)
endif()
find_package(Python3 COMPONENTS Interpreter Development.Module NumPy QUIET)
find_package(pybind11 CONFIG QUIET)
if(NOT Python3_FOUND OR NOT Python3_NumPy_FOUND OR NOT pybind11_FOUND)
  message(STATUS "romface: the Python module is not built (needs pybind11-dev, python3-dev, "
                 "python3-numpy)")
  set(ROMFACE_PYTHON_MODULE OFF PARENT_SCOPE)
  return()
endif()
set(ROMFACE_PYTHON_MODULE ON PARENT_SCOPE)
set(ROMFACE_PYTHON_EXECUTABLE ${Python3_EXECUTABLE} PARENT_SCOPE)

pybind11_add_module(romface_python MODULE romface_module.cpp module_profile.cpp module_natnet.cpp)
set_target_properties(romface_python PROPERTIES
  OUTPUT_NAME romface
  LIBRARY_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/python
  CXX_VISIBILITY_PRESET hidden)
target_link_libraries(romface_python PRIVATE romface_pipeline romface_runtime Python3::NumPy)
romface_target_warnings(romface_python)
# The type stubs beside the module (stubtest checks them against it: tests/python); CMake copies
# them again whenever they change.
configure_file(romface.pyi ${CMAKE_BINARY_DIR}/python/romface.pyi COPYONLY)

# Debian's folder for the default prefix /usr (where /usr/bin/python3 and Blender look); for
# another prefix put <prefix>/lib/python3/dist-packages on PYTHONPATH, or set this.
set(ROMFACE_PYTHON_INSTALL_DIR "lib/python3/dist-packages" CACHE STRING
    "Where cmake --install puts the Python module, relative to the prefix")
install(TARGETS romface_python LIBRARY DESTINATION ${ROMFACE_PYTHON_INSTALL_DIR} COMPONENT python)
install(FILES romface.pyi DESTINATION ${ROMFACE_PYTHON_INSTALL_DIR} COMPONENT python)
