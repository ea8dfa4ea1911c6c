// cli_solve_test.cpp: `feaprep mesh` and `feaprep solve` as a user runs them: the .vtu read
// back with VTK, the JSON summary, and bad studies as clear errors with no output.
#include <gtest/gtest.h>

#include <cstdio>
#include <filesystem>
#include <fstream>

#include <nlohmann/json.hpp>
#include <vtkCellData.h>
#include <vtkCellType.h>
#include <vtkDataArray.h>
#include <vtkNew.h>
#include <vtkPointData.h>
#include <vtkUnstructuredGrid.h>
#include <vtkXMLUnstructuredGridReader.h>

#include "tests/fea/fea_parts.h"
#include "tests/support/run.h"

namespace feaprep::test {
namespace {

const std::string kExe = FEAPREP_EXE;

// A 10 x 1 x 1 beam as an OFF file.
std::string write_beam(const ScratchDir& d, bool open = false) {
  const fea::TriSurface s = box_surface({10, 1, 1}, {10, 1, 1});
  const std::string path = d / (open ? "beam_open.off" : "beam.off");
  write_off(s, path, open ? 1 : 0);
  return path;
}

const char* kStudy = R"(
[model]
surface = "beam.off"

[material]
E = 210000.0
nu = 0.3

[[region]]
name = "root"
plane = { point = [0, 0, 0], normal = [1, 0, 0] }

[[region]]
name = "tip"
plane = { point = [10, 0, 0], normal = [1, 0, 0] }

[[fixed]]
region = "root"

[[load]]
region = "tip"
force = [0, 0, -1]

[mesh]
order = 2
max_volume = 0.02

[units]
length = "mm"
force = "N"
)";

std::string write_study(const ScratchDir& d, const std::string& text, const std::string& name = "study.toml") {
  std::ofstream(d / name) << text;
  return d / name;
}

vtkSmartPointer<vtkUnstructuredGrid> read_vtu(const std::string& path) {
  vtkNew<vtkXMLUnstructuredGridReader> r;
  r->SetFileName(path.c_str());
  r->Update();
  return r->GetOutput();
}

TEST(CliSolve, SolvesAndWritesWhatParaViewNeeds) {
  ScratchDir d;
  write_beam(d);
  const std::string study = write_study(d, kStudy);
  const RunResult r = run(quote(kExe) + " solve " + quote(study) + " -o " + quote(d / "out.vtu") + " --json");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const auto j = nlohmann::json::parse(r.out);
  EXPECT_GT(j["dofs"].get<long>(), 1000);
  EXPECT_LT(j["balance"].get<double>(), 1e-8);
  EXPECT_NEAR(j["reactions"][0]["force"][2].get<double>(), 1.0, 1e-8);
  // tip deflection of the 10x1x1 cantilever: about 1.9e-2 (Timoshenko 1.919e-2)
  EXPECT_NEAR(j["max_displacement"].get<double>(), 1.92e-2, 0.03 * 1.92e-2);
  auto g = read_vtu(d / "out.vtu");
  ASSERT_GT(g->GetNumberOfCells(), 0);
  EXPECT_EQ(g->GetCellType(0), VTK_QUADRATIC_TETRA);
  for (const char* name : {"displacement", "stress", "von_mises", "principal_stress", "region"})
    EXPECT_NE(g->GetPointData()->GetArray(name), nullptr) << name;
  for (const char* name : {"stress", "strain", "von_mises", "principal_stress", "strain_energy_density"})
    EXPECT_NE(g->GetCellData()->GetArray(name), nullptr) << name;
  EXPECT_EQ(g->GetPointData()->GetArray("displacement")->GetNumberOfComponents(), 3);
  EXPECT_EQ(g->GetPointData()->GetArray("stress")->GetNumberOfComponents(), 6);
  EXPECT_STREQ(g->GetPointData()->GetArray("stress")->GetComponentName(3), "XY");
  // the displacement read back is the one solved: the largest magnitude matches the summary
  double umax = 0;
  auto* u = g->GetPointData()->GetArray("displacement");
  for (vtkIdType i = 0; i < u->GetNumberOfTuples(); ++i) {
    const double* v = u->GetTuple3(i);
    umax = std::max(umax, std::sqrt(v[0] * v[0] + v[1] * v[1] + v[2] * v[2]));
  }
  EXPECT_NEAR(umax, j["max_displacement"].get<double>(), 1e-12);
}

TEST(CliSolve, MeshCommandKeepsRegions) {
  ScratchDir d;
  const std::string beam = write_beam(d);
  const RunResult r = run(quote(kExe) + " mesh " + quote(beam) + " " + quote(d / "beam.vtu") +
                          " --order 2 --size 0.3 --region root=plane:0,0,0,1,0,0 --json");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const auto j = nlohmann::json::parse(r.out);
  EXPECT_GT(j["region_faces"]["root"].get<long>(), 0);
  auto g = read_vtu(d / "beam.vtu");
  EXPECT_EQ(g->GetNumberOfPoints(), j["nodes"].get<long>());
  EXPECT_EQ(g->GetNumberOfCells(), j["tets"].get<long>());
}

TEST(CliSolve, EstimateWritesTheSizeMapAndMeshFollowsIt) {
  ScratchDir d;
  const std::string beam = write_beam(d);
  const std::string study = write_study(d, kStudy);
  const RunResult r = run(quote(kExe) + " solve " + quote(study) + " -o " + quote(d / "out.vtu") +
                          " --target-error 0.3% --json");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const auto j = nlohmann::json::parse(r.out);
  const double eta = j["estimate"]["eta"].get<double>();
  EXPECT_GT(eta, 0);
  EXPECT_LT(eta, 1);
  EXPECT_DOUBLE_EQ(j["estimate"]["target_error"].get<double>(), 0.003);
  EXPECT_GT(eta, 0.003);  // the mesh is coarser than the target asks for
  auto g = read_vtu(d / "out.vtu");
  for (const char* name : {"recovered_stress", "target_size"}) EXPECT_NE(g->GetPointData()->GetArray(name), nullptr) << name;
  for (const char* name : {"element_error", "error_density"}) EXPECT_NE(g->GetCellData()->GetArray(name), nullptr) << name;
  // the size map of a 0.3% target refines: the mesh made from it is finer
  const RunResult m = run(quote(kExe) + " mesh " + quote(beam) + " " + quote(d / "next.vtu") + " --order 2 --size-from " +
                          quote(d / "out.vtu") + " --json");
  ASSERT_EQ(m.exit_code, 0) << m.err;
  EXPECT_GT(nlohmann::json::parse(m.out)["tets"].get<long>(), g->GetNumberOfCells());
  // a result without a size map is refused
  const RunResult bad = run(quote(kExe) + " mesh " + quote(beam) + " " + quote(d / "x.vtu") + " --size-from " + quote(d / "next.vtu"));
  EXPECT_EQ(bad.exit_code, 1);
  EXPECT_NE(bad.err.find("has no point array 'target_size'"), std::string::npos) << bad.err;
  EXPECT_FALSE(std::filesystem::exists(d / "x.vtu"));
}

TEST(CliSolve, EffectivityWhenTheExactEnergyIsKnown) {
  ScratchDir d;
  write_beam(d);
  // a much finer P2 solve stands in for the exact strain energy
  std::string fine = kStudy;
  fine.replace(fine.find("max_volume = 0.02"), 17, "max_volume = 0.0005");
  const RunResult f = run(quote(kExe) + " solve " + quote(write_study(d, fine, "fine.toml")) + " -o " +
                          quote(d / "fine.vtu") + " --json");
  ASSERT_EQ(f.exit_code, 0) << f.err;
  const double U = nlohmann::json::parse(f.out)["strain_energy"].get<double>();
  const std::string coarse = std::string(kStudy) + "\n[estimate]\nexact_strain_energy = " + std::to_string(U) + "\n";
  const RunResult r = run(quote(kExe) + " solve " + quote(write_study(d, coarse)) + " -o " + quote(d / "out.vtu") +
                          " --json");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const auto j = nlohmann::json::parse(r.out);
  ASSERT_TRUE(j["estimate"].contains("effectivity")) << r.out;
  const double theta = j["estimate"]["effectivity"].get<double>();
  std::printf("cantilever P2, %ld dofs: eta %.4f, effectivity %.3f\n", j["dofs"].get<long>(),
              j["estimate"]["eta"].get<double>(), theta);
  EXPECT_GT(theta, 0.5);
  EXPECT_LT(theta, 2.0);
}

struct BadStudy {
  const char* name;
  std::string from, to;   // replace `from` by `to` in kStudy
  const char* message;    // expected in stderr
};

void PrintTo(const BadStudy& b, std::ostream* os) { *os << b.name; }

class CliSolveBad : public ::testing::TestWithParam<BadStudy> {};

TEST_P(CliSolveBad, ClearErrorAndNoOutput) {
  const BadStudy& b = GetParam();
  ScratchDir d;
  write_beam(d);
  write_beam(d, true);
  std::string text = kStudy;
  const size_t at = text.find(b.from);
  ASSERT_NE(at, std::string::npos) << b.from;
  text.replace(at, b.from.size(), b.to);
  const std::string study = write_study(d, text);
  const RunResult r = run(quote(kExe) + " solve " + quote(study) + " -o " + quote(d / "out.vtu"));
  EXPECT_EQ(r.exit_code, 1) << r.err;
  EXPECT_NE(r.err.find(b.message), std::string::npos) << r.err;
  EXPECT_FALSE(std::filesystem::exists(d / "out.vtu"));
  for (const auto& e : std::filesystem::directory_iterator(d.path))
    EXPECT_EQ(e.path().string().find(".tmp"), std::string::npos) << e.path();
}

INSTANTIATE_TEST_SUITE_P(
    Studies, CliSolveBad,
    ::testing::Values(
        BadStudy{"MissingRegion", "region = \"tip\"", "region = \"top\"", "region 'top' is not defined"},
        BadStudy{"OpenSurface", "\"beam.off\"", "\"beam_open.off\"", "only a closed solid can be meshed"},
        BadStudy{"UnknownMaterialKey", "nu = 0.3", "nu = 0.3\nyoung = 3", "unknown key 'young' in [material]"},
        BadStudy{"ZeroE", "E = 210000.0", "E = 0.0", "Young's modulus E must be positive"},
        BadStudy{"NegativeE", "E = 210000.0", "E = -5.0", "Young's modulus E must be positive"},
        BadStudy{"NuTooLarge", "nu = 0.3", "nu = 0.5", "Poisson's ratio nu must lie in (-1, 0.5)"},
        BadStudy{"NuTooSmall", "nu = 0.3", "nu = -1.2", "Poisson's ratio nu must lie in (-1, 0.5)"},
        BadStudy{"WrongType", "E = 210000.0", "E = \"steel\"", "line 6: [material].E must be a number"},
        BadStudy{"SyntaxError", "[mesh]", "[mesh", "study.toml: line"},
        BadStudy{"NoSurface", "\"beam.off\"", "\"nothing.off\"", "nothing.off"},
        BadStudy{"RegionSelectsNothing", "point = [10, 0, 0]", "point = [20, 0, 0]", "'tip' selects no face"},
        BadStudy{"Underconstrained", "[[fixed]]\nregion = \"root\"", "[[fixed]]\nregion = \"root\"\ncomponents = [\"x\"]",
                 "rigid-body motion(s) free"},
        BadStudy{"BadOrder", "order = 2", "order = 3", "order must be 1 or 2"},
        BadStudy{"BadTargetError", "[mesh]", "[estimate]\ntarget_error = 1.5\n\n[mesh]", "target_error must be in (0, 1)"},
        BadStudy{"LoopCurvatureCapNotABoolean", "[mesh]", "[loop]\ncurvature_cap = 1\n\n[mesh]",
                 "[loop].curvature_cap must be true or false"},
        BadStudy{"LoopSafetyOutOfRange", "[mesh]", "[loop]\nsafety = 1.5\n\n[mesh]", "[loop] safety must be in (0, 1]"},
        BadStudy{"LoopUnknownKey", "[mesh]", "[loop]\nkapa = 0.2\n\n[mesh]", "kapa"},
        BadStudy{"LoopRegionZoneUnknownRegion", "[mesh]", "[loop]\nregion_zones = { nowhere = 0.1 }\n\n[mesh]",
                 "region_zones names 'nowhere', which is not a [[region]]"},
        BadStudy{"LoopRegionZoneNotALength", "[mesh]", "[loop]\nregion_zones = { root = \"small\" }\n\n[mesh]",
                 "[loop] region_zones.root must be a length or a percentage"},
        BadStudy{"LoopMaxElementsTooSmall", "[mesh]", "[loop]\nmax_elements = 10\n\n[mesh]",
                 "[loop] max_elements must be >= 1000"},
        BadStudy{"LoopUnknownQoi", "[mesh]", "[loop]\nqoi = \"stress\"\n\n[mesh]", "[loop] qoi must be one of"},
        BadStudy{"LoopDisplacementQoiWithoutPoint", "[mesh]", "[loop]\nqoi = \"displacement\"\n\n[mesh]",
                 "needs qoi_point"}),
    [](const auto& info) { return std::string(info.param.name); });

}  // namespace
}  // namespace feaprep::test
