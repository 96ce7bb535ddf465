# romface editor tools. romface_tools_core is the offline library the command-line tools are built
# on: TRC reading/writing, gap fill, Butterworth filtfilt. It links the runtime (one-way layers:
# the tools call the runtime's shared math, never the reverse).
find_package(FastFloat REQUIRED)
find_package(Threads REQUIRED)

add_library(romface_tools_core STATIC
  core/big_alloc.cpp
  core/parallel.cpp
  core/take.cpp
  core/take_io.cpp
  core/c3d_read.cpp
  core/c3d_write.cpp
  core/trc.cpp
  core/trc_write.cpp
  core/gapfill.cpp
  core/butterworth.cpp
  core/event_filter.cpp
  core/clean.cpp
  core/stream_packet.cpp
  core/stream_receiver.cpp
  core/udp_socket.cpp
  core/natnet_packet.cpp
  core/natnet_client.cpp
  core/natnet_server.cpp
  core/live_recorder.cpp
)
target_compile_features(romface_tools_core PUBLIC cxx_std_17)
target_include_directories(romface_tools_core PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/core)
target_link_libraries(romface_tools_core
  PUBLIC romface::runtime Threads::Threads
  PRIVATE FastFloat::fast_float)
romface_target_warnings(romface_tools_core)
if(ROMFACE_BUILD_TOOLS_CORE_ONLY)
  return()  # the fuzz build: no glTF, no CLI
endif()

# romface_gltf: glTF/GLB models (tinygltf): skinned mesh, skeleton, animations, posing. The tools
# read and bake with it; the sample viewer renders with it.
find_package(glm REQUIRED)
find_package(nlohmann_json 3.9 REQUIRED)
# tinygltf from Debian's header (libtinygltf-dev), its implementation compiled here (one TU,
# not our code: no strict warnings); stb_image/stb_image_write from Debian's libstb (the one
# copy of stb's implementation in every program: the viewer and tests use it too).
find_path(ROMFACE_TINYGLTF_INCLUDE_DIR tiny_gltf.h REQUIRED)
find_path(ROMFACE_STB_IMAGE_INCLUDE_DIR stb_image.h PATH_SUFFIXES stb REQUIRED)
# Debian's libstb: the static archive when there is one (a static `romface` needs it; it links
# into PIE executables too), else the shared library.
find_library(ROMFACE_STB_STATIC_LIBRARY NAMES libstb.a)
find_library(ROMFACE_STB_SHARED_LIBRARY NAMES stb)
if(ROMFACE_STB_STATIC_LIBRARY)
  set(ROMFACE_STB_LIBRARY ${ROMFACE_STB_STATIC_LIBRARY})
elseif(ROMFACE_STB_SHARED_LIBRARY)
  set(ROMFACE_STB_LIBRARY ${ROMFACE_STB_SHARED_LIBRARY})
else()
  message(FATAL_ERROR "libstb not found: apt-get install libstb-dev")
endif()
set(ROMFACE_STB_LIBRARY ${ROMFACE_STB_LIBRARY} PARENT_SCOPE)
add_library(romface_tinygltf STATIC gltf/tinygltf_impl.cpp)
target_include_directories(romface_tinygltf SYSTEM PUBLIC ${ROMFACE_TINYGLTF_INCLUDE_DIR}
                           PRIVATE ${ROMFACE_STB_IMAGE_INCLUDE_DIR})
target_link_libraries(romface_tinygltf PUBLIC nlohmann_json::nlohmann_json ${ROMFACE_STB_LIBRARY})
set_target_properties(romface_tinygltf PROPERTIES POSITION_INDEPENDENT_CODE ON)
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
target_link_libraries(romface_gltf PUBLIC glm::glm romface::runtime romface_tinygltf)
romface_target_warnings(romface_gltf)

# The command-line tools.
if(ROMFACE_BUILD_TOOLS AND EXISTS "${CMAKE_CURRENT_SOURCE_DIR}/cli/CMakeLists.txt")
  add_subdirectory(cli)
endif()
