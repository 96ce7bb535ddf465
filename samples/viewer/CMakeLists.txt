# romface_viewer: a sample host of the runtime. GLFW + OpenGL 3.3 core, GPU skinning of a glTF
# head, Dear ImGui controls; interactive or headless to PNG. Uses the runtime only through its
# public C API.
find_package(glfw3 3.3 REQUIRED)
find_package(glm REQUIRED)
find_package(PkgConfig REQUIRED)
pkg_check_modules(EPOXY REQUIRED IMPORTED_TARGET epoxy)
pkg_check_modules(IMGUI REQUIRED IMPORTED_TARGET imgui)
find_path(ROMFACE_STB_INCLUDE_DIR stb/stb_image_write.h REQUIRED)

# Debian's libimgui-dev has the core in libimgui; its GLFW and OpenGL 3 backends ship as sources
# among the examples. They build here, without our strict warnings (not our code).
find_path(ROMFACE_IMGUI_BACKEND_DIR imgui_impl_glfw.cpp
  PATHS /usr/share/doc/libimgui-dev/examples/backends REQUIRED)
find_path(ROMFACE_IMGUI_BACKEND_INCLUDE_DIR imgui_impl_opengl3_loader.h
  PATHS /usr/include/imgui/backends REQUIRED)
add_library(romface_imgui_backends STATIC
  ${ROMFACE_IMGUI_BACKEND_DIR}/imgui_impl_glfw.cpp
  ${ROMFACE_IMGUI_BACKEND_DIR}/imgui_impl_opengl3.cpp
)
target_include_directories(romface_imgui_backends SYSTEM PUBLIC ${ROMFACE_IMGUI_BACKEND_INCLUDE_DIR})
target_link_libraries(romface_imgui_backends PUBLIC PkgConfig::IMGUI PkgConfig::EPOXY glfw
                      ${CMAKE_DL_LIBS})
# The OpenGL backend loads GL through libepoxy, as the viewer does, not through its own loader:
# Debian's imgui 1.86 loader fills 54 entries of a 53-entry array (harmless in a union of 54
# pointers, but undefined behaviour that the sanitizer build refuses).
target_compile_definitions(romface_imgui_backends PRIVATE IMGUI_IMPL_OPENGL_LOADER_CUSTOM)
target_compile_options(romface_imgui_backends PRIVATE -include epoxy/gl.h)

# GL-free code (options, camera, playback, hosting the runtime), shared with the tests; glTF loading and
# posing come from the editor tools' romface_gltf library (the same code the tools bake with),
# take reading, the UDP receiver and the NatNet client from romface_io.
find_package(nlohmann_json 3.9 REQUIRED)
add_library(romface_viewer_model STATIC
  orbit_camera.cpp
  frame_source.cpp
  take_source.cpp
  live_source.cpp
  natnet_source.cpp
  face_driver.cpp
  playback.cpp
  runtime_host.cpp
  marker_overlay.cpp
  mapping_tuner.cpp
  contact_sheet.cpp
  viewer_options.cpp
)
target_include_directories(romface_viewer_model PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(romface_viewer_model PUBLIC glm::glm romface::runtime romface_gltf
                      romface_io romface_pipeline PRIVATE nlohmann_json::nlohmann_json)
romface_target_warnings(romface_viewer_model)

add_executable(romface_viewer
  main.cpp
  viewer_ui.cpp
  scene.cpp
  skin_shader.cpp
  gl_program.cpp
  renderer.cpp
  marker_renderer.cpp
  offscreen_target.cpp
  png_writer.cpp
)
target_include_directories(romface_viewer SYSTEM PRIVATE ${ROMFACE_STB_INCLUDE_DIR})
target_link_libraries(romface_viewer PRIVATE romface_viewer_model romface::runtime glfw
                      PkgConfig::EPOXY romface_imgui_backends)
romface_target_warnings(romface_viewer)
# Needs no data files at run time (shaders and the font are built in): model, profile, mapping
# and take come from the command line (the installed samples: share/romface/samples).
install(TARGETS romface_viewer RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
