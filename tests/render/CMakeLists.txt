add_executable(render_test renderer_test.cc photo_test.cc png_writer_test.cc thread_context_test.cc)
target_link_libraries(render_test PRIVATE kpam2_render GTest::gtest_main)
# One ctest entry for the whole binary: each process pays ~0.2 s of start-up (loading OSMesa's
# LLVM and OpenCV's codecs), which per-test discovery would multiply by the number of tests.
add_test(NAME render_test COMMAND render_test)
set_tests_properties(render_test PROPERTIES TIMEOUT 60)

# The keyframes of whole runs (threads and --isolate) through the background writer.
add_executable(keyframes_test keyframes_test.cc)
target_link_libraries(keyframes_test PRIVATE kpam2_experiment GTest::gtest_main)
# One process per case: llvmpipe's shared state does not survive a fork() once the process has
# rendered (a child would wait forever on the parent's rasteriser threads), and the isolating
# parent never renders itself.
add_test(NAME keyframes_test_threads COMMAND keyframes_test --gtest_filter=KeyframesTest.AllLandBeforeTheRunReturns)
add_test(NAME keyframes_test_isolate COMMAND keyframes_test --gtest_filter=KeyframesTest.AllLandFromIsolatedChildren)
set_tests_properties(keyframes_test_threads keyframes_test_isolate PROPERTIES TIMEOUT 120)
