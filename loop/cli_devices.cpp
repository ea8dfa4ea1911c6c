// cli_devices.cpp: `feaprep devices`: the OpenCL devices --device can choose, numbered as
// --device takes them, or why there are none.
#include <cstdio>
#include <iostream>

#include <nlohmann/json.hpp>

#include "kernels/backend.h"
#include "loop/cli.h"

namespace feaprep {

std::function<int()> add_devices_command(CLI::App& app) {
  auto json = std::make_shared<bool>(false);
  CLI::App* c = app.add_subcommand(
      "devices",
      "List the OpenCL devices for `simplify --backend opencl --device N` (N is the number in the\n"
      "first column). A device needs double precision (fp64) for the OpenCL backend.");
  c->add_flag("--json", *json, "print the list as one JSON array on stdout");
  return [json] {
    std::string why;
    const auto devices = kernels::list_opencl_devices(&why);
    if (*json) {
      nlohmann::json out = nlohmann::json::array();
      for (const auto& d : devices)
        out.push_back({{"index", d.index}, {"platform", d.platform}, {"name", d.name}, {"version", d.version},
                       {"type", d.type}, {"fp64", d.fp64}, {"compute_units", d.compute_units},
                       {"global_memory", d.global_memory}});
      std::cout << out.dump() << "\n";
    } else if (devices.empty()) {
      std::cout << "no OpenCL device: " << why << "\n";
    } else {
      for (const auto& d : devices)
        std::printf("%2d  %-12s %s (%s, %s, %d compute units, %.1f GiB%s)\n", d.index, d.type.c_str(), d.name.c_str(),
                    d.platform.c_str(), d.version.c_str(), d.compute_units,
                    static_cast<double>(d.global_memory) / (1024.0 * 1024 * 1024), d.fp64 ? ", fp64" : ", no fp64");
    }
    return 0;
  };
}

}  // namespace feaprep
