// cli_mesh.cpp: `feaprep mesh SURFACE OUT.vtu`: read, validate, tag regions, tetrahedralize
// with TetGen, write the volume mesh (.vtu) with the boundary regions.
#include <cstdio>
#include <filesystem>
#include <iostream>

#include <nlohmann/json.hpp>

#include "common/error.h"
#include "fea/mesher.h"
#include "loop/cli.h"
#include "loop/part_surface.h"
#include "loop/study.h"
#include "loop/vtk_out.h"

namespace feaprep {

namespace {

struct MeshArgs {
  std::string in, out, size_from;
  std::vector<std::string> regions;
  double size = 0, max_volume = 0, radius_edge = 2.0, min_dihedral = 0;
  int order = 1;
  bool no_quality = false, json = false, quiet = false, verbose = false;
};

void check_output(const std::string& out, const char* ext, const char* stage) {
  namespace fs = std::filesystem;
  if (fs::path(out).extension() != ext)
    throw Error(stage, out, "", -1, std::string("the output must be a ") + ext + " file");
  check_output_folder(stage, out);
}

int run(const MeshArgs& a) {
  check_output(a.out, ".vtu", "mesh");
  fea::MeshOptions o;
  o.order = a.order;
  o.quality = !a.no_quality;
  o.radius_edge_ratio = a.radius_edge;
  o.min_dihedral_deg = a.min_dihedral;
  o.max_volume = a.max_volume;
  if (a.size < 0) throw Error("mesh", "", "", -1, "invalid option: --size must be >= 0");
  if (a.size > 0 && o.max_volume == 0) o.max_volume = max_volume_for_size(a.size);
  o.verbose = a.verbose;
  if (!a.size_from.empty()) o.size = read_size_field(a.size_from);
  std::string why;
  if (!o.is_valid(&why)) throw Error("mesh", "", "", -1, "invalid option: " + why);
  std::vector<RegionSelector> selectors;
  for (const auto& r : a.regions) selectors.push_back(parse_region(r));

  const fea::TriSurface s = read_part_surface(a.in, selectors);
  fea::MeshSummary sum;
  const fea::TetMesh m = fea::mesh_surface(s, o, &sum);
  write_volume_vtu(m, nullptr, nullptr, "", a.out);

  const std::vector<long> per_region = fea::boundary_faces_per_region(m);
  if (a.json) {
    nlohmann::json regions = nlohmann::json::object();
    for (size_t r = 1; r < m.region_names.size(); ++r) regions[m.region_names[r]] = r < per_region.size() ? per_region[r] : 0;
    std::cout << nlohmann::json{{"input", a.in},
                                {"output", a.out},
                                {"switches", sum.switches},
                                {"order", m.order},
                                {"nodes", sum.nodes},
                                {"tets", sum.tets},
                                {"boundary_faces", sum.boundary_faces},
                                {"volume", sum.volume},
                                {"min_dihedral_deg", sum.min_dihedral_deg},
                                {"max_dihedral_deg", sum.max_dihedral_deg},
                                {"region_faces", regions},
                                {"seconds", sum.seconds}}
                     .dump()
              << "\n";
  } else if (!a.quiet) {
    std::printf("input     %s: %ld faces\n", a.in.c_str(), sum.surface_faces);
    std::printf("tetgen    -%s\n", sum.switches.c_str());
    std::printf("mesh      %ld nodes, %ld %s tets, %ld boundary faces, volume %.6g\n", sum.nodes, sum.tets,
                m.order == 2 ? "10-node" : "4-node", sum.boundary_faces, sum.volume);
    std::printf("quality   dihedral angles %.2f to %.2f degrees\n", sum.min_dihedral_deg, sum.max_dihedral_deg);
    for (size_t r = 1; r < m.region_names.size(); ++r)
      std::printf("region    %s: %ld boundary faces\n", m.region_names[r].c_str(), r < per_region.size() ? per_region[r] : 0);
    std::printf("time      %.3f s\noutput    %s\n", sum.seconds, a.out.c_str());
  }
  return 0;
}

}  // namespace

std::function<int()> add_mesh_command(CLI::App& app) {
  auto a = std::make_shared<MeshArgs>();
  CLI::App* c = app.add_subcommand(
      "mesh",
      "Tetrahedralize a closed triangle surface with TetGen. Face regions (--region) become\n"
      "boundary-face regions of the volume mesh.\n"
      "Example: feaprep mesh part.stl part.vtu --size 2 --order 2 --region fixed=plane:0,0,0,1,0,0");
  c->add_option("SURFACE", a->in, "closed input surface (.obj, .off, .stl, .ply)")->required();
  c->add_option("OUT", a->out, "output volume mesh (.vtu)")->required();
  c->add_option("--size", a->size, "target edge length (sets the largest tet volume to that of a regular tet)");
  c->add_option("--size-from", a->size_from,
                "follow the size field (point array target_size) of an earlier `feaprep solve --estimate` result");
  c->add_option("--max-volume", a->max_volume, "largest tet volume (TetGen -a; 0: no limit)")->capture_default_str();
  c->add_option("--order", a->order, "1: 4-node tets, 2: 10-node tets")->check(CLI::IsMember({1, 2}))->capture_default_str();
  c->add_option("--radius-edge", a->radius_edge, "quality bound on the radius-edge ratio (TetGen -q)")->capture_default_str();
  c->add_option("--min-dihedral", a->min_dihedral, "quality bound on the smallest dihedral angle, degrees (0: TetGen's)")
      ->capture_default_str();
  c->add_flag("--no-quality", a->no_quality, "no quality refinement (no -q)");
  c->add_option("--region", a->regions, "tag faces, as for `feaprep simplify --region` (repeatable)");
  c->add_flag("--json", a->json, "print the summary as one JSON object on stdout");
  c->add_flag("--quiet", a->quiet, "print nothing on success");
  c->add_flag("--verbose", a->verbose, "let TetGen report its progress (on stderr)");
  return [a] { return run(*a); };
}

}  // namespace feaprep
