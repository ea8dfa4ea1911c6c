// fuzz_read_mesh.cpp: libFuzzer target for one reader (FEAPREP_FUZZ_EXT: ".obj", ".off",
// ".stl" or ".ply"; the STL target gets ASCII and binary seeds). The bytes are written to a
// file of that extension and go through what every command does first: read_soup,
// validate_soup, build_surface. The only acceptable failure is feaprep::Error (a message
// naming the file); anything else escaping, a crash or a sanitizer report is a finding.
#include <cstdint>
#include <cstdio>
#include <string>

#include "common/error.h"
#include "simplify/mesh_io.h"
#include "simplify/validate.h"
#include "tests/fuzz/fuzz_file.h"

#ifndef FEAPREP_FUZZ_EXT
#error "define FEAPREP_FUZZ_EXT"
#endif

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string path = feaprep::fuzz::write_input(data, size, FEAPREP_FUZZ_EXT);
  try {
    feaprep::TriangleSoup soup = feaprep::read_soup(path);
    const feaprep::ValidationReport rep = feaprep::validate_soup(soup, path);
    feaprep::Surface s;
    feaprep::build_surface(soup, &s);
    // what validation promised: every face is a triangle of three distinct vertices
    FEAPREP_ASSERT(static_cast<long>(s.mesh.n_faces()) == rep.faces);
  } catch (const feaprep::Error& e) {
    FEAPREP_ASSERT(std::string(e.what()).find(path) != std::string::npos);  // names the file
  }
  return 0;
}
