# romface editor tools. romface_tools_core is the offline library the command-line tools are built
# on: TRC reading/writing, gap fill, Butterworth filtfilt. It links the runtime (one-way layers:
# the tools call the runtime's shared math, never the reverse).
find_package(FastFloat REQUIRED)

add_library(romface_tools_core STATIC
  core/trc.cpp
  core/trc_write.cpp
  core/gapfill.cpp
  core/butterworth.cpp
)
target_compile_features(romface_tools_core PUBLIC cxx_std_17)
target_include_directories(romface_tools_core PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/core)
target_link_libraries(romface_tools_core
  PUBLIC romface::runtime
  PRIVATE FastFloat::fast_float)
romface_target_warnings(romface_tools_core)
