// cli_simplify_test: `feaprep simplify` as a user runs it: the .vtp for ParaView (read back
// with VTK's own reader), the JSON summary, an open surface checked by the CGAL checker, and
// errors that leave nothing behind.
#include <gtest/gtest.h>

#include <filesystem>

#include <nlohmann/json.hpp>
#include <vtkCellData.h>
#include <vtkDataArray.h>
#include <vtkFieldData.h>
#include <vtkNew.h>
#include <vtkPointData.h>
#include <vtkPolyData.h>
#include <vtkStringArray.h>
#include <vtkXMLPolyDataReader.h>

#include "support/run.h"
#include "support/test_meshes.h"

namespace feaprep::test {
namespace {

namespace fs = std::filesystem;
const std::string kBracket = std::string(FEAPREP_SOURCE_DIR) + "/examples/bracket/bracket_20k.stl";

TEST(CliSimplify, VtpHasTheArraysParaViewShows) {
  ScratchDir d;
  const RunResult r = run(quote(FEAPREP_EXE) + " simplify " + quote(kBracket) + " " + quote(d / "b.vtp") +
                          " --region fixed=plane:0,0,0,1,0,0 --json");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const auto j = nlohmann::json::parse(r.out);
  vtkNew<vtkXMLPolyDataReader> reader;
  reader->SetFileName((d / "b.vtp").c_str());
  reader->Update();
  vtkPolyData* poly = reader->GetOutput();
  ASSERT_EQ(poly->GetNumberOfPolys(), j["faces_out"].get<long>());
  ASSERT_EQ(poly->GetNumberOfPoints(), j["vertices_out"].get<long>());
  vtkDataArray* radius = poly->GetPointData()->GetArray("radius");
  vtkDataArray* region = poly->GetCellData()->GetArray("region");
  vtkDataArray* original_face = poly->GetCellData()->GetArray("original_face");
  ASSERT_NE(radius, nullptr);
  ASSERT_NE(region, nullptr);
  ASSERT_NE(original_face, nullptr);
  // uniform 1.3% zones: every vertex carries the same radius, the one the summary reports
  for (vtkIdType i = 0; i < radius->GetNumberOfTuples(); ++i)
    EXPECT_DOUBLE_EQ(radius->GetTuple1(i), j["radius_min"].get<double>());
  int fixed = 0;
  for (vtkIdType i = 0; i < region->GetNumberOfTuples(); ++i) fixed += region->GetTuple1(i) == 1;
  EXPECT_GT(fixed, 0);
  auto* names = vtkStringArray::SafeDownCast(poly->GetFieldData()->GetAbstractArray("region_names"));
  ASSERT_NE(names, nullptr);
  EXPECT_EQ(names->GetValue(1), "fixed");
  // the command's stages each took some time, and together no more than the whole command
  const auto& t = j["time"];
  double stages = t["total"].get<double>();
  for (const char* k : {"read", "validate", "build", "write"}) {
    EXPECT_GT(t[k].get<double>(), 0) << k;
    stages += t[k].get<double>();
  }
  EXPECT_LE(stages, t["command"].get<double>());
}

TEST(CliSimplify, OpenSurfaceKeepsTheGuaranteeUnderTheIndependentCheck) {
  ScratchDir d;
  bumpy_square(40, 0.1).write_off(d / "sq.off");
  for (const char* boundary : {"", " --collapse-boundary"}) {
    const RunResult r = run(quote(FEAPREP_EXE) + " simplify " + quote(d / "sq.off") + " " + quote(d / "out.off") +
                            " --zone 1% --volume-tol 100% --json" + boundary);
    ASSERT_EQ(r.exit_code, 0) << r.err;
    EXPECT_FALSE(nlohmann::json::parse(r.out)["closed"].get<bool>());
    const RunResult c = run(quote(FEAPREP_CHECK) + " --original " + quote(d / "sq.off") + " --simplified " +
                            quote(d / "out.off") + " --zone 1% --single-precision");
    ASSERT_NE(c.exit_code, 2) << c.err;
    const auto j = nlohmann::json::parse(c.out);
    EXPECT_EQ(j["zone_violations"].get<long>(), 0) << boundary;
    EXPECT_FALSE(j["self_intersecting"].get<bool>()) << boundary;
    EXPECT_TRUE(j["manifold"].get<bool>()) << boundary;
    EXPECT_LT(j["faces"].get<long>(), 3200) << boundary;
  }
}

TEST(CliSimplify, ErrorsLeaveNothingBehind) {
  ScratchDir d;
  // output folder missing
  RunResult r = run(quote(FEAPREP_EXE) + " simplify " + quote(kBracket) + " " + quote(d / "nope/out.stl"));
  EXPECT_EQ(r.exit_code, 1);
  EXPECT_NE(r.err.find("does not exist"), std::string::npos) << r.err;
  // unsupported output format, checked before any work
  r = run(quote(FEAPREP_EXE) + " simplify " + quote(kBracket) + " " + quote(d / "out.xyz"));
  EXPECT_EQ(r.exit_code, 1);
  EXPECT_NE(r.err.find("unsupported output format"), std::string::npos) << r.err;
  // a region that selects nothing
  r = run(quote(FEAPREP_EXE) + " simplify " + quote(kBracket) + " " + quote(d / "out.stl") +
          " --region nowhere=sphere:1000,1000,1000,1");
  EXPECT_EQ(r.exit_code, 1);
  EXPECT_NE(r.err.find("nowhere"), std::string::npos) << r.err;
  // a radii file with the wrong count, naming the file
  {
    std::ofstream f(d / "radii.txt");
    f << "1.0\n2.0\n";
  }
  r = run(quote(FEAPREP_EXE) + " simplify " + quote(kBracket) + " " + quote(d / "out.stl") + " --radii " +
          quote(d / "radii.txt"));
  EXPECT_EQ(r.exit_code, 1);
  EXPECT_NE(r.err.find("radii.txt"), std::string::npos) << r.err;
  // a bad option value: the command line is wrong (exit 2)
  r = run(quote(FEAPREP_EXE) + " simplify " + quote(kBracket) + " " + quote(d / "out.stl") + " --zone abc");
  EXPECT_EQ(r.exit_code, 2);
  int files = 0;
  for (const auto& e : fs::directory_iterator(d.path)) files += e.path().filename() != "radii.txt";
  EXPECT_EQ(files, 0);
}

TEST(CliSimplify, HelpExplainsTheOptions) {
  const RunResult r = run(quote(FEAPREP_EXE) + " simplify --help");
  EXPECT_EQ(r.exit_code, 0);
  for (const char* word : {"--zone", "--volume-tol", "--radii", "--region", "--json", "bounding-box diagonal"})
    EXPECT_NE(r.out.find(word), std::string::npos) << word;
}

}  // namespace
}  // namespace feaprep::test
