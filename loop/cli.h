// cli.h: the `feaprep` subcommands. Each adds itself to the CLI11 app and returns the
// callback main runs when it was chosen.
#pragma once

#include <functional>
#include <string>

#include <CLI/CLI.hpp>

namespace feaprep {

// Parses "1.3%" (a fraction of some reference: 0.013, *relative = true) or "0.05" (a plain
// number, *relative = false). Throws CLI::ValidationError naming the option.
double parse_amount(const std::string& option, const std::string& text, bool* relative);

// Throws Error(stage, path, ...) when the folder path would be written in does not exist.
void check_output_folder(const std::string& stage, const std::string& path);

// A CLI11 check for a --max-time / --max-memory value: the parser's complaint (loop/run_guard.h),
// so that a bad limit is a command-line error (exit 2).
CLI::Validator limit_check(const std::string& option, double (*parse)(const std::string&, const std::string&));

std::function<int()> add_simplify_command(CLI::App& app);
std::function<int()> add_mesh_command(CLI::App& app);
std::function<int()> add_solve_command(CLI::App& app);
std::function<int()> add_run_command(CLI::App& app);
std::function<int()> add_devices_command(CLI::App& app);

}  // namespace feaprep
