# feaprep_fea: TetGen meshing and the linear-elastic solver (P1/P2 tetrahedra, CHOLMOD / PCG).
# TetGen and CHOLMOD ship no CMake config on Debian: find them by name (FIELD-NOTES.md).
find_path(TETGEN_INCLUDE_DIR tetgen.h REQUIRED)
find_library(TETGEN_LIBRARY tet REQUIRED)
find_path(CHOLMOD_INCLUDE_DIR cholmod.h PATH_SUFFIXES suitesparse REQUIRED)
find_library(CHOLMOD_LIBRARY cholmod REQUIRED)

add_library(feaprep_fea
  mesher.cpp
  tetgen_fix.cpp
  assemble.cpp
  boundary.cpp
  rigid_modes.cpp
  linear_solve.cpp
  two_level_pcg.cpp
  solve.cpp
  estimate.cpp
  ccx_deck.cpp)
target_include_directories(feaprep_fea PRIVATE ${TETGEN_INCLUDE_DIR} ${CHOLMOD_INCLUDE_DIR})
target_compile_definitions(feaprep_fea PRIVATE TETLIBRARY)
target_link_libraries(feaprep_fea PUBLIC feaprep_common Eigen3::Eigen Threads::Threads
                      PRIVATE ${TETGEN_LIBRARY} ${CHOLMOD_LIBRARY})
# tetgen_fix.cpp replaces tetgenmesh::freememory() (TetGen's double free on errors, see there):
# the executable must export it so that libtet.so's calls bind to it.
target_link_options(feaprep_fea INTERFACE "LINKER:--export-dynamic-symbol=_ZN10tetgenmesh10freememoryEv")
