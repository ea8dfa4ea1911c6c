// fuzz_study.cpp: libFuzzer target for the study-file parser (read_study: TOML through
// toml++, then every section's keys, types and ranges). The only acceptable failure is
// feaprep::Error naming the study file; a study that parses must satisfy what the later
// stages rely on.
#include <cmath>
#include <cstdint>
#include <string>

#include "common/error.h"
#include "loop/study.h"
#include "tests/fuzz/fuzz_file.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string path = feaprep::fuzz::write_input(data, size, ".toml");
  try {
    const feaprep::Study st = feaprep::read_study(path);
    FEAPREP_ASSERT(!st.surface.empty());
    FEAPREP_ASSERT(std::isfinite(st.model.material.youngs_modulus) && st.model.material.youngs_modulus > 0);
    FEAPREP_ASSERT(std::isfinite(st.loop.target_error) && st.loop.target_error > 0);
    FEAPREP_ASSERT(st.loop.max_iterations >= 1);
  } catch (const feaprep::Error& e) {
    FEAPREP_ASSERT(std::string(e.what()).find(path) != std::string::npos);
  }
  return 0;
}
