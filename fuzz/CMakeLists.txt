# libFuzzer build of the scenario parser (kpam2::experiment::LoadScenario), standalone: configure
# with clang (CC=clang CXX=clang++ cmake -S fuzz -B build-fuzz), or run .ci/fuzz.sh. Compiles the
# parser's part of ../lib — kpam2_core's error and robot model sources, kpam2_objects, the mesh
# loader of kpam2_render, and the scenario sources of kpam2_experiment_io — instrumented for
# coverage with AddressSanitizer (+ LeakSanitizer) and UndefinedBehaviorSanitizer. The source lists
# mirror ../lib/CMakeLists.txt and ../lib/*/CMakeLists.txt; only what LoadScenario reaches is built.
cmake_minimum_required(VERSION 3.22)
project(kpam2_fuzz VERSION 0.1.0 LANGUAGES CXX)

if(NOT CMAKE_CXX_COMPILER_ID STREQUAL "Clang")
  message(FATAL_ERROR "the fuzz build needs clang (libFuzzer): CC=clang CXX=clang++ cmake -S fuzz -B build-fuzz")
endif()
set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
if(NOT CMAKE_BUILD_TYPE)
  set(CMAKE_BUILD_TYPE RelWithDebInfo CACHE STRING "Build type" FORCE)
endif()

get_filename_component(KPAM2_ROOT "${CMAKE_CURRENT_SOURCE_DIR}/.." ABSOLUTE)
set(LIB "${KPAM2_ROOT}/lib")

find_package(Eigen3 3.4 REQUIRED NO_MODULE)
find_package(urdfdom REQUIRED)
find_package(assimp REQUIRED)
find_package(nlohmann_json 3.10 REQUIRED)

# Sanitizers everywhere; every UBSan report aborts (a finding), as do ASan and LSan reports.
set(KPAM2_FUZZ_SANITIZERS -fsanitize=address,undefined -fno-sanitize-recover=all -fno-omit-frame-pointer)
add_compile_options(${KPAM2_FUZZ_SANITIZERS} -Wall -Wextra -Wno-unused-parameter)
add_link_options(-fsanitize=address,undefined)

set(KPAM2_GIT_REV "fuzz")
configure_file("${LIB}/common/version.cc.in" "${CMAKE_BINARY_DIR}/generated/version.cc" @ONLY)

# The library code under test: coverage-instrumented, without libFuzzer's main.
add_library(kpam2_fuzz_lib STATIC
  "${CMAKE_BINARY_DIR}/generated/version.cc"
  "${LIB}/common/error.cc"
  "${LIB}/robot/robot_model.cc"
  "${LIB}/render/mesh.cc"
  "${LIB}/objects/section.cc"
  "${LIB}/objects/solid.cc"
  "${LIB}/objects/object_instance.cc"
  "${LIB}/objects/peg_hole.cc"
  "${LIB}/objects/hole.cc"
  "${LIB}/objects/peg_params_json.cc"
  "${LIB}/objects/user_mesh.cc"
  "${LIB}/experiment/json_fields.cc"
  "${LIB}/experiment/scenario.cc"
)
target_include_directories(kpam2_fuzz_lib PUBLIC "${LIB}")
target_compile_options(kpam2_fuzz_lib PRIVATE -fsanitize=fuzzer-no-link)
target_compile_definitions(kpam2_fuzz_lib PUBLIC KPAM2_SOURCE_DIR="${KPAM2_ROOT}")
target_link_libraries(kpam2_fuzz_lib
  PUBLIC Eigen3::Eigen nlohmann_json::nlohmann_json
  PRIVATE urdfdom::urdfdom_model assimp::assimp
)

add_executable(scenario_fuzz scenario_fuzz.cc)
target_compile_options(scenario_fuzz PRIVATE -fsanitize=fuzzer)
target_link_options(scenario_fuzz PRIVATE -fsanitize=fuzzer,address,undefined)
target_compile_definitions(scenario_fuzz PRIVATE KPAM2_FUZZ_OBJECTS_DIR="${KPAM2_ROOT}/objects")
target_link_libraries(scenario_fuzz PRIVATE kpam2_fuzz_lib)
