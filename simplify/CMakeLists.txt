# feaprep_simplify: the surface, its input/validation, regions, error zones and the passes.
add_library(feaprep_simplify
  mesh_io.cpp text_prescan.cpp ply_prescan.cpp validate.cpp regions.cpp error_zones.cpp curvature.cpp independent_set.cpp
  batch.cpp pass.cpp apply_collapse.cpp collapse_halfedge.cpp compact_surface.cpp compact_state.cpp general_removal.cpp parts.cpp simplify.cpp
  criteria/link_condition.cpp criteria/self_intersection.cpp)
target_link_libraries(feaprep_simplify PUBLIC feaprep_common feaprep_kernels OpenMeshCore
                      PRIVATE Threads::Threads)
