# feaprep: detailed triangulated parts -> analysis-ready FE models (see docs/ and README.md).
cmake_minimum_required(VERSION 3.25)
project(feaprep VERSION 0.1.0 LANGUAGES CXX)

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
if(NOT CMAKE_BUILD_TYPE)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()

# The per-candidate math must give the same bits on every backend: no FMA contraction,
# no fast-math (STYLE.md, "Kernel math written once").
add_compile_options(-ffp-contract=off -fno-fast-math -Wall -Wextra)
# GCC 12 reports false -Wrestrict positives inside std::string concatenation (GCC bug 105329).
if(CMAKE_CXX_COMPILER_ID STREQUAL "GNU")
  add_compile_options(-Wno-restrict)
endif()

# Sanitizer builds (issue 7): FEAPREP_SANITIZE=address,undefined or thread instruments every
# target; scripts/sanitize.sh builds and runs the suite that way. System libraries (OpenMesh,
# VTK, TetGen, CHOLMOD) are not instrumented; their inline header code is.
set(FEAPREP_SANITIZE "" CACHE STRING "Sanitizers to build with (address,undefined | thread); empty: none")
if(FEAPREP_SANITIZE)
  add_compile_options(-fsanitize=${FEAPREP_SANITIZE} -fno-omit-frame-pointer -fno-sanitize-recover=all)
  add_link_options(-fsanitize=${FEAPREP_SANITIZE})
  add_compile_definitions(FEAPREP_SANITIZED)
endif()
# libFuzzer targets (tests/fuzz): clang only; scripts in tests/fuzz/ build and run them.
option(FEAPREP_BUILD_FUZZ "Build the libFuzzer targets of tests/fuzz (needs clang)" OFF)

option(FEAPREP_BUILD_TESTS "Build the test suite (needs CGAL, GoogleTest)" ON)
option(FEAPREP_BUILD_BENCH "Build the benchmarks in tests/bench (needs meshoptimizer, Google Benchmark)" ON)

# CGAL ships a FindOpenMesh.cmake that shadows OpenMesh's own config (FIELD-NOTES.md).
find_package(OpenMesh REQUIRED NO_MODULE)
find_package(Eigen3 REQUIRED NO_MODULE)
find_package(Threads REQUIRED)
find_package(CLI11 REQUIRED)
find_package(nlohmann_json REQUIRED)
find_package(tomlplusplus REQUIRED)
find_package(Ceres REQUIRED)
find_package(VTK REQUIRED COMPONENTS CommonCore CommonDataModel IOXML)

add_subdirectory(common)
add_subdirectory(kernels)
add_subdirectory(simplify)
add_subdirectory(fea)
add_subdirectory(loop)

if(FEAPREP_BUILD_TESTS)
  enable_testing()
  add_subdirectory(tests)
elseif(FEAPREP_BUILD_FUZZ)
  add_subdirectory(tests/fuzz)
endif()
