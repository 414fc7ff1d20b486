add_executable(render_test renderer_test.cc)
target_link_libraries(render_test PRIVATE kpam2_render GTest::gtest_main)
include(GoogleTest)
gtest_discover_tests(render_test DISCOVERY_TIMEOUT 60)
