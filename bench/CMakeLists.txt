add_executable(platform_bench platform_bench.cc)
target_link_libraries(platform_bench PRIVATE kpam2_sim benchmark::benchmark)
include(${CMAKE_CURRENT_SOURCE_DIR}/render.cmake)

add_executable(trial_bench trial_bench.cc)
target_link_libraries(trial_bench PRIVATE kpam2_experiment benchmark::benchmark)

# One ICP registration of the 6-DOF-pose baseline (registration library only).
add_executable(icp_bench icp_bench.cc)
target_include_directories(icp_bench PRIVATE ${CMAKE_SOURCE_DIR}/tests)
target_link_libraries(icp_bench PRIVATE kpam2_registration benchmark::benchmark)
