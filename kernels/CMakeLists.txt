# feaprep_kernels: per-candidate math (collapse_math.h, shared with OpenCL) and the backends.
add_library(feaprep_kernels cpu_backend.cpp)
target_link_libraries(feaprep_kernels PUBLIC feaprep_common PRIVATE Threads::Threads)

# The OpenCL backend (issue 6): the program's source is collapse_math.h followed by
# candidates.cl, embedded in the library (an installed feaprep has no source tree to read).
find_package(OpenCL)
if(OpenCL_FOUND)
  file(READ ${CMAKE_CURRENT_SOURCE_DIR}/collapse_math.h FEAPREP_CL_MATH)
  file(READ ${CMAKE_CURRENT_SOURCE_DIR}/candidates.cl FEAPREP_CL_KERNELS)
  configure_file(opencl_source.cpp.in ${CMAKE_CURRENT_BINARY_DIR}/opencl_source.cpp @ONLY)
  set_property(DIRECTORY APPEND PROPERTY CMAKE_CONFIGURE_DEPENDS collapse_math.h candidates.cl)
  target_sources(feaprep_kernels PRIVATE opencl_backend.cpp ${CMAKE_CURRENT_BINARY_DIR}/opencl_source.cpp)
  target_link_libraries(feaprep_kernels PRIVATE OpenCL::OpenCL)
  target_compile_definitions(feaprep_kernels PUBLIC FEAPREP_HAVE_OPENCL)
else()
  message(WARNING "OpenCL not found (Debian: ocl-icd-opencl-dev opencl-clhpp-headers): "
                  "--backend opencl falls back to the CPU")
  target_sources(feaprep_kernels PRIVATE no_opencl.cpp)
endif()
