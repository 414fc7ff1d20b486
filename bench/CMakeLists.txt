add_executable(platform_bench platform_bench.cc)
target_link_libraries(platform_bench PRIVATE kpam2_sim benchmark::benchmark)
include(${CMAKE_CURRENT_SOURCE_DIR}/render.cmake)

add_executable(trial_bench trial_bench.cc)
target_link_libraries(trial_bench PRIVATE kpam2_experiment benchmark::benchmark)
