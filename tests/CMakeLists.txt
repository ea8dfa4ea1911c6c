# Tests (GoogleTest, CTest labels: unit, property, regression, slow) and benchmarks.
find_package(GTest REQUIRED)
include(GoogleTest)
add_subdirectory(check)
