// vtk_out.cpp: see vtk_out.h.
#include "loop/vtk_out.h"

#include <vtkCellArray.h>
#include <vtkCellData.h>
#include <vtkDoubleArray.h>
#include <vtkFieldData.h>
#include <vtkIntArray.h>
#include <vtkNew.h>
#include <vtkSmartPointer.h>
#include <vtkPointData.h>
#include <vtkPoints.h>
#include <vtkPolyData.h>
#include <vtkStringArray.h>
#include <vtkUnstructuredGrid.h>
#include <vtkXMLPolyDataWriter.h>
#include <vtkXMLUnstructuredGridReader.h>
#include <vtkXMLUnstructuredGridWriter.h>
#include <vtkIdList.h>
#include <filesystem>
#include <cmath>
#include <vtkCellType.h>

#include "common/atomic_file.h"
#include "common/error.h"

namespace feaprep {

void write_surface_vtp(const Surface& s, const std::vector<double>& radii, const std::string& path,
                       const std::vector<VertexArray>& extra, const std::vector<VertexArray>& cells) {
  const Mesh& m = s.mesh;
  vtkNew<vtkPoints> points;
  points->SetDataTypeToDouble();
  vtkNew<vtkDoubleArray> radius;
  radius->SetName("radius");
  vtkNew<vtkIntArray> original_vertex;
  original_vertex->SetName("original_vertex");
  std::vector<vtkIdType> id(m.n_vertices(), -1);
  for (auto v : m.vertices()) {
    const auto& p = m.point(v);
    id[v.idx()] = points->InsertNextPoint(p[0], p[1], p[2]);
    const int ov = m.property(s.original_vertex, v);
    original_vertex->InsertNextValue(ov);
    radius->InsertNextValue(ov < static_cast<int>(radii.size()) ? radii[ov] : 0.0);
  }
  std::vector<vtkSmartPointer<vtkDoubleArray>> extras;
  for (const VertexArray& e : extra) {
    auto a = vtkSmartPointer<vtkDoubleArray>::New();
    a->SetName(e.name.c_str());
    for (auto v : m.vertices()) {
      const int ov = m.property(s.original_vertex, v);
      a->InsertNextValue(ov < static_cast<int>(e.values->size()) ? (*e.values)[ov] : 0.0);
    }
    extras.push_back(a);
  }
  vtkNew<vtkCellArray> triangles;
  vtkNew<vtkIntArray> region, original_face;
  region->SetName("region");
  original_face->SetName("original_face");
  for (auto f : m.faces()) {
    vtkIdType tri[3];
    int k = 0;
    for (auto v : m.fv_range(f)) tri[k++] = id[v.idx()];
    triangles->InsertNextCell(3, tri);
    region->InsertNextValue(m.property(s.region, f));
    original_face->InsertNextValue(m.property(s.original_face, f));
  }
  vtkNew<vtkPolyData> poly;
  poly->SetPoints(points);
  poly->SetPolys(triangles);
  poly->GetPointData()->AddArray(radius);
  poly->GetPointData()->AddArray(original_vertex);
  for (auto& a : extras) poly->GetPointData()->AddArray(a);
  poly->GetCellData()->AddArray(region);
  poly->GetCellData()->AddArray(original_face);
  for (const VertexArray& c : cells) {
    FEAPREP_ASSERT(c.values->size() == m.n_faces());
    auto a = vtkSmartPointer<vtkDoubleArray>::New();
    a->SetName(c.name.c_str());
    for (double v : *c.values) a->InsertNextValue(v);
    poly->GetCellData()->AddArray(a);
  }
  vtkNew<vtkStringArray> names;
  names->SetName("region_names");
  for (const auto& n : s.region_names) names->InsertNextValue(n.empty() ? "(untagged)" : n);
  poly->GetFieldData()->AddArray(names);

  write_atomically(path, [&](const std::string& tmp) {
    vtkNew<vtkXMLPolyDataWriter> w;
    w->SetFileName(tmp.c_str());
    w->SetInputData(poly);
    w->SetDataModeToAppended();
    w->EncodeAppendedDataOff();
    if (w->Write() != 1) throw Error("write", path, "", -1, "VTK could not write the file");
  });
}

namespace {

vtkNew<vtkDoubleArray> array(const char* name, int components, long tuples) {
  vtkNew<vtkDoubleArray> a;
  a->SetName(name);
  a->SetNumberOfComponents(components);
  a->SetNumberOfTuples(tuples);
  return a;
}

void name_tensor(vtkDoubleArray* a) {
  const char* c[6] = {"XX", "YY", "ZZ", "XY", "YZ", "XZ"};
  for (int k = 0; k < 6; ++k) a->SetComponentName(k, c[k]);
}

void name_principal(vtkDoubleArray* a) {
  const char* c[3] = {"1st", "2nd", "3rd"};
  for (int k = 0; k < 3; ++k) a->SetComponentName(k, c[k]);
}

}  // namespace

void write_volume_vtu(const fea::TetMesh& m, const fea::Solution* sol, const fea::Estimate* est,
                      const std::string& units, const std::string& path) {
  const long nn = m.num_nodes(), ne = m.num_tets();
  vtkNew<vtkPoints> points;
  points->SetDataTypeToDouble();
  points->SetNumberOfPoints(nn);
  for (long i = 0; i < nn; ++i) points->SetPoint(i, m.nodes[i][0], m.nodes[i][1], m.nodes[i][2]);
  vtkNew<vtkUnstructuredGrid> grid;
  grid->SetPoints(points);
  grid->Allocate(ne);
  const int npe = m.nodes_per_tet();
  const int type = m.order == 2 ? VTK_QUADRATIC_TETRA : VTK_TETRA;
  for (long e = 0; e < ne; ++e) {
    vtkIdType ids[10];
    for (int a = 0; a < npe; ++a) ids[a] = m.tet(e)[a];
    grid->InsertNextCell(type, npe, ids);
  }
  vtkNew<vtkIntArray> region;
  region->SetName("region");
  region->SetNumberOfTuples(nn);
  region->FillValue(0);
  for (long f = 0; f < m.num_faces(); ++f)
    for (int a = 0; a < m.nodes_per_face(); ++a) {
      const int node = m.face(f)[a], r = m.face_region[f];
      const int old = region->GetValue(node);
      if (r > 0 && (old == 0 || r < old)) region->SetValue(node, r);
    }
  grid->GetPointData()->AddArray(region);
  if (sol) {
    auto u = array("displacement", 3, nn);
    auto s = array("stress", 6, nn);
    auto vm = array("von_mises", 1, nn);
    auto p = array("principal_stress", 3, nn);
    name_tensor(s);
    name_principal(p);
    for (long i = 0; i < nn; ++i) {
      for (int k = 0; k < 3; ++k) u->SetComponent(i, k, sol->u[3 * i + k]);
      for (int k = 0; k < 6; ++k) s->SetComponent(i, k, sol->node_stress[i][k]);
      vm->SetValue(i, sol->node_von_mises[i]);
      for (int k = 0; k < 3; ++k) p->SetComponent(i, k, sol->node_principal[i][k]);
    }
    grid->GetPointData()->AddArray(u);
    grid->GetPointData()->SetVectors(u);
    grid->GetPointData()->AddArray(s);
    grid->GetPointData()->AddArray(vm);
    grid->GetPointData()->AddArray(p);
    auto cs = array("stress", 6, ne);
    auto ce = array("strain", 6, ne);
    auto cvm = array("von_mises", 1, ne);
    auto cp = array("principal_stress", 3, ne);
    auto w = array("strain_energy_density", 1, ne);
    name_tensor(cs);
    name_tensor(ce);
    name_principal(cp);
    for (long e = 0; e < ne; ++e) {
      for (int k = 0; k < 6; ++k) {
        cs->SetComponent(e, k, sol->element_stress[e][k]);
        ce->SetComponent(e, k, sol->element_strain[e][k]);
      }
      cvm->SetValue(e, sol->element_von_mises[e]);
      for (int k = 0; k < 3; ++k) cp->SetComponent(e, k, sol->element_principal[e][k]);
      w->SetValue(e, sol->element_energy_density[e]);
    }
    for (auto* a : {cs.Get(), ce.Get(), cvm.Get(), cp.Get(), w.Get()}) grid->GetCellData()->AddArray(a);
  }
  if (est) {
    auto rs = array("recovered_stress", 6, nn);
    auto ts = array("target_size", 1, nn);
    name_tensor(rs);
    for (long i = 0; i < nn; ++i) {
      for (int k = 0; k < 6; ++k) rs->SetComponent(i, k, est->recovered_stress[i][k]);
      ts->SetValue(i, est->target_size[i]);
    }
    grid->GetPointData()->AddArray(rs);
    grid->GetPointData()->AddArray(ts);
    auto ee = array("element_error", 1, ne);
    auto ed = array("error_density", 1, ne);
    for (long e = 0; e < ne; ++e) {
      ee->SetValue(e, est->element_error[e]);
      ed->SetValue(e, est->error_density[e]);
    }
    grid->GetCellData()->AddArray(ee);
    grid->GetCellData()->AddArray(ed);
  }
  vtkNew<vtkStringArray> names;
  names->SetName("region_names");
  for (const auto& n : m.region_names) names->InsertNextValue(n.empty() ? "(untagged)" : n);
  grid->GetFieldData()->AddArray(names);
  vtkNew<vtkStringArray> unit;
  unit->SetName("units");
  unit->InsertNextValue(units);
  grid->GetFieldData()->AddArray(unit);

  write_atomically(path, [&](const std::string& tmp) {
    vtkNew<vtkXMLUnstructuredGridWriter> wr;
    wr->SetFileName(tmp.c_str());
    wr->SetInputData(grid);
    wr->SetDataModeToAppended();
    wr->EncodeAppendedDataOff();
    if (wr->Write() != 1) throw Error("write", path, "", -1, "VTK could not write the file");
  });
}

fea::SizeField read_size_field(const std::string& path) {
  if (!std::filesystem::exists(path)) throw Error("mesh", path, "", -1, "no such file");
  vtkNew<vtkXMLUnstructuredGridReader> r;
  r->SetFileName(path.c_str());
  r->Update();
  vtkUnstructuredGrid* g = r->GetOutput();
  if (!g || g->GetNumberOfCells() == 0) throw Error("mesh", path, "", -1, "not a .vtu volume mesh VTK can read");
  vtkDataArray* size = g->GetPointData()->GetArray("target_size");
  if (!size)
    throw Error("mesh", path, "", -1, "has no point array 'target_size' (write it with feaprep solve --estimate)");
  fea::SizeField sf;
  std::vector<int> id(g->GetNumberOfPoints(), -1);
  vtkNew<vtkIdList> ids;
  for (vtkIdType c = 0; c < g->GetNumberOfCells(); ++c) {
    const int type = g->GetCellType(c);
    if (type != VTK_TETRA && type != VTK_QUADRATIC_TETRA)
      throw Error("mesh", path, "cell", c, "is not a tetrahedron");
    g->GetCellPoints(c, ids);
    std::array<int, 4> t{};
    for (int a = 0; a < 4; ++a) {
      const vtkIdType p = ids->GetId(a);
      if (id[p] < 0) {
        const double h = size->GetTuple1(p);
        if (!(h > 0 && std::isfinite(h)))
          throw Error("mesh", path, "point", p, "has a target_size that is not positive");
        id[p] = static_cast<int>(sf.points.size());
        double x[3];
        g->GetPoint(p, x);
        sf.points.push_back({x[0], x[1], x[2]});
        sf.size.push_back(h);
      }
      t[a] = id[p];
    }
    sf.tets.push_back(t);
  }
  return sf;
}

}  // namespace feaprep
