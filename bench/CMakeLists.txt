add_executable(platform_bench platform_bench.cc)
target_link_libraries(platform_bench PRIVATE kpam2_sim benchmark::benchmark)
include(${CMAKE_CURRENT_SOURCE_DIR}/render.cmake)
