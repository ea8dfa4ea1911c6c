# feaprep_loop: VTK output and the command line (the adaptive loop arrives with issue 5).
add_library(feaprep_loop vtk_out.cpp cli_simplify.cpp)
target_link_libraries(feaprep_loop PUBLIC feaprep_simplify CLI11::CLI11
                      PRIVATE nlohmann_json::nlohmann_json VTK::CommonCore VTK::CommonDataModel VTK::IOXML)

add_executable(feaprep main.cpp)
target_link_libraries(feaprep PRIVATE feaprep_loop)
