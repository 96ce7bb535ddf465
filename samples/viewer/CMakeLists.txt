# romface_viewer: GLFW + OpenGL 3.3 core sample that skins a glTF head on the GPU and renders it
# interactively or headless to PNG. Uses the runtime only through its public C API.
find_package(glfw3 3.3 REQUIRED)
find_package(glm REQUIRED)
find_package(PkgConfig REQUIRED)
pkg_check_modules(EPOXY REQUIRED IMPORTED_TARGET epoxy)
find_path(ROMFACE_STB_INCLUDE_DIR stb/stb_image_write.h REQUIRED)

# GL-free camera code, shared with the tests; glTF loading and posing come from the editor
# tools' romface_gltf library (the same code the tools bake with).
add_library(romface_viewer_model STATIC
  orbit_camera.cpp
)
target_include_directories(romface_viewer_model PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(romface_viewer_model PUBLIC glm::glm romface::runtime romface_gltf)
romface_target_warnings(romface_viewer_model)

add_executable(romface_viewer
  main.cpp
  viewer_options.cpp
  skin_shader.cpp
  renderer.cpp
  offscreen_target.cpp
  png_writer.cpp
)
target_include_directories(romface_viewer SYSTEM PRIVATE ${ROMFACE_STB_INCLUDE_DIR})
target_link_libraries(romface_viewer PRIVATE romface_viewer_model romface::runtime glfw
                      PkgConfig::EPOXY)
romface_target_warnings(romface_viewer)
