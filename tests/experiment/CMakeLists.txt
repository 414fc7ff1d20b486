add_executable(experiment_io_test
  scenario_test.cc
  trial_record_test.cc
  tables_test.cc
)
target_link_libraries(experiment_io_test PRIVATE kpam2_experiment GTest::gtest_main)
gtest_discover_tests(experiment_io_test DISCOVERY_TIMEOUT 60)
