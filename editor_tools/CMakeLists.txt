# romface editor tools. romface_tools_core is the offline library the command-line tools are built
# on: TRC reading/writing, gap fill, Butterworth filtfilt. It links the runtime (one-way layers:
# the tools call the runtime's shared math, never the reverse).
find_package(FastFloat REQUIRED)

add_library(romface_tools_core STATIC
  core/trc.cpp
  core/trc_write.cpp
  core/gapfill.cpp
  core/butterworth.cpp
  core/clean.cpp
  core/stream_packet.cpp
  core/stream_receiver.cpp
)
target_compile_features(romface_tools_core PUBLIC cxx_std_17)
target_include_directories(romface_tools_core PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/core)
target_link_libraries(romface_tools_core
  PUBLIC romface::runtime
  PRIVATE FastFloat::fast_float)
romface_target_warnings(romface_tools_core)

# romface_gltf: glTF/GLB models (tinygltf): skinned mesh, skeleton, animations, posing. The tools
# read and bake with it; the sample viewer renders with it.
find_package(TinyGLTF REQUIRED)  # Debian's libtinygltf.so carries the implementation
find_package(glm REQUIRED)
add_library(romface_gltf STATIC
  gltf/local_transform.cpp
  gltf/gltf_accessor.cpp
  gltf/gltf_model.cpp
  gltf/gltf_mesh.cpp
  gltf/gltf_animations.cpp
  gltf/skeleton_pose.cpp
  gltf/animation_sampler.cpp
  gltf/runtime_skeleton.cpp
)
target_include_directories(romface_gltf PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/gltf)
target_link_libraries(romface_gltf PUBLIC glm::glm romface::runtime TinyGLTF::TinyGLTF)
romface_target_warnings(romface_gltf)

# The command-line tools.
if(ROMFACE_BUILD_TOOLS AND EXISTS "${CMAKE_CURRENT_SOURCE_DIR}/cli/CMakeLists.txt")
  add_subdirectory(cli)
endif()
