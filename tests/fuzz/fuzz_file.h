// fuzz_file.h: the readers and the study parser take paths, so each fuzz input is written to
// one reused file per process (in /dev/shm when there is one: no disk traffic per input).
#pragma once

#include <unistd.h>

#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <string>

#include "common/error.h"

namespace feaprep::fuzz {

inline std::string write_input(const std::uint8_t* data, std::size_t size, const std::string& ext) {
  static const std::string path = [&] {
    const std::string dir = std::filesystem::is_directory("/dev/shm") ? "/dev/shm" : std::filesystem::temp_directory_path().string();
    std::string p = dir + "/feaprep_fuzz_" + std::to_string(getpid()) + ext;
    static std::string removed_at_exit = p;
    std::atexit([] { std::remove(removed_at_exit.c_str()); });
    return p;
  }();
  std::FILE* f = std::fopen(path.c_str(), "wb");
  FEAPREP_ASSERT(f);
  if (size) FEAPREP_ASSERT(std::fwrite(data, 1, size, f) == size);
  FEAPREP_ASSERT(std::fclose(f) == 0);
  return path;
}

}  // namespace feaprep::fuzz
