# bad_input_test: `feaprep simplify IN OUT` on every file of catalogue.tsv must fail with one
# stderr line naming the file, the element and the reason, a non-zero exit and no output; the
# controls must succeed. Included from tests/CMakeLists.txt; needs the `feaprep` target.
# The binary STL files in files/ come from make_binary.py (rerun it and commit both).
find_package(GTest REQUIRED)
include(GoogleTest)

add_executable(bad_input_test bad_input_test.cpp)
target_compile_features(bad_input_test PRIVATE cxx_std_20)
target_link_libraries(bad_input_test PRIVATE GTest::gtest_main)
target_compile_definitions(bad_input_test PRIVATE
  FEAPREP_EXE="$<TARGET_FILE:feaprep>"
  BAD_INPUT_DIR="${CMAKE_CURRENT_SOURCE_DIR}")
# The test runs the binary; it does not link it, so say so.
add_dependencies(bad_input_test feaprep)

# NO_PRETTY_VALUES: the test names already are the file names (nan_vertex_obj).
gtest_discover_tests(bad_input_test
  NO_PRETTY_VALUES
  PROPERTIES LABELS regression TIMEOUT ${FEAPREP_TIMEOUT_60}
  DISCOVERY_TIMEOUT 30)
