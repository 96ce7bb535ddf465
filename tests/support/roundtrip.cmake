# romface_roundtrip: issue 25's round trip through the bundled MakeHuman head (roundtrip.h), a
# static library for tests/tools/roundtrip_makehuman.cpp and bench/bench_roundtrip.cpp. Included
# by tests/tools and bench; defined once.
if(NOT TARGET romface_roundtrip AND TARGET romface_pipeline)
  find_package(glm REQUIRED)
  find_package(nlohmann_json 3.9 REQUIRED)
  add_library(romface_roundtrip STATIC ${CMAKE_CURRENT_LIST_DIR}/roundtrip.cpp
              ${CMAKE_CURRENT_LIST_DIR}/roundtrip_skin.cpp)
  target_include_directories(romface_roundtrip PUBLIC ${CMAKE_CURRENT_LIST_DIR})
  target_link_libraries(romface_roundtrip PUBLIC romface_pipeline glm::glm
                        nlohmann_json::nlohmann_json)
  romface_target_warnings(romface_roundtrip)
endif()
