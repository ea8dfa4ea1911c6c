# Tests (GoogleTest, CTest labels: unit, property, regression, slow) and benchmarks.
find_package(GTest REQUIRED)
include(GoogleTest)

# Test timeouts, scaled for sanitizer builds (they run 3 to 10 times slower):
# FEAPREP_TIMEOUT_<seconds> is the timeout a plain build gives that test.
if(FEAPREP_SANITIZE)
  set(_timeout_scale 8)
else()
  set(_timeout_scale 1)
endif()
foreach(_t 60 120 300 600 900)
  math(EXPR FEAPREP_TIMEOUT_${_t} "${_t} * ${_timeout_scale}")
endforeach()

add_subdirectory(check)
add_subdirectory(bad_input)
add_subdirectory(fuzz)

# Where the optional extra parts live (../shared/data beside the checkout); tests skip
# cleanly when it is absent.
set(FEAPREP_SHARED_DATA "${PROJECT_SOURCE_DIR}/../shared/data" CACHE PATH "Extra test parts")


# Unit tests of the library, one file per source file.
add_executable(unit_tests
  kernels/collapse_math_test.cpp
  simplify/self_intersection_test.cpp
  simplify/validate_test.cpp
  simplify/prescan_test.cpp
  simplify/simplify_test.cpp
  simplify/independent_set_test.cpp
  simplify/compact_state_test.cpp
  simplify/batch_test.cpp
  simplify/error_zones_test.cpp
  simplify/link_condition_test.cpp
  common/counting_sort_test.cpp
  common/parallel_for_test.cpp)
target_include_directories(unit_tests PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(unit_tests PRIVATE feaprep_simplify GTest::gtest_main)
target_compile_definitions(unit_tests PRIVATE FEAPREP_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
                           FEAPREP_SHARED_DATA="${FEAPREP_SHARED_DATA}")
gtest_discover_tests(unit_tests PROPERTIES LABELS unit TIMEOUT ${FEAPREP_TIMEOUT_120})

# Property tests: the invariants of every output, checked by feaprep_check (CGAL) and by the
# tetgen program (Debian package tetgen) when it is installed.
find_program(FEAPREP_TETGEN_EXE tetgen)
if(NOT FEAPREP_TETGEN_EXE)
  set(FEAPREP_TETGEN_EXE "")
  message(WARNING "tetgen not found: the invariants tests do not check that TetGen accepts the outputs")
endif()
add_executable(invariants_test simplify/invariants_test.cpp)
target_include_directories(invariants_test PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(invariants_test PRIVATE GTest::gtest_main nlohmann_json::nlohmann_json)
target_compile_definitions(invariants_test PRIVATE
  FEAPREP_EXE="$<TARGET_FILE:feaprep>" FEAPREP_CHECK="$<TARGET_FILE:feaprep_check>"
  FEAPREP_SOURCE_DIR="${PROJECT_SOURCE_DIR}" FEAPREP_SHARED_DATA="${FEAPREP_SHARED_DATA}"
  FEAPREP_TETGEN="${FEAPREP_TETGEN_EXE}")
add_dependencies(invariants_test feaprep feaprep_check)
# (FEAPREP_OPENCL_HOST_BELOW=0: every OpenCL pass on the device, none left to the CPU for
# being small, so that the kernels are what the OpenCL tests compare; kernels/opencl_backend.cpp)
gtest_discover_tests(invariants_test PROPERTIES LABELS property TIMEOUT ${FEAPREP_TIMEOUT_600}
                     ENVIRONMENT FEAPREP_OPENCL_HOST_BELOW=0)

if(FEAPREP_BUILD_BENCH AND EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/bench/CMakeLists.txt)
  add_subdirectory(bench)
endif()

# kernels/collapse_math.h must stay valid OpenCL C 1.2, in double and in float.
find_program(FEAPREP_CLANG NAMES clang-14 clang)
if(FEAPREP_CLANG)
  foreach(_precision double float)
    set(_flag "")
    if(_precision STREQUAL float)
      set(_flag -DFEAPREP_FLOAT)
    endif()
    add_test(NAME collapse_math_is_opencl_c.${_precision}
             COMMAND ${FEAPREP_CLANG} -x cl -cl-std=CL1.2 -Xclang -finclude-default-header -fsyntax-only
                     -Werror ${_flag} -I${PROJECT_SOURCE_DIR} ${CMAKE_CURRENT_SOURCE_DIR}/kernels/collapse_math_probe.cl)
    set_tests_properties(collapse_math_is_opencl_c.${_precision} PROPERTIES LABELS unit)
    # the OpenCL backend's program as the host builds it: collapse_math.h, then candidates.cl
    add_test(NAME candidates_cl_is_opencl_c.${_precision}
             COMMAND ${FEAPREP_CLANG} -x cl -cl-std=CL1.2 -Xclang -finclude-default-header -fsyntax-only
                     -Werror ${_flag} -include ${PROJECT_SOURCE_DIR}/kernels/collapse_math.h
                     ${PROJECT_SOURCE_DIR}/kernels/candidates.cl)
    set_tests_properties(candidates_cl_is_opencl_c.${_precision} PROPERTIES LABELS unit)
  endforeach()
else()
  message(WARNING "clang not found: the OpenCL C check of kernels/collapse_math.h is not run")
endif()

# The command line as a user runs it (VTK reads the .vtp back; the CGAL checker checks).
add_executable(cli_tests loop/cli_simplify_test.cpp loop/cli_opencl_test.cpp)
target_include_directories(cli_tests PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(cli_tests PRIVATE GTest::gtest_main nlohmann_json::nlohmann_json
                      VTK::CommonCore VTK::CommonDataModel VTK::IOXML)
target_compile_definitions(cli_tests PRIVATE
  FEAPREP_EXE="$<TARGET_FILE:feaprep>" FEAPREP_CHECK="$<TARGET_FILE:feaprep_check>"
  FEAPREP_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
add_dependencies(cli_tests feaprep feaprep_check)
gtest_discover_tests(cli_tests PROPERTIES LABELS regression TIMEOUT ${FEAPREP_TIMEOUT_300}
                     ENVIRONMENT FEAPREP_OPENCL_HOST_BELOW=0)

# fea/: TetGen meshing and the linear-elastic solver.
add_executable(fea_tests fea/mesher_test.cpp fea/solver_test.cpp fea/estimator_test.cpp)
target_include_directories(fea_tests PRIVATE ${PROJECT_SOURCE_DIR})
target_link_libraries(fea_tests PRIVATE feaprep_fea GTest::gtest_main)
gtest_discover_tests(fea_tests PROPERTIES LABELS unit TIMEOUT ${FEAPREP_TIMEOUT_300} COST 50)

# Cross-check against CalculiX (Debian calculix-ccx), an independent solver.
find_program(FEAPREP_CCX_EXE ccx)
if(NOT FEAPREP_CCX_EXE)
  set(FEAPREP_CCX_EXE "")
  message(WARNING "ccx not found: the CalculiX cross-checks are skipped")
endif()
add_executable(ccx_crosscheck_test fea/ccx_crosscheck_test.cpp)
target_include_directories(ccx_crosscheck_test PRIVATE ${PROJECT_SOURCE_DIR})
target_link_libraries(ccx_crosscheck_test PRIVATE feaprep_fea GTest::gtest_main)
target_compile_definitions(ccx_crosscheck_test PRIVATE FEAPREP_CCX="${FEAPREP_CCX_EXE}")
gtest_discover_tests(ccx_crosscheck_test PROPERTIES LABELS property TIMEOUT ${FEAPREP_TIMEOUT_300})

# feaprep mesh / feaprep solve as a user runs them.
add_executable(cli_solve_tests loop/cli_solve_test.cpp loop/cli_run_test.cpp loop/cli_faults_test.cpp)
target_include_directories(cli_solve_tests PRIVATE ${PROJECT_SOURCE_DIR})
target_link_libraries(cli_solve_tests PRIVATE GTest::gtest_main nlohmann_json::nlohmann_json Eigen3::Eigen
                      VTK::CommonCore VTK::CommonDataModel VTK::IOXML)
target_compile_definitions(cli_solve_tests PRIVATE FEAPREP_EXE="$<TARGET_FILE:feaprep>")
add_dependencies(cli_solve_tests feaprep)
# COST: CTest starts the costlier tests first. A fresh clone has no timings of its own yet, and
# in declaration order the longest runs started last and ran alone at the end (CI: a minute).
gtest_discover_tests(cli_solve_tests PROPERTIES LABELS regression TIMEOUT ${FEAPREP_TIMEOUT_300} COST 100
                     ENVIRONMENT FEAPREP_OPENCL_HOST_BELOW=0)

# feaprep run on the bundled examples: convergence, radii, --reference, --resume after a kill.
add_executable(loop_examples_tests loop/loop_examples_test.cpp)
target_include_directories(loop_examples_tests PRIVATE ${PROJECT_SOURCE_DIR})
target_link_libraries(loop_examples_tests PRIVATE feaprep_simplify GTest::gtest_main nlohmann_json::nlohmann_json
                      VTK::CommonCore VTK::CommonDataModel VTK::IOXML)
target_compile_definitions(loop_examples_tests PRIVATE FEAPREP_EXE="$<TARGET_FILE:feaprep>"
                           FEAPREP_CHECK="$<TARGET_FILE:feaprep_check>" FEAPREP_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
add_dependencies(loop_examples_tests feaprep feaprep_check)
gtest_discover_tests(loop_examples_tests PROPERTIES LABELS regression TIMEOUT ${FEAPREP_TIMEOUT_900} COST 1000)

# The pieces of the adaptive loop (loop/): radius update, size map lookup, curvature, fit, state.
add_executable(loop_parts_tests loop/loop_parts_test.cpp)
target_include_directories(loop_parts_tests PRIVATE ${PROJECT_SOURCE_DIR})
target_link_libraries(loop_parts_tests PRIVATE feaprep_loop GTest::gtest_main)
gtest_discover_tests(loop_parts_tests PROPERTIES LABELS unit TIMEOUT ${FEAPREP_TIMEOUT_120})

# The test files that only run the command and read back what it wrote do no work of their own
# worth optimising: they are compiled at -O0 (GoogleTest's macros compile twice as fast; under
# ASan cli_faults_test.cpp 13.4 -> 6.9 s, clang). The tests that compute reference values
# themselves keep the build's optimisation (at -O0 the FE tests ran 2-4 times longer under
# ASan), as does loop_examples_test.cpp (it measures distances on the examples' outputs).
set_source_files_properties(loop/cli_simplify_test.cpp loop/cli_opencl_test.cpp loop/cli_solve_test.cpp
                            loop/cli_run_test.cpp loop/cli_faults_test.cpp simplify/invariants_test.cpp
                            PROPERTIES COMPILE_OPTIONS -O0)

# Everything the tests labelled unit or property need: the threaded parts, which
# scripts/sanitize.sh builds and runs under ThreadSanitizer (it builds only this target).
# A new executable with unit or property tests goes here too.
add_custom_target(feaprep_threaded_tests
  DEPENDS unit_tests invariants_test feaprep feaprep_check fea_tests ccx_crosscheck_test loop_parts_tests)
