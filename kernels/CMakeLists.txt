# feaprep_kernels: per-candidate math (collapse_math.h, shared with OpenCL) and the backends.
add_library(feaprep_kernels cpu_backend.cpp)
target_link_libraries(feaprep_kernels PUBLIC feaprep_common PRIVATE Threads::Threads)
