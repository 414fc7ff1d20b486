# libFuzzer target for the scenario parser (kpam2::experiment::LoadScenario), added by the top-level
# CMakeLists.txt with -DKPAM2_BUILD_FUZZ=ON -DKPAM2_SANITIZE=ON and clang: the libraries are then
# instrumented for coverage (-fsanitize=fuzzer-no-link) and built with AddressSanitizer (+
# LeakSanitizer) and UndefinedBehaviorSanitizer, as for the sanitizer unit tests. .ci/sanitize.sh
# builds it in build-asan/ and .ci/fuzz.sh runs it.
add_executable(scenario_fuzz scenario_fuzz.cc)
target_compile_options(scenario_fuzz PRIVATE -fsanitize=fuzzer)
target_link_options(scenario_fuzz PRIVATE -fsanitize=fuzzer)
target_compile_definitions(scenario_fuzz PRIVATE KPAM2_FUZZ_OBJECTS_DIR="${KPAM2_SOURCE_DIR}/objects")
target_link_libraries(scenario_fuzz PRIVATE kpam2_experiment)
