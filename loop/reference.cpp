// reference.cpp: see reference.h.
#include "loop/reference.h"

#include <chrono>
#include <cstdio>

#include "common/error.h"
#include "fea/estimate.h"
#include "fea/mesher.h"
#include "fea/solve.h"
#include "loop/part_surface.h"
#include "loop/quantities.h"
#include "loop/vtk_out.h"

namespace feaprep {

namespace {

std::string percent(double x) {
  char b[32];
  std::snprintf(b, sizeof b, "%+.2f%%", 100 * x);
  return b;
}

}  // namespace

ReferenceRecord analyse_reference(const Study& st, const Surface& original, const std::vector<SizeSource>& sizes,
                                  const IterationRecord& last, double target_error, const std::string& units,
                                  const std::string& volume_path, const Progress& progress) {
  const auto t0 = std::chrono::steady_clock::now();
  progress("reference: meshing the original surface with the final size map", true);
  const fea::TriSurface tri = to_tri_surface(original, st.surface);
  fea::MeshOptions mo = st.mesh;
  if (!sizes.empty()) {  // (empty only when the loop stopped before a size map existed)
    mo.max_volume = 0;
    mo.point_size = sizes_from(sizes, tri.points);
  }
  fea::TetMesh mesh;
  try {
    mesh = fea::mesh_surface(tri, mo, nullptr);
  } catch (const Error& e) {
    throw Error("loop", st.surface, "", -1, "reference: TetGen could not mesh the original surface: " + e.reason());
  }
  progress("reference: solving " + std::to_string(mesh.num_tets()) + " tets", true);
  fea::SolveSummary ssum;
  const fea::Solution sol = fea::solve(mesh, st.model, st.solver, &ssum);
  fea::EstimateOptions eo = st.estimator;
  eo.target_error = target_error;
  const fea::Estimate est = fea::estimate_error(mesh, st.model.material, sol, eo, nullptr);
  write_volume_vtu(mesh, &sol, &est, units, volume_path);

  ReferenceRecord f;
  f.done = true;
  f.faces = static_cast<long>(tri.faces.size());
  f.tets = mesh.num_tets();
  f.dofs = ssum.dofs;
  f.compliance = 2 * ssum.strain_energy;
  f.max_von_mises = ssum.max_von_mises;
  f.max_von_mises_off_supports = max_von_mises_off_supports(mesh, st.model, sol);
  f.eta = est.eta;
  // relative differences, simplified minus original
  f.compliance_difference = (last.compliance - f.compliance) / f.compliance;
  f.max_von_mises_difference = (last.max_von_mises - f.max_von_mises) / f.max_von_mises;
  f.max_von_mises_off_supports_difference =
      (last.max_von_mises_off_supports - f.max_von_mises_off_supports) / f.max_von_mises_off_supports;
  f.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  char secs[32];
  std::snprintf(secs, sizeof secs, "%.1f s", f.seconds);
  progress("reference: " + std::to_string(f.dofs) + " DOFs; compliance differs by " + percent(f.compliance_difference) +
               ", max von Mises by " + percent(f.max_von_mises_difference) + " (away from the supports " +
               percent(f.max_von_mises_off_supports_difference) + "; " + secs + ")",
           false);
  return f;
}

}  // namespace feaprep
