// main.cpp: the feaprep command line. Errors in a stage are caught once here and printed as
// "stage: file: element N: reason"; exit codes: 0 success, 1 a stage failed (bad input,
// an option value outside its range, a write error), 2 the command line itself is wrong
// (unknown option, missing argument, a value that is not a number).
#include <cstdio>
#include <iostream>

#include <CLI/CLI.hpp>

#include "common/error.h"
#include "loop/cli.h"

int main(int argc, char** argv) {
  CLI::App app{
      "feaprep: turns detailed triangulated parts into analysis-ready FE models.\n"
      "Commands: simplify (remove details under error zones), mesh (TetGen), solve (a study\n"
      "file: mesh and linear-elastic analysis), run (the adaptive loop), devices (OpenCL devices).",
      "feaprep"};
  app.require_subcommand(1);
  app.set_version_flag("--version", "feaprep 0.1.0");
  auto run_simplify = feaprep::add_simplify_command(app);
  auto run_mesh = feaprep::add_mesh_command(app);
  auto run_solve = feaprep::add_solve_command(app);
  auto run_run = feaprep::add_run_command(app);
  auto run_devices = feaprep::add_devices_command(app);
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    const int code = app.exit(e);
    return code == 0 ? 0 : 2;
  }
  try {
    if (app.got_subcommand("simplify")) return run_simplify();
    if (app.got_subcommand("mesh")) return run_mesh();
    if (app.got_subcommand("solve")) return run_solve();
    if (app.got_subcommand("run")) return run_run();
    if (app.got_subcommand("devices")) return run_devices();
  } catch (const CLI::Error& e) {
    // an option value that does not parse (e.g. --zone abc): the command line is wrong
    std::cerr << "feaprep: " << e.what() << "\n";
    return 2;
  } catch (const feaprep::Error& e) {
    std::cerr << e.what() << "\n";
    return 1;
  } catch (const std::exception& e) {
    std::cerr << "feaprep: " << e.what() << "\n";
    return 1;
  }
  return 2;
}
