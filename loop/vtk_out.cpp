// vtk_out.cpp: see vtk_out.h.
#include "loop/vtk_out.h"

#include <vtkCellArray.h>
#include <vtkCellData.h>
#include <vtkDoubleArray.h>
#include <vtkFieldData.h>
#include <vtkIntArray.h>
#include <vtkNew.h>
#include <vtkPointData.h>
#include <vtkPoints.h>
#include <vtkPolyData.h>
#include <vtkStringArray.h>
#include <vtkXMLPolyDataWriter.h>

#include "common/atomic_file.h"
#include "common/error.h"

namespace feaprep {

void write_surface_vtp(const Surface& s, const std::vector<double>& radii, const std::string& path) {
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
  poly->GetCellData()->AddArray(region);
  poly->GetCellData()->AddArray(original_face);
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

}  // namespace feaprep
