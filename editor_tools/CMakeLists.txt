# romface editor tools, in layers with one-way dependencies (each a static library; the code
# includes headers flat, "trc.h", so a layer's folder is its include directory):
#   io/       romface_io        take I/O: .take, TRC, C3D, live streams (UDP, NatNet), recording -> runtime
#   clean/    romface_clean     gap fill, Butterworth, event filter, cleaning and profiles       -> io
#   gltf/     romface_gltf      glTF/GLB models: skin, skeleton, animations, posing, baking       -> runtime
#   pipeline/ romface_pipeline  the offline stages the CLI commands and the viewer call          -> io, clean, gltf
#   cli/      romface_cli       the `romface` executable: argument parsing and printing           -> pipeline
# romface_tools_core is io + clean (what the tests and the benchmarks link).
find_package(FastFloat REQUIRED)
find_package(Threads REQUIRED)
find_package(nlohmann_json 3.9 REQUIRED)

add_library(romface_io STATIC
  io/big_alloc.cpp
  io/parallel.cpp
  io/take.cpp
  io/take_io.cpp
  io/c3d_read.cpp
  io/c3d_write.cpp
  io/trc.cpp
  io/trc_write.cpp
  io/stream_packet.cpp
  io/stream_receiver.cpp
  io/udp_socket.cpp
  io/natnet_packet.cpp
  io/natnet_client.cpp
  io/natnet_server.cpp
  io/live_recorder.cpp
)
target_compile_features(romface_io PUBLIC cxx_std_17)
target_include_directories(romface_io PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/io)
target_link_libraries(romface_io
  PUBLIC romface::runtime Threads::Threads
  PRIVATE FastFloat::fast_float $<BUILD_INTERFACE:romface_runtime_shared>)  # little_endian.h
romface_target_warnings(romface_io)

add_library(romface_clean STATIC
  clean/gapfill.cpp
  clean/butterworth.cpp
  clean/event_filter.cpp
  clean/clean.cpp
)
target_include_directories(romface_clean PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/clean)
target_link_libraries(romface_clean PUBLIC romface_io nlohmann_json::nlohmann_json
                      PRIVATE $<BUILD_INTERFACE:romface_runtime_shared>)  # json_text.h
romface_target_warnings(romface_clean)

add_library(romface_tools_core INTERFACE)
target_link_libraries(romface_tools_core INTERFACE romface_io romface_clean)
if(ROMFACE_BUILD_TOOLS_CORE_ONLY)
  return()  # core only: no glTF, pipeline or CLI
endif()

# romface_gltf: glTF/GLB models (tinygltf): skinned mesh, skeleton, animations, posing. The tools
# read and bake with it; the sample viewer renders with it.
find_package(glm REQUIRED)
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
  gltf/gltf_file.cpp
  gltf/gltf_mesh.cpp
  gltf/gltf_animations.cpp
  gltf/skeleton_pose.cpp
  gltf/animation_sampler.cpp
  gltf/runtime_skeleton.cpp
  gltf/gltf_bake.cpp
  gltf/skin_fit.cpp
)
target_include_directories(romface_gltf PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/gltf)
target_link_libraries(romface_gltf PUBLIC glm::glm romface::runtime romface_tinygltf
                      PRIVATE $<BUILD_INTERFACE:romface_runtime_shared>)  # json_document.h
romface_target_warnings(romface_gltf)

# romface_pipeline: the offline stages (take output, profile cleaning, mapping files, clip
# limits, reports) the CLI commands and the viewer call.
add_library(romface_pipeline STATIC
  pipeline/cli_io.cpp
  pipeline/output_set.cpp
  pipeline/trc_output.cpp
  pipeline/take_output.cpp
  pipeline/profile_cleaning.cpp
  pipeline/mapping_json.cpp
  pipeline/json_input.cpp
  pipeline/legacy_mapping.cpp
  pipeline/clip_limits.cpp
  pipeline/svg_report.cpp
  pipeline/report_input.cpp
  pipeline/profile_build.cpp
  pipeline/method_names.cpp
  pipeline/bake.cpp
  pipeline/mapping_suggest.cpp
  pipeline/mapping_attach.cpp
  pipeline/mapping_document.cpp
)
target_include_directories(romface_pipeline PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/pipeline)
target_link_libraries(romface_pipeline PUBLIC romface_io romface_clean romface_gltf
                      PRIVATE romface_runtime_shared nlohmann_json::nlohmann_json)
romface_target_warnings(romface_pipeline)

# The command-line tools.
if(ROMFACE_BUILD_TOOLS AND EXISTS "${CMAKE_CURRENT_SOURCE_DIR}/cli/CMakeLists.txt")
  add_subdirectory(cli)
endif()

# The Python module links the static libraries into a shared object: they are position
# independent.
set_target_properties(romface_io romface_clean romface_gltf romface_pipeline PROPERTIES
                      POSITION_INDEPENDENT_CODE ON)
if(ROMFACE_BUILD_TOOLS)
  add_subdirectory(python)
  set(ROMFACE_PYTHON_MODULE ${ROMFACE_PYTHON_MODULE} PARENT_SCOPE)
  set(ROMFACE_PYTHON_EXECUTABLE ${ROMFACE_PYTHON_EXECUTABLE} PARENT_SCOPE)
  if(ROMFACE_PYTHON_MODULE)
    add_subdirectory(blender)  # the Blender add-on, on the module
    set(ROMFACE_BLENDER_ZIP ${ROMFACE_BLENDER_ZIP} PARENT_SCOPE)
  endif()
endif()
