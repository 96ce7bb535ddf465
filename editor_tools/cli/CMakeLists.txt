# The `romface` command-line tool: one executable, one file per subcommand (cmd_*.cpp), each
# registering itself with the command registry (command.h).
find_package(CLI11 REQUIRED)
find_package(nlohmann_json 3.9 REQUIRED)
file(GLOB ROMFACE_CLI_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
add_executable(romface_cli ${ROMFACE_CLI_SOURCES})
set_target_properties(romface_cli PROPERTIES OUTPUT_NAME romface)
target_include_directories(romface_cli PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(romface_cli PRIVATE romface_tools_core romface_gltf romface::runtime
                      CLI11::CLI11 nlohmann_json::nlohmann_json)
romface_target_warnings(romface_cli)
install(TARGETS romface_cli RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
