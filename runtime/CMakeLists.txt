# The romface runtime: a C99 API implemented in C++17 (GLM, nlohmann-json). It knows nothing of
# TRC files, glTF or windows.
find_package(glm REQUIRED)
find_package(nlohmann_json 3.9 REQUIRED)

# Static by default (an engine links it in); ROMFACE_BUILD_SHARED (top level) builds
# libromface.so, which exports the romface_* C API and nothing else.
if(ROMFACE_BUILD_SHARED)
  set(ROMFACE_RUNTIME_TYPE SHARED)
else()
  set(ROMFACE_RUNTIME_TYPE STATIC)
endif()
add_library(romface_runtime ${ROMFACE_RUNTIME_TYPE}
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
  src/face_fit.cpp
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
# A static runtime is C++ inside: C consumers of the installed package must link the C++ runtime
# too (what the C++ compiler links beyond the C compiler's: -lstdc++ -lm for GCC), even from a
# project that enables only C. romface.pc lists them in Libs for the same reason.
set(ROMFACE_CXX_RUNTIME_LIBS "")
if(NOT ROMFACE_BUILD_SHARED)
  set(ROMFACE_CXX_RUNTIME_LIBS ${CMAKE_CXX_IMPLICIT_LINK_LIBRARIES})
  if(CMAKE_C_IMPLICIT_LINK_LIBRARIES)
    list(REMOVE_ITEM ROMFACE_CXX_RUNTIME_LIBS ${CMAKE_C_IMPLICIT_LINK_LIBRARIES})
  endif()
  list(REMOVE_DUPLICATES ROMFACE_CXX_RUNTIME_LIBS)
  foreach(lib ${ROMFACE_CXX_RUNTIME_LIBS})
    target_link_libraries(romface_runtime INTERFACE $<INSTALL_INTERFACE:${lib}>)
  endforeach()
endif()
# Bit-identical results across builds: no fused multiply-add contraction.
target_compile_options(romface_runtime PRIVATE $<$<CXX_COMPILER_ID:GNU,Clang>:-ffp-contract=off>)
# The shared library's ABI is the C API only. The header makes its declarations default-visible
# and everything else compiles hidden (above); the version script also hides what the hidden
# visibility cannot (libstdc++'s template instantiations: namespace std is default-visible), and
# nothing may stay undefined. No exception leaves it: every entry point catches (guarded()).
if(ROMFACE_BUILD_SHARED AND CMAKE_CXX_COMPILER_ID MATCHES "GNU|Clang" AND NOT APPLE)
  target_link_options(romface_runtime PRIVATE
    "LINKER:--version-script=${CMAKE_CURRENT_SOURCE_DIR}/romface.map" "LINKER:--no-undefined"
    "LINKER:--exclude-libs,ALL")
  set_property(TARGET romface_runtime APPEND PROPERTY LINK_DEPENDS
               ${CMAKE_CURRENT_SOURCE_DIR}/romface.map)
endif()
romface_target_warnings(romface_runtime)

# Internal headers the runtime shares with the in-tree tools (JSON message text); not installed.
add_library(romface_runtime_shared INTERFACE)
target_include_directories(romface_runtime_shared INTERFACE
  $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/shared>)
target_link_libraries(romface_runtime_shared INTERFACE $<BUILD_INTERFACE:nlohmann_json::nlohmann_json>)
target_link_libraries(romface_runtime PRIVATE $<BUILD_INTERFACE:romface_runtime_shared>)

# ---- install + export: find_package(romface CONFIG) -> romface::runtime; romface.pc ----------
# The header in include/romface, the library in lib, the JSON Schemas in share/romface/schema
# (GNUInstallDirs). Both package files find the prefix from where they are, so an installed tree
# can be moved.
include(CMakePackageConfigHelpers)
set(ROMFACE_CMAKE_INSTALL_DIR ${CMAKE_INSTALL_LIBDIR}/cmake/romface)
set(ROMFACE_SCHEMA_INSTALL_DIR ${CMAKE_INSTALL_DATADIR}/romface/schema)
install(TARGETS romface_runtime EXPORT romfaceTargets
  ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR}
  LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR}
  RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR}
  INCLUDES DESTINATION ${CMAKE_INSTALL_INCLUDEDIR})
install(DIRECTORY include/romface DESTINATION ${CMAKE_INSTALL_INCLUDEDIR})
file(GLOB ROMFACE_SCHEMAS CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/schema/*.schema.json)
install(FILES ${ROMFACE_SCHEMAS} DESTINATION ${ROMFACE_SCHEMA_INSTALL_DIR})
install(EXPORT romfaceTargets NAMESPACE romface:: DESTINATION ${ROMFACE_CMAKE_INSTALL_DIR})
configure_package_config_file(${PROJECT_SOURCE_DIR}/cmake/romfaceConfig.cmake.in
  ${CMAKE_CURRENT_BINARY_DIR}/romfaceConfig.cmake
  INSTALL_DESTINATION ${ROMFACE_CMAKE_INSTALL_DIR}
  PATH_VARS ROMFACE_SCHEMA_INSTALL_DIR)
write_basic_package_version_file(${CMAKE_CURRENT_BINARY_DIR}/romfaceConfigVersion.cmake
  COMPATIBILITY SameMinorVersion)
install(FILES ${CMAKE_CURRENT_BINARY_DIR}/romfaceConfig.cmake
              ${CMAKE_CURRENT_BINARY_DIR}/romfaceConfigVersion.cmake
  DESTINATION ${ROMFACE_CMAKE_INSTALL_DIR})

# romface.pc: prefix=${pcfiledir}/../.. (as many ../ as the libdir is deep), so a moved tree
# works; absolute install dirs (-DCMAKE_INSTALL_LIBDIR=/usr/lib64) make it fixed instead.
if(IS_ABSOLUTE "${CMAKE_INSTALL_LIBDIR}" OR IS_ABSOLUTE "${CMAKE_INSTALL_INCLUDEDIR}" OR
   IS_ABSOLUTE "${CMAKE_INSTALL_DATADIR}")
  set(ROMFACE_PC_PREFIX "${CMAKE_INSTALL_PREFIX}")
  set(ROMFACE_PC_LIBDIR "${CMAKE_INSTALL_FULL_LIBDIR}")
  set(ROMFACE_PC_INCLUDEDIR "${CMAKE_INSTALL_FULL_INCLUDEDIR}")
  set(ROMFACE_PC_SCHEMADIR "${CMAKE_INSTALL_FULL_DATADIR}/romface/schema")
else()
  file(RELATIVE_PATH ROMFACE_PC_UP "/${CMAKE_INSTALL_LIBDIR}/pkgconfig" "/")
  string(REGEX REPLACE "/$" "" ROMFACE_PC_UP "${ROMFACE_PC_UP}")
  set(ROMFACE_PC_PREFIX "\${pcfiledir}/${ROMFACE_PC_UP}")
  set(ROMFACE_PC_LIBDIR "\${prefix}/${CMAKE_INSTALL_LIBDIR}")
  set(ROMFACE_PC_INCLUDEDIR "\${prefix}/${CMAKE_INSTALL_INCLUDEDIR}")
  set(ROMFACE_PC_SCHEMADIR "\${prefix}/${ROMFACE_SCHEMA_INSTALL_DIR}")
endif()
# Plain `pkg-config --libs` is what users type: a static library's C++ runtime is in Libs.
set(ROMFACE_PC_LIBS "-L\${libdir} -lromface")
foreach(lib ${ROMFACE_CXX_RUNTIME_LIBS})
  string(APPEND ROMFACE_PC_LIBS " -l${lib}")
endforeach()
configure_file(${PROJECT_SOURCE_DIR}/cmake/romface.pc.in ${CMAKE_CURRENT_BINARY_DIR}/romface.pc @ONLY)
install(FILES ${CMAKE_CURRENT_BINARY_DIR}/romface.pc DESTINATION ${CMAKE_INSTALL_LIBDIR}/pkgconfig)
