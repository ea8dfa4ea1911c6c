// opencl.h: test support: is an OpenCL device there for `feaprep simplify --backend opencl`?
// Tests of the OpenCL path skip without one, unless FEAPREP_REQUIRE_OPENCL is set (the test
// script sets it once setup has installed PoCL: there a missing device is a failure).
#pragma once

#include <cstdlib>
#include <string>

#include <nlohmann/json.hpp>

#include "run.h"  // same folder: included as support/ or tests/support/

namespace feaprep::test {

// "" when `feaprep devices` lists a device with double precision; otherwise why not.
inline std::string opencl_missing(const std::string& feaprep_exe) {
  const RunResult r = run(quote(feaprep_exe) + " devices --json");
  if (r.exit_code != 0) return "feaprep devices failed: " + r.err;
  const auto j = nlohmann::json::parse(r.out);
  for (const auto& d : j)
    if (d["fp64"].get<bool>()) return "";
  return "no OpenCL device with double precision (feaprep devices: " + r.out + ")";
}

inline bool opencl_required() {
  const char* e = std::getenv("FEAPREP_REQUIRE_OPENCL");
  return e && *e && std::string(e) != "0";
}

}  // namespace feaprep::test

// In a test body: skip (or fail, when required) without an OpenCL device.
#define FEAPREP_NEED_OPENCL(exe)                                                    \
  do {                                                                              \
    const std::string why_ = ::feaprep::test::opencl_missing(exe);                  \
    if (!why_.empty()) {                                                            \
      if (::feaprep::test::opencl_required()) FAIL() << why_;                       \
      GTEST_SKIP() << why_;                                                         \
    }                                                                               \
  } while (0)
