// atomic_file.h: every output is written to a temporary name in the same folder and renamed
// when complete, so an interrupted or failed write never leaves a half-written file under
// the real name. The temporary keeps the extension (writers choose the format by it).
#pragma once

#include <unistd.h>

#include <cstdio>
#include <filesystem>
#include <string>

#include "common/error.h"

namespace feaprep {

// Calls write(tmp_path) and renames tmp_path to path. On any exception the temporary is
// removed and the exception propagates; path is untouched.
template <class WriteFn>
void write_atomically(const std::string& path, WriteFn&& write) {
  namespace fs = std::filesystem;
  const fs::path target(path);
  fs::path dir = target.parent_path();
  if (dir.empty()) dir = ".";
  std::error_code ec;
  if (!fs::is_directory(dir, ec))
    throw Error("write", path, "", -1, "the output folder '" + dir.string() + "' does not exist");
  const fs::path tmp = dir / ("." + target.stem().string() + ".tmp" + std::to_string(::getpid()) +
                              target.extension().string());
  try {
    write(tmp.string());
    fs::rename(tmp, target, ec);
    if (ec) throw Error("write", path, "", -1, "cannot rename the finished output: " + ec.message());
  } catch (...) {
    fs::remove(tmp, ec);
    throw;
  }
}

}  // namespace feaprep
