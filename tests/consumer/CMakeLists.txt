# A tiny consumer project, configured against an installed romface (see package_tests.cmake).
cmake_minimum_required(VERSION 3.20)
project(romface_consumer LANGUAGES C)
find_package(romface 0.1 CONFIG REQUIRED)
add_executable(consumer ${ROMFACE_CONSUMER_SOURCE})
target_link_libraries(consumer PRIVATE romface::runtime)
message(STATUS "romface ${romface_VERSION}: schemas in ${romface_SCHEMA_DIR}")
