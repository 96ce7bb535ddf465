# Benchmarks (Google Benchmark): every bench/bench_*.cpp is one executable. Not tests: run them
# in Release, e.g. build/bench/bench_solve. Figures are copied into docs/performance.md.
find_package(benchmark REQUIRED)
find_package(glm REQUIRED)
file(GLOB ROMFACE_BENCHES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/bench_*.cpp)
# bench_roundtrip measures through tests/support/roundtrip.h (it needs the tools' pipeline).
include(${PROJECT_SOURCE_DIR}/tests/support/roundtrip.cmake)
if(NOT TARGET romface_roundtrip)
  list(REMOVE_ITEM ROMFACE_BENCHES ${CMAKE_CURRENT_SOURCE_DIR}/bench_roundtrip.cpp)
endif()
foreach(src ${ROMFACE_BENCHES})
  get_filename_component(name ${src} NAME_WE)
  add_executable(${name} ${src})
  target_link_libraries(${name} PRIVATE benchmark::benchmark romface::runtime glm::glm)
  if(TARGET romface_tools_core)
    target_link_libraries(${name} PRIVATE romface_tools_core)
  endif()
  target_include_directories(${name} PRIVATE ${CMAKE_CURRENT_SOURCE_DIR} ${PROJECT_SOURCE_DIR}/tests/support)
  target_compile_definitions(${name} PRIVATE
    ROMFACE_SAMPLE_DATA_DIR="${PROJECT_SOURCE_DIR}/samples/data"
    ROMFACE_SHARED_DIR="${PROJECT_SOURCE_DIR}/../shared")
  romface_target_warnings(${name})
endforeach()
if(TARGET bench_roundtrip)
  target_link_libraries(bench_roundtrip PRIVATE romface_roundtrip)
endif()
