# feaprep_loop: VTK output and the command line (the adaptive loop arrives with issue 5).
add_library(feaprep_loop vtk_out.cpp cli_simplify.cpp cli_mesh.cpp cli_solve.cpp study.cpp part_surface.cpp
            adaptive.cpp radii_fit.cpp radii_update.cpp size_to_radii.cpp nearest_face.cpp loop_state.cpp loop_report.cpp quantities.cpp reference.cpp cli_run.cpp run_guard.cpp cli_devices.cpp)
target_link_libraries(feaprep_loop PUBLIC feaprep_simplify feaprep_fea CLI11::CLI11 tomlplusplus::tomlplusplus Ceres::ceres
                      PRIVATE nlohmann_json::nlohmann_json VTK::CommonCore VTK::CommonDataModel VTK::IOXML)

add_executable(feaprep main.cpp)
target_link_libraries(feaprep PRIVATE feaprep_loop)
