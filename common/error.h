// feaprep::Error: the one exception type for run-time problems (bad input, a stage that
// cannot go on). It carries the stage, the file, the element kind and index, and the reason,
// so that `main` can print "simplify: part.stl: face 1042: zero-area face" and exit non-zero.
// Programmer errors use FEAPREP_ASSERT instead (on in every build: the checks are cheap).
#pragma once

#include <cstdio>
#include <cstdlib>
#include <stdexcept>
#include <string>

namespace feaprep {

class Error : public std::runtime_error {
 public:
  // element: "face", "vertex", "line", ... or empty; index: -1 when not applicable.
  Error(std::string stage, std::string file, std::string element, long long index,
        std::string reason)
      : std::runtime_error(format(stage, file, element, index, reason)),
        stage_(std::move(stage)), file_(std::move(file)), element_(std::move(element)),
        index_(index), reason_(std::move(reason)) {}

  const std::string& stage() const { return stage_; }
  const std::string& file() const { return file_; }
  const std::string& element() const { return element_; }
  long long index() const { return index_; }
  const std::string& reason() const { return reason_; }

 private:
  static std::string format(const std::string& stage, const std::string& file,
                            const std::string& element, long long index,
                            const std::string& reason) {
    // append() rather than ": " + x: GCC 12 warns falsely (-Wrestrict) on the latter
    std::string s = stage;
    if (!file.empty()) s.append(": ").append(file);
    if (!element.empty()) {
      s.append(": ").append(element);
      if (index >= 0) s.append(" ").append(std::to_string(index));
    }
    s.append(": ").append(reason);
    return s;
  }
  std::string stage_, file_, element_;
  long long index_;
  std::string reason_;
};

}  // namespace feaprep

#define FEAPREP_ASSERT(cond)                                                        \
  do {                                                                              \
    if (!(cond)) {                                                                  \
      std::fprintf(stderr, "%s:%d: internal error: assertion '%s' failed\n", __FILE__, \
                   __LINE__, #cond);                                                \
      std::abort();                                                                 \
    }                                                                               \
  } while (0)
