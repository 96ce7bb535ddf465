# The Blender add-on (docs/blender.md): the folder romface_blender/ with the Python module built
# beside it, zipped into build/blender/romface_blender.zip for Blender's Preferences > Add-ons >
# Install (the zip carries the module: Blender 3.4 on Debian 12 runs Debian's Python 3.11, the
# module's). `cmake --install` puts the zip into <prefix>/share/romface and the add-on folder
# into Blender's system add-ons folder (for the /usr prefix: /usr/share/blender/scripts/addons),
# which finds the module installed into the Python package folder.
file(GLOB ROMFACE_BLENDER_SOURCES CONFIGURE_DEPENDS
     ${CMAKE_CURRENT_SOURCE_DIR}/romface_blender/*.py)
set(stage ${CMAKE_BINARY_DIR}/blender/stage)
set(zip ${CMAKE_BINARY_DIR}/blender/romface_blender.zip)
add_custom_command(
  OUTPUT ${zip}
  COMMAND ${CMAKE_COMMAND} -E rm -rf ${stage}
  COMMAND ${CMAKE_COMMAND} -E make_directory ${stage}/romface_blender
  COMMAND ${CMAKE_COMMAND} -E copy ${ROMFACE_BLENDER_SOURCES} ${stage}/romface_blender/
  COMMAND ${CMAKE_COMMAND} -E copy $<TARGET_FILE:romface_python> ${stage}/romface_blender/
  COMMAND ${CMAKE_COMMAND} -E rm -f ${zip}.tmp
  COMMAND ${CMAKE_COMMAND} -E chdir ${stage} ${CMAKE_COMMAND} -E tar cf ${zip}.tmp --format=zip
          romface_blender
  COMMAND ${CMAKE_COMMAND} -E rename ${zip}.tmp ${zip}
  DEPENDS ${ROMFACE_BLENDER_SOURCES} romface_python
  COMMENT "Zipping the Blender add-on into ${zip}"
  VERBATIM)
add_custom_target(romface_blender ALL DEPENDS ${zip})
set(ROMFACE_BLENDER_ZIP ${zip} PARENT_SCOPE)

set(ROMFACE_BLENDER_ADDON_DIR "share/blender/scripts/addons" CACHE STRING
    "Where cmake --install puts the Blender add-on's folder, relative to the prefix")
install(FILES ${zip} DESTINATION ${CMAKE_INSTALL_DATADIR}/romface COMPONENT blender)
install(FILES ${ROMFACE_BLENDER_SOURCES} DESTINATION ${ROMFACE_BLENDER_ADDON_DIR}/romface_blender
        COMPONENT blender)
