add_executable(render_test renderer_test.cc photo_test.cc png_writer_test.cc)
target_link_libraries(render_test PRIVATE kpam2_render GTest::gtest_main)
# One ctest entry for the whole binary: each process pays ~0.2 s of start-up (loading OSMesa's
# LLVM and OpenCV's codecs), which per-test discovery would multiply by the number of tests.
add_test(NAME render_test COMMAND render_test)
set_tests_properties(render_test PROPERTIES TIMEOUT 60)
