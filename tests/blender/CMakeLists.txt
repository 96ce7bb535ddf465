# The Blender add-on's tests (editor_tools/blender, docs/blender.md) in Debian's Blender (the test
# command installs it), each with a user folder of its own (BLENDER_USER_SCRIPTS/CONFIG) into
# which the add-on's zip is installed and enabled:
# - headless: the bundled head imported with Blender's glTF importer, the jaw take baked by
#   bpy.ops.romface.import_take and compared with `romface bake`'s;
# - in Blender's UI under Xvfb (a modal operator needs its event loop): the live preview of
#   `romface stream --natnet-server`, recorded; it also saves the panel's screenshot.
find_program(ROMFACE_BLENDER_EXECUTABLE blender)
find_program(ROMFACE_XVFB_RUN xvfb-run)
if(NOT ROMFACE_BLENDER_EXECUTABLE OR NOT ROMFACE_XVFB_RUN)
  message(STATUS "romface: Blender or xvfb-run not found: the add-on's tests are not registered "
                 "(sh cmake/bootstrap.sh test installs both)")
  return()
endif()

set(headless ${ROMFACE_BLENDER_EXECUTABLE} -b --factory-startup --python-exit-code 1 --python)
set(windowed ${ROMFACE_XVFB_RUN} -a -s "-screen 0 1600x900x24 -noreset" ${ROMFACE_BLENDER_EXECUTABLE}
             --factory-startup --enable-event-simulate --python-exit-code 1 --python)
foreach(t
    "import|headless|the add-on's zip installs and import_take bakes the jaw take as romface bake poses it"
    "live|windowed|the live preview drives the head from romface stream --natnet-server and records it")
  string(REPLACE "|" ";" parts "${t}")
  list(GET parts 0 script)
  list(GET parts 1 how)
  list(GET parts 2 what)
  set(dir ${CMAKE_CURRENT_BINARY_DIR}/${script})
  file(MAKE_DIRECTORY ${dir})
  add_test(NAME "blender: ${what}"
           COMMAND ${${how}} ${CMAKE_CURRENT_SOURCE_DIR}/test_${script}.py)
  set_tests_properties("blender: ${what}" PROPERTIES
    ENVIRONMENT "ROMFACE_TEST_DIR=${dir};BLENDER_USER_SCRIPTS=${dir}/scripts;BLENDER_USER_CONFIG=${dir}/config;ROMFACE_SAMPLE_DATA=${ROMFACE_SAMPLE_DATA_DIR};ROMFACE_BLENDER_ZIP=${ROMFACE_BLENDER_ZIP};ROMFACE_CLI=$<TARGET_FILE:romface_cli>;PYTHONDONTWRITEBYTECODE=1"
    TIMEOUT 300)
endforeach()

# The installed package (the package tests' fixture: this build installed, then moved). Debian's
# Blender ignores BLENDER_SYSTEM_SCRIPTS (its system folder is /usr/share/blender/scripts, where
# a /usr install puts the add-on): the install's scripts folder is given as the user's instead,
# the same folder layout.
set(installed ${CMAKE_BINARY_DIR}/tests/package/static/moved)
set(what "blender: the installed add-on and module (cmake --install) enable and bake the jaw take")
add_test(NAME "${what}" COMMAND ${headless} ${CMAKE_CURRENT_SOURCE_DIR}/test_installed.py)
set(dir ${CMAKE_CURRENT_BINARY_DIR}/installed)
file(MAKE_DIRECTORY ${dir})
set_tests_properties("${what}" PROPERTIES
  FIXTURES_REQUIRED romface_static_install
  ENVIRONMENT "ROMFACE_TEST_DIR=${dir};BLENDER_USER_SCRIPTS=${installed}/share/blender/scripts;BLENDER_USER_CONFIG=${dir}/config;PYTHONPATH=${installed}/lib/python3/dist-packages;ROMFACE_INSTALL_PREFIX=${installed};ROMFACE_SAMPLE_DATA=${ROMFACE_SAMPLE_DATA_DIR};ROMFACE_BLENDER_ZIP=${ROMFACE_BLENDER_ZIP};ROMFACE_CLI=$<TARGET_FILE:romface_cli>;PYTHONDONTWRITEBYTECODE=1"
  TIMEOUT 300)
