# Header-only pieces every module uses: the one error type and assertions.
add_library(feaprep_common INTERFACE)
target_include_directories(feaprep_common INTERFACE ${PROJECT_SOURCE_DIR})
