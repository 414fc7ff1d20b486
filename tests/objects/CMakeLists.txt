add_executable(objects_test
  section_test.cc
  peg_test.cc
  hole_test.cc
  json_test.cc
  user_mesh_test.cc
  lego_test.cc
  eraser_test.cc
)
target_link_libraries(objects_test PRIVATE kpam2_objects kpam2_render GTest::gtest_main)
include(GoogleTest)
gtest_discover_tests(objects_test DISCOVERY_TIMEOUT 60)
