// loop_report.cpp: the files of loop_report.h.
#include "loop/loop_report.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <sstream>

#include <nlohmann/json.hpp>

#include "common/atomic_file.h"
#include "common/error.h"

namespace feaprep {

namespace {

using nlohmann::json;

void write_text(const std::string& path, const std::string& text) {
  write_atomically(path, [&](const std::string& tmp) {
    std::ofstream out(tmp);
    out << text;
    out.flush();
    if (!out) throw Error("write", path, "", -1, "write failed (disk full?)");
  });
}

json to_json(const IterationRecord& r) {
  return {{"iteration", r.iteration}, {"faces", r.faces}, {"tets", r.tets}, {"dofs", r.dofs}, {"eta", r.eta},
          {"max_von_mises", r.max_von_mises}, {"max_von_mises_off_supports", r.max_von_mises_off_supports},
          {"compliance", r.compliance}, {"qoi", r.qoi}, {"qoi_change", r.qoi_change}, {"volume_change", r.volume_change},
          {"max_zone_use", r.max_zone_use}, {"max_radius_change", r.max_radius_change},
          {"max_radius_proposed", r.max_radius_proposed}, {"radius_min", r.radius_min},
          {"radius_max", r.radius_max},
          {"radii", {{"grown", r.radii_grown}, {"shrunk", r.radii_shrunk}, {"reversed", r.radii_reversed},
                     {"held", r.radii_held}}},
          {"eta_oscillation", r.eta_oscillation}, {"size_map_kept", r.size_map_kept}, {"size_map_capped", r.size_map_capped}, {"shape_settled", r.shape_settled}, {"tetgen_retries", r.tetgen_retries},
          {"tetgen_local_shrinks", r.tetgen_local_shrinks},
          {"fit", {{"iterations", r.fit.iterations}, {"initial_cost", r.fit.initial_cost},
                   {"final_cost", r.fit.final_cost}, {"seconds", r.fit.seconds}, {"report", r.fit.report}}},
          {"time", {{"simplify", r.t_simplify}, {"mesh", r.t_mesh}, {"solve", r.t_solve},
                    {"estimate", r.t_estimate}, {"fit", r.t_fit}, {"total", r.t_total}}},
          {"surface", iteration_file(r.iteration, "surface.vtp")},
          {"volume", iteration_file(r.iteration, "volume.vtu")}};
}

IterationRecord from_json(const json& j) {
  IterationRecord r;
  r.iteration = j.at("iteration");
  r.faces = j.at("faces");
  r.tets = j.at("tets");
  r.dofs = j.at("dofs");
  r.eta = j.at("eta");
  r.max_von_mises = j.at("max_von_mises");
  r.max_von_mises_off_supports = j.at("max_von_mises_off_supports");
  r.qoi = j.at("qoi");
  r.qoi_change = j.at("qoi_change");
  r.compliance = j.at("compliance");
  r.volume_change = j.at("volume_change");
  r.max_zone_use = j.at("max_zone_use");
  r.max_radius_change = j.at("max_radius_change");
  r.max_radius_proposed = j.at("max_radius_proposed");
  r.radius_min = j.at("radius_min");
  r.radius_max = j.at("radius_max");
  const json& rd = j.at("radii");
  r.radii_grown = rd.at("grown");
  r.radii_shrunk = rd.at("shrunk");
  r.radii_reversed = rd.at("reversed");
  r.radii_held = rd.at("held");
  r.eta_oscillation = j.at("eta_oscillation");
  r.size_map_kept = j.at("size_map_kept");
  r.size_map_capped = j.at("size_map_capped");
  r.shape_settled = j.at("shape_settled");
  r.tetgen_retries = j.at("tetgen_retries");
  r.tetgen_local_shrinks = j.at("tetgen_local_shrinks");
  const json& f = j.at("fit");
  r.fit.iterations = f.at("iterations");
  r.fit.initial_cost = f.at("initial_cost");
  r.fit.final_cost = f.at("final_cost");
  r.fit.seconds = f.at("seconds");
  r.fit.report = f.at("report");
  const json& t = j.at("time");
  r.t_simplify = t.at("simplify");
  r.t_mesh = t.at("mesh");
  r.t_solve = t.at("solve");
  r.t_estimate = t.at("estimate");
  r.t_fit = t.at("fit");
  r.t_total = t.at("total");
  return r;
}

// Two panels: eta (log scale) with the target, and DOFs and simplified faces (log scale).
std::string convergence_svg(const LoopSummary& s, double target) {
  const int W = 640, H = 520, L = 70, R = 20, T = 30, PH = 190, GAP = 60;
  const size_t n = s.iterations.size();
  auto xpos = [&](double k) { return L + (n > 1 ? (k - 1) / (n - 1) : 0.5) * (W - L - R); };
  std::ostringstream o;
  o << "<svg xmlns=\"http://www.w3.org/2000/svg\" width=\"" << W << "\" height=\"" << H
    << "\" font-family=\"sans-serif\" font-size=\"12\">\n<rect width=\"100%\" height=\"100%\" fill=\"white\"/>\n";
  auto panel = [&](int top, const std::vector<std::vector<double>>& series, const std::vector<std::string>& names,
                   const std::vector<std::string>& colours, const std::string& title, double ref) {
    double lo = 1e300, hi = -1e300;
    for (const auto& v : series)
      for (double y : v)
        if (y > 0) lo = std::min(lo, y), hi = std::max(hi, y);
    if (ref > 0) lo = std::min(lo, ref), hi = std::max(hi, ref);
    if (!(lo < 1e300)) lo = 1, hi = 10;
    double a = std::floor(std::log10(lo)), b = std::ceil(std::log10(hi));
    if (b <= a) b = a + 1;
    auto ypos = [&](double y) { return top + PH - (std::log10(y) - a) / (b - a) * PH; };
    o << "<text x=\"" << L << "\" y=\"" << top - 8 << "\" font-weight=\"bold\">" << title << "</text>\n";
    o << "<rect x=\"" << L << "\" y=\"" << top << "\" width=\"" << W - L - R << "\" height=\"" << PH
      << "\" fill=\"none\" stroke=\"black\"/>\n";
    for (double e = a; e <= b; ++e) {
      o << "<line x1=\"" << L << "\" x2=\"" << W - R << "\" y1=\"" << ypos(std::pow(10, e)) << "\" y2=\""
        << ypos(std::pow(10, e)) << "\" stroke=\"#ddd\"/>\n";
      o << "<text x=\"" << L - 6 << "\" y=\"" << ypos(std::pow(10, e)) + 4 << "\" text-anchor=\"end\">1e" << e
        << "</text>\n";
    }
    for (size_t k = 1; k <= n; ++k)
      o << "<text x=\"" << xpos(k) << "\" y=\"" << top + PH + 16 << "\" text-anchor=\"middle\">" << k << "</text>\n";
    if (ref > 0)
      o << "<line x1=\"" << L << "\" x2=\"" << W - R << "\" y1=\"" << ypos(ref) << "\" y2=\"" << ypos(ref)
        << "\" stroke=\"#c00\" stroke-dasharray=\"6,4\"/>\n<text x=\"" << W - R - 4 << "\" y=\"" << ypos(ref) - 4
        << "\" text-anchor=\"end\" fill=\"#c00\">target " << ref << "</text>\n";
    for (size_t q = 0; q < series.size(); ++q) {
      o << "<polyline fill=\"none\" stroke=\"" << colours[q] << "\" stroke-width=\"2\" points=\"";
      for (size_t k = 0; k < n; ++k)
        if (series[q][k] > 0) o << xpos(k + 1) << "," << ypos(series[q][k]) << " ";
      o << "\"/>\n";
      for (size_t k = 0; k < n; ++k)
        if (series[q][k] > 0)
          o << "<circle cx=\"" << xpos(k + 1) << "\" cy=\"" << ypos(series[q][k]) << "\" r=\"3\" fill=\""
            << colours[q] << "\"/>\n";
      o << "<text x=\"" << L + 10 + 110 * q << "\" y=\"" << top + 16 << "\" fill=\"" << colours[q] << "\">"
        << names[q] << "</text>\n";
    }
  };
  std::vector<double> eta, dofs, faces;
  for (const auto& r : s.iterations) eta.push_back(r.eta), dofs.push_back(r.dofs), faces.push_back(r.faces);
  panel(T, {eta}, {"eta"}, {"#1f5fbf"}, "relative energy-norm error eta", target);
  panel(T + PH + GAP, {dofs, faces}, {"DOFs", "surface faces"}, {"#2a8c3a", "#8c5a2a"}, "problem size", 0);
  o << "<text x=\"" << W / 2 << "\" y=\"" << H - 8 << "\" text-anchor=\"middle\">iteration</text>\n</svg>\n";
  return o.str();
}

}  // namespace

std::string iteration_file(int k, const char* what) {
  char b[64];
  std::snprintf(b, sizeof b, "iter_%03d_%s", k, what);
  return b;
}

void write_loop_outputs(const std::string& dir, const Study& st, const LoopOptions& o, const LoopSummary& sum) {
  std::string csv =
      "iteration,faces,tets,dofs,eta,max_von_mises,max_von_mises_off_supports,compliance,volume_change,max_zone_use,max_radius_change,"
      "max_radius_proposed,radius_min,radius_max,radii_reversed,radii_held,eta_oscillation,tetgen_retries,"
      "t_simplify,t_mesh,t_solve,t_estimate,t_fit,t_total\n";
  json iters = json::array();
  std::string pvd_s, pvd_v;
  for (const IterationRecord& r : sum.iterations) {
    char line[640];
    std::snprintf(line, sizeof line,
                  "%d,%ld,%ld,%ld,%.6g,%.6g,%.6g,%.6g,%.6g,%.6g,%.6g,%.6g,%.6g,%.6g,%ld,%ld,%d,%d,%.3f,%.3f,%.3f,%.3f,%.3f,%.3f\n",
                  r.iteration, r.faces, r.tets, r.dofs, r.eta, r.max_von_mises, r.max_von_mises_off_supports,
                  r.compliance, r.volume_change,
                  r.max_zone_use, r.max_radius_change, r.max_radius_proposed, r.radius_min, r.radius_max,
                  r.radii_reversed, r.radii_held, r.eta_oscillation ? 1 : 0, r.tetgen_retries, r.t_simplify, r.t_mesh,
                  r.t_solve, r.t_estimate, r.t_fit, r.t_total);
    csv += line;
    iters.push_back(to_json(r));
    const std::string step = "    <DataSet timestep=\"" + std::to_string(r.iteration) + "\" file=\"";
    pvd_s += step + iteration_file(r.iteration, "surface.vtp") + "\"/>\n";
    pvd_v += step + iteration_file(r.iteration, "volume.vtu") + "\"/>\n";
  }
  auto pvd = [](const std::string& sets) {
    return "<?xml version=\"1.0\"?>\n<VTKFile type=\"Collection\" version=\"0.1\">\n  <Collection>\n" + sets +
           "  </Collection>\n</VTKFile>\n";
  };
  write_text(dir + "/convergence.csv", csv);
  write_text(dir + "/convergence.svg", convergence_svg(sum, o.target_error));
  write_text(dir + "/surface.pvd", pvd(pvd_s));
  write_text(dir + "/volume.pvd", pvd(pvd_v));
  json report = {{"study", st.path},
                 {"surface", st.surface},
                 {"options",
                  {{"target_error", o.target_error}, {"kappa", o.kappa}, {"max_iterations", o.max_iterations},
                   {"radius_tol", o.radius_tol}, {"volume_tol", o.volume_tol}, {"safety", o.safety},
                   {"radius_growth", o.radius_growth}, {"max_elements", o.max_elements}, {"curvature_cap", o.curvature_cap}, {"qoi", o.qoi},
                   {"qoi_tol", o.qoi_tol}, {"smoothness", o.fit.smoothness},
                   {"damping", o.fit.damping}, {"huber", o.fit.huber}}},
                 {"converged", sum.converged},
                 {"reason", sum.reason},
                 {"seconds", sum.seconds},
                 {"resumed_from", sum.resumed_from},
                 {"iterations", iters}};
  if (sum.reference.done) {
    const ReferenceRecord& f = sum.reference;
    report["reference"] = {{"faces", f.faces}, {"tets", f.tets}, {"dofs", f.dofs}, {"compliance", f.compliance},
                           {"max_von_mises", f.max_von_mises},
                           {"max_von_mises_off_supports", f.max_von_mises_off_supports}, {"eta", f.eta},
                           {"compliance_difference", f.compliance_difference},
                           {"max_von_mises_difference", f.max_von_mises_difference},
                           {"max_von_mises_off_supports_difference", f.max_von_mises_off_supports_difference},
                           {"seconds", f.seconds},
                           {"volume", "reference_volume.vtu"}};
  }
  write_text(dir + "/report.json", report.dump(2) + "\n");
}

std::vector<IterationRecord> read_loop_records(const std::string& path) {
  std::ifstream in(path);
  if (!in) throw Error("resume", path, "", -1, "no report.json: nothing to resume (run without --resume)");
  std::vector<IterationRecord> out;
  try {
    const json j = json::parse(in);
    for (const json& it : j.at("iterations")) out.push_back(from_json(it));
  } catch (const json::exception& e) {
    throw Error("resume", path, "", -1, std::string("not a feaprep loop report: ") + e.what());
  }
  return out;
}

}  // namespace feaprep
