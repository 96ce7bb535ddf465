# The romface runtime: a C99 API implemented in C++17 (GLM, nlohmann-json). It knows nothing of
# TRC files, glTF or windows.
find_package(glm REQUIRED)
find_package(nlohmann_json 3.9 REQUIRED)

add_library(romface_runtime
  src/result.cpp
  src/common.cpp
  src/crc32.cpp
  src/json_reader.cpp
  src/profile.cpp
  src/mapping.cpp
  src/take.cpp
  src/rigid.cpp
  src/rom_map.cpp
  src/prepare.cpp
  src/rig.cpp
  src/solver.cpp
)
add_library(romface::runtime ALIAS romface_runtime)
set_target_properties(romface_runtime PROPERTIES
  OUTPUT_NAME romface
  VERSION ${PROJECT_VERSION}
  SOVERSION ${PROJECT_VERSION_MAJOR}
  EXPORT_NAME runtime
  CXX_VISIBILITY_PRESET hidden
  VISIBILITY_INLINES_HIDDEN ON
  POSITION_INDEPENDENT_CODE ON)
target_include_directories(romface_runtime PUBLIC
  $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>
  $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
# Header-only and private: not part of the installed link interface.
target_link_libraries(romface_runtime PRIVATE $<BUILD_INTERFACE:glm::glm>
                      $<BUILD_INTERFACE:nlohmann_json::nlohmann_json>)
# A static runtime is C++ inside: C consumers of the installed package must link the C++ standard
# library (and libm) too, even from a project that enables only C.
if(NOT BUILD_SHARED_LIBS AND CMAKE_CXX_COMPILER_ID MATCHES "GNU|Clang")
  target_link_libraries(romface_runtime INTERFACE $<INSTALL_INTERFACE:stdc++> m)
endif()
# Bit-identical results across builds: no fused multiply-add contraction.
target_compile_options(romface_runtime PRIVATE $<$<CXX_COMPILER_ID:GNU,Clang>:-ffp-contract=off>)
if(BUILD_SHARED_LIBS)
  target_compile_definitions(romface_runtime PRIVATE ROMFACE_BUILDING_SHARED)
endif()
romface_target_warnings(romface_runtime)

# Internal headers the runtime shares with the in-tree tools (JSON message text); not installed.
add_library(romface_runtime_shared INTERFACE)
target_include_directories(romface_runtime_shared INTERFACE
  $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/shared>)
target_link_libraries(romface_runtime_shared INTERFACE $<BUILD_INTERFACE:nlohmann_json::nlohmann_json>)
target_link_libraries(romface_runtime PRIVATE $<BUILD_INTERFACE:romface_runtime_shared>)

# ---- install + export: find_package(romface CONFIG) -> romface::runtime; romface.pc ----------
include(CMakePackageConfigHelpers)
install(TARGETS romface_runtime EXPORT romfaceTargets
  ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR}
  LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR}
  RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR}
  INCLUDES DESTINATION ${CMAKE_INSTALL_INCLUDEDIR})
install(DIRECTORY include/romface DESTINATION ${CMAKE_INSTALL_INCLUDEDIR})
file(GLOB ROMFACE_SCHEMAS CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/schema/*.schema.json)
install(FILES ${ROMFACE_SCHEMAS} DESTINATION ${CMAKE_INSTALL_INCLUDEDIR}/romface)
install(EXPORT romfaceTargets NAMESPACE romface::
  DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/romface)
configure_package_config_file(${PROJECT_SOURCE_DIR}/cmake/romfaceConfig.cmake.in
  ${CMAKE_CURRENT_BINARY_DIR}/romfaceConfig.cmake
  INSTALL_DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/romface)
write_basic_package_version_file(${CMAKE_CURRENT_BINARY_DIR}/romfaceConfigVersion.cmake
  COMPATIBILITY SameMinorVersion)
install(FILES ${CMAKE_CURRENT_BINARY_DIR}/romfaceConfig.cmake
              ${CMAKE_CURRENT_BINARY_DIR}/romfaceConfigVersion.cmake
  DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/romface)
configure_file(${PROJECT_SOURCE_DIR}/cmake/romface.pc.in ${CMAKE_CURRENT_BINARY_DIR}/romface.pc @ONLY)
install(FILES ${CMAKE_CURRENT_BINARY_DIR}/romface.pc DESTINATION ${CMAKE_INSTALL_LIBDIR}/pkgconfig)
