// cli_simplify.cpp: `feaprep simplify IN OUT`: read, validate, tag regions, simplify, write.
// Nothing is written unless every stage before the write succeeded; the write itself goes
// to a temporary name first.
#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <iostream>

#include <nlohmann/json.hpp>

#include "common/error.h"
#include "kernels/backend.h"
#include "loop/cli.h"
#include "loop/vtk_out.h"
#include "simplify/mesh_io.h"
#include "simplify/regions.h"
#include "simplify/simplify.h"
#include "simplify/validate.h"

namespace feaprep {

double parse_amount(const std::string& option, const std::string& text, bool* relative) {
  std::string t = text;
  *relative = !t.empty() && t.back() == '%';
  if (*relative) t.pop_back();
  size_t used = 0;
  double x = 0;
  try {
    x = std::stod(t, &used);
  } catch (const std::exception&) {
    used = 0;
  }
  if (used == 0 || used != t.size() || !std::isfinite(x))
    throw CLI::ValidationError(option, "'" + text + "' is not a number or a percentage like 1.3%");
  return *relative ? x / 100.0 : x;
}

void check_output_folder(const std::string& stage, const std::string& path) {
  const auto dir = std::filesystem::path(path).parent_path();
  if (!dir.empty() && !std::filesystem::is_directory(dir))
    throw Error(stage, path, "", -1, "the output folder '" + dir.string() + "' does not exist");
}

namespace {

struct SimplifyArgs {
  std::string in, out, zone = "1.3%", radii_file, volume_tol = "0.1%", volume_ref = "enclosed";
  std::string backend = "cpu";
  int device = -1;
  std::string precision = "auto";
  std::vector<std::string> regions;
  double flip_angle = 80;
  bool collapse_boundary = false, no_general = false, json = false, quiet = false, verbose = false;
  long target_faces = 0;
  int max_passes = 0, threads = 0, parts = SimplifyOptions{}.parts;
};

// Wall time of the command's stages around the simplification, in seconds: on a large STL part
// reading (OpenMesh's reader welds the duplicated vertices) costs as much as simplifying.
struct StageTimes {
  double read = 0, validate = 0, build = 0, write = 0, command = 0;
};

nlohmann::json to_json(const SimplifySummary& s, const StageTimes& st, const ValidationReport& v,
                       const std::string& in, const std::string& out) {
  return {
      {"input", in},
      {"output", out},
      {"backend", s.backend},
      {"device", s.device},
      {"backend_notice", s.backend_notice},
      {"threads", s.threads_used},
      {"closed", v.closed()},
      {"boundary_edges", v.boundary_edges},
      {"components", v.components},
      {"passes", s.passes},
      {"parts", s.parts},
      {"passes_in_parts", s.passes_in_parts},
      {"compactions", s.compactions},
      {"termination", to_string(s.termination)},
      {"passes_streamed", s.passes_streamed},
      {"passes_on_host", s.passes_on_host},
      {"faces_in", s.faces_in},
      {"faces_out", s.faces_out},
      {"vertices_in", s.vertices_in},
      {"vertices_out", s.vertices_out},
      {"half_edge_removals", s.half_edge_removals},
      {"general_removals", s.general_removals},
      {"rejected", {{"kernel", s.rejected_kernel}, {"volume", s.rejected_volume},
                    {"topology", s.rejected_topology}, {"intersection", s.rejected_intersection}}},
      {"volume_in", s.volume_in},
      {"volume_out", s.volume_out},
      {"volume_change", s.volume_change},
      {"volume_budget", s.volume_budget},
      {"max_zone_use", s.max_zone_use},
      {"radius_min", s.radius_min},
      {"radius_max", s.radius_max},
      {"time", {{"select", s.t_select}, {"gather", s.t_gather}, {"kernels", s.t_kernels},
                {"apply", s.t_apply}, {"general", s.t_general}, {"total", s.t_total}, {"compact", s.t_compact}, {"parts", s.t_parts}, {"read", st.read},
                {"validate", st.validate}, {"build", st.build}, {"write", st.write}, {"command", st.command}}},
  };
}

int run(const SimplifyArgs& a) {
  using Clock = std::chrono::steady_clock;
  const auto t_start = Clock::now();
  auto t_stage = t_start;
  auto lap = [&] {  // seconds since the last lap
    const auto now = Clock::now();
    const double t = std::chrono::duration<double>(now - t_stage).count();
    t_stage = now;
    return t;
  };
  StageTimes times;
  // Check what can be checked before any work.
  const std::string out_ext = std::filesystem::path(a.out).extension().string();
  const bool to_vtp = out_ext == ".vtp" || out_ext == ".VTP";
  if (!to_vtp && !is_mesh_format(a.out))
    throw Error("simplify", a.out, "", -1, "unsupported output format '" + out_ext + "' (use .obj, .off, .stl, .ply or .vtp)");
  check_output_folder("simplify", a.out);

  SimplifyOptions o;
  o.zone = parse_amount("--zone", a.zone, &o.zone_relative);
  bool rel = false;
  o.volume_tol = parse_amount("--volume-tol", a.volume_tol, &rel);
  o.volume_ref_bbox = a.volume_ref == "bbox";
  o.max_flip_angle_deg = a.flip_angle;
  o.collapse_boundary = a.collapse_boundary;
  o.general_removal = !a.no_general;
  o.target_faces = a.target_faces;
  o.max_passes = a.max_passes;
  o.parts = a.parts;
  o.threads = a.threads;
  std::vector<RegionSelector> selectors;
  for (const auto& r : a.regions) selectors.push_back(parse_region(r));
  std::string why;
  if (!o.is_valid(&why)) throw Error("simplify", "", "", -1, "invalid option: " + why);

  lap();
  TriangleSoup soup = read_soup(a.in);
  times.read = lap();
  const ValidationReport rep = validate_soup(soup, a.in);
  times.validate = lap();
  Surface s;
  build_surface(soup, &s);
  soup = TriangleSoup{};
  if (!selectors.empty()) tag_regions(&s, selectors, rep.bbox_diagonal);
  times.build = lap();
  if (!a.radii_file.empty()) {
    o.radii = read_radii_file(a.radii_file);
    if (static_cast<long>(o.radii.size()) != rep.vertices)
      throw Error("radii", a.radii_file, "", -1,
                  "holds " + std::to_string(o.radii.size()) + " radii, " + a.in + " has " +
                      std::to_string(rep.vertices) + " vertices");
  }
  const std::vector<double> radii = resolve_radii(o, rep.vertices, rep.bbox_diagonal);
  kernels::BackendRequest request;
  request.kind = a.backend;
  request.threads = o.threads;
  request.device = a.device;
  request.precision = a.precision;
  std::string notice;
  auto backend = kernels::make_backend(request, &notice);
  if (!notice.empty()) std::cerr << "feaprep: " << notice << "\n";
  const SimplifySummary sum = simplify(&s, radii, o, backend.get());
  if (!sum.backend_notice.empty()) std::cerr << "feaprep: " << sum.backend_notice << "\n";

  lap();
  if (to_vtp) write_surface_vtp(s, radii, a.out);
  else write_mesh(s, a.out);
  times.write = lap();
  times.command = std::chrono::duration<double>(Clock::now() - t_start).count();

  if (a.json) {
    std::cout << to_json(sum, times, rep, a.in, a.out).dump() << "\n";
  } else if (!a.quiet) {
    std::cout << "input     " << a.in << ": " << rep.faces << " faces, "
              << (rep.closed() ? "closed" : "open (" + std::to_string(rep.boundary_edges) + " boundary edges)")
              << ", " << rep.components << " component(s)\n"
              << sum.full() << "  stages (s) read " << times.read << ", validate " << times.validate
              << ", build " << times.build << ", simplify " << sum.t_total << ", write " << times.write
              << ", command " << times.command << "\n"
              << "output    " << a.out << "\n";
    if (a.verbose) {
      std::cout << "pass  candidates  removed  faces_after  select  gather  kernels  apply (s)  (c: began by compacting;"
                   " s: kernels streamed; h: kernels on the CPU, a pass too small for the device)\n";
      for (size_t i = 0; i < sum.pass_log.size(); ++i) {
        const PassRecord& p = sum.pass_log[i];
        std::printf("%4zu  %10ld  %7ld  %11ld  %6.4f  %6.4f  %7.4f  %6.4f%s%s%s", i + 1, p.candidates, p.removed,
                    p.faces_after, p.t_select, p.t_gather, p.t_kernels, p.t_apply, p.compacted ? "  c" : "",
                    p.streamed ? "  s" : "", p.on_host ? "  h" : "");
        if (p.part >= 0) std::printf("  part %d", p.part);
        std::printf("\n");
      }
    }
  }
  return 0;
}

}  // namespace

std::function<int()> add_simplify_command(CLI::App& app) {
  auto a = std::make_shared<SimplifyArgs>();
  CLI::App* c = app.add_subcommand(
      "simplify",
      "Remove details from a closed (or open) triangle surface by half-edge collapse under error\n"
      "zones: every original vertex stays within its zone radius of the result, and the net\n"
      "volume change stays within the volume tolerance.\n"
      "Example: feaprep simplify part.stl part_simple.vtp --zone 1.3% --volume-tol 0.1%");
  c->add_option("IN", a->in, "input surface (.obj, .off, .stl, .ply)")->required();
  c->add_option("OUT", a->out, "output surface (.obj, .off, .stl, .ply, or .vtp with radius/region arrays)")
      ->required();
  c->add_option("--zone", a->zone,
                "error-zone radius: a length in model units, or a percentage of the bounding-box diagonal")
      ->capture_default_str();
  c->add_option("--radii", a->radii_file,
                "per-vertex radii: one line per input vertex, in file order (replaces --zone)");
  c->add_option("--volume-tol", a->volume_tol,
                "allowed net volume change: a fraction or a percentage of the reference volume; 100% disables it")
      ->capture_default_str();
  c->add_option("--volume-ref", a->volume_ref, "reference volume: enclosed, or bbox (the paper's form)")
      ->check(CLI::IsMember({"enclosed", "bbox"}))
      ->capture_default_str();
  c->add_option("--flip-angle", a->flip_angle, "largest angle (degrees) a surviving face may turn")
      ->capture_default_str();
  c->add_flag("--collapse-boundary", a->collapse_boundary,
              "open surfaces: let boundary vertices go (they move only along the boundary)");
  c->add_flag("--no-general-removal", a->no_general,
              "only half-edge collapses (no general re-triangulation once collapses stall)");
  c->add_option("--target-faces", a->target_faces, "stop once the face count is at or below N (0: no target)");
  c->add_option("--max-passes", a->max_passes, "stop after N passes (0: until nothing is removable)");
  c->add_option("--parts", a->parts,
                "a surface of 2,000 to 50,000 faces is first simplified in N parts side by side, then as a "
                "whole (1: as a whole only; the result depends on N, never on --threads)")
      ->capture_default_str();
  c->add_option("--region", a->regions,
                "tag faces: NAME=plane:px,py,pz,nx,ny,nz[,tol] | box:x0,y0,z0,x1,y1,z1 |\n"
                "cylinder:px,py,pz,ax,ay,az,r[,tol] | sphere:cx,cy,cz,r[,tol] | cone:nx,ny,nz,deg\n"
                "(repeatable; first match wins; region boundaries are kept)");
  c->add_option("--backend", a->backend,
                "where the per-candidate kernels run: cpu, opencl, or auto (OpenCL when a device is there);\n"
                "without a usable OpenCL device, opencl and auto fall back to cpu with a one-line notice")
      ->check(CLI::IsMember({"cpu", "opencl", "auto"}))
      ->capture_default_str();
  c->add_option("--device", a->device,
                "OpenCL device number from `feaprep devices` (-1: the first GPU with fp64, else the first)")
      ->capture_default_str();
  c->add_option("--opencl-precision", a->precision,
                "OpenCL kernels in double (same output as cpu), float (every verdict confirmed in double on\n"
                "the host; may choose differently), or auto: double where the device has fp64")
      ->check(CLI::IsMember({"auto", "double", "float"}))
      ->capture_default_str();
  c->add_option("--threads", a->threads, "CPU threads (0: all)")->capture_default_str();
  c->add_flag("--json", a->json, "print the summary as one JSON object on stdout");
  c->add_flag("--quiet", a->quiet, "print nothing on success");
  c->add_flag("--verbose", a->verbose, "also print one line per pass (counts and phase times)");
  return [a] { return run(*a); };
}

}  // namespace feaprep
