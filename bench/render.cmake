# Included from bench/CMakeLists.txt. Paths are relative to this file's directory, so the include
# works from any CMakeLists.
add_executable(render_bench ${CMAKE_CURRENT_LIST_DIR}/render_bench.cc)
target_link_libraries(render_bench PRIVATE kpam2_render benchmark::benchmark)
