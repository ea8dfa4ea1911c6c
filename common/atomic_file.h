// atomic_file.h: every output is written to a temporary name in the same folder and renamed
// when complete, so an interrupted or failed write never leaves a half-written file under
// the real name. The temporary keeps the extension (writers choose the format by it).
#pragma once

#include <unistd.h>

#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <string>

#include "common/error.h"

namespace feaprep {

// The temporary being written now, if any (one writer at a time), so that a command stopped
// by a signal or a limit (loop/run_guard.h) can unlink it before it exits.
inline char g_temporary_in_progress[4096] = "";

// Test hook: FEAPREP_FAULT_WRITE=N makes the N-th write of this process fail as a full disk
// does (after the temporary was written, before the rename), to show that a failed write
// leaves nothing behind and that completed results stay.
inline bool injected_disk_full() {
  static long left = [] {
    const char* n = std::getenv("FEAPREP_FAULT_WRITE");
    return n ? std::atol(n) : 0L;
  }();
  return left > 0 && --left == 0;
}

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
  std::snprintf(g_temporary_in_progress, sizeof g_temporary_in_progress, "%s", tmp.c_str());
  struct Clear {
    ~Clear() { g_temporary_in_progress[0] = 0; }
  } clear;
  try {
    write(tmp.string());
    if (injected_disk_full())
      throw Error("write", path, "", -1, "no space left on device (injected by FEAPREP_FAULT_WRITE)");
    fs::rename(tmp, target, ec);
    if (ec) throw Error("write", path, "", -1, "cannot rename the finished output: " + ec.message());
  } catch (...) {
    fs::remove(tmp, ec);
    throw;
  }
}

}  // namespace feaprep
