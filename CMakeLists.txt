cmake_minimum_required(VERSION 3.22)
project(kpam2 VERSION 0.1.0 LANGUAGES CXX)

set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()

option(KPAM2_BUILD_TESTS "Build the GoogleTest suite" ON)
option(KPAM2_BUILD_BENCH "Build the Google Benchmark suite" ON)
option(KPAM2_SANITIZE "Build with -fsanitize=address,undefined (every UBSan report is fatal)" OFF)
# The libFuzzer target for the scenario parser (fuzz/), clang only. Instruments all code for
# coverage (-fsanitize=fuzzer-no-link), so that one sanitizer build tree serves both the unit tests
# and the fuzzer (.ci/sanitize.sh); needs KPAM2_SANITIZE.
option(KPAM2_BUILD_FUZZ "Build the libFuzzer target fuzz/scenario_fuzz (clang, with KPAM2_SANITIZE)" OFF)

add_compile_options(-Wall -Wextra -Wno-unused-parameter)
if(KPAM2_SANITIZE)
  add_compile_options(-fsanitize=address,undefined -fno-sanitize-recover=all -fno-omit-frame-pointer)
  add_link_options(-fsanitize=address,undefined)
endif()
if(KPAM2_BUILD_FUZZ)
  if(NOT CMAKE_CXX_COMPILER_ID STREQUAL "Clang" OR NOT KPAM2_SANITIZE)
    message(FATAL_ERROR "KPAM2_BUILD_FUZZ needs clang and KPAM2_SANITIZE=ON (CC=clang-14 CXX=clang++-14)")
  endif()
  add_compile_options(-fsanitize=fuzzer-no-link)
endif()

find_package(PkgConfig REQUIRED)
# Bullet's double-precision build; carries -DBT_USE_DOUBLE_PRECISION. Plain find_package(Bullet)
# would pick the float libraries, and a mismatch links silently and corrupts memory.
pkg_check_modules(BULLET REQUIRED IMPORTED_TARGET bullet-float64)
pkg_check_modules(OSMESA REQUIRED IMPORTED_TARGET osmesa)
find_package(Eigen3 3.4 REQUIRED NO_MODULE)
find_package(urdfdom REQUIRED)
# tinyxml (urdfdom's own XML parser, libtinyxml-dev): the URDF's <transmission> elements, which
# urdfdom does not read.
find_library(TINYXML_LIBRARY tinyxml REQUIRED)
find_package(assimp REQUIRED)
find_package(CLI11 REQUIRED)
find_package(nlohmann_json 3.10 REQUIRED)
find_package(OpenCV REQUIRED COMPONENTS core imgproc imgcodecs videoio)
find_package(Threads REQUIRED)

# Version and git revision, baked into one generated source so that a new commit relinks only it.
execute_process(COMMAND git rev-parse --short=12 HEAD
  WORKING_DIRECTORY ${CMAKE_SOURCE_DIR} OUTPUT_VARIABLE KPAM2_GIT_REV
  OUTPUT_STRIP_TRAILING_WHITESPACE ERROR_QUIET)
# Dirty: a tracked source differs from the commit (results/, the outputs being re-made, do not count).
execute_process(COMMAND git status --porcelain --untracked-files=no -- . :!results
  WORKING_DIRECTORY ${CMAKE_SOURCE_DIR} OUTPUT_VARIABLE KPAM2_GIT_DIRTY
  OUTPUT_STRIP_TRAILING_WHITESPACE ERROR_QUIET)
if(NOT KPAM2_GIT_REV)
  set(KPAM2_GIT_REV "unknown")
elseif(KPAM2_GIT_DIRTY)
  set(KPAM2_GIT_REV "${KPAM2_GIT_REV}-dirty")
endif()
configure_file(lib/common/version.cc.in ${CMAKE_BINARY_DIR}/generated/version.cc @ONLY)

set(KPAM2_SOURCE_DIR ${CMAKE_SOURCE_DIR})
add_subdirectory(lib)
add_subdirectory(cli)
add_subdirectory(examples)

if(KPAM2_BUILD_TESTS)
  enable_testing()
  find_package(GTest REQUIRED)
  add_subdirectory(tests)
endif()
if(KPAM2_BUILD_BENCH)
  find_package(benchmark REQUIRED)
  add_subdirectory(bench)
endif()
if(KPAM2_BUILD_FUZZ)
  add_subdirectory(fuzz)
endif()
