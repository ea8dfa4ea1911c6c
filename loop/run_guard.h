// run_guard.h: how a long command (`feaprep run`, `feaprep solve`) stops when it must: on
// SIGINT or SIGTERM, or when it passes --max-time or --max-memory. It stops at once, with one
// line on stderr naming the stage it was in, and exits with a documented code:
//
//   4        a limit was exceeded (--max-time, --max-memory)
//   128 + n  signal n (130 for SIGINT, 143 for SIGTERM)
//
// Stopping at once is safe because every output is written to a temporary name and renamed
// when complete (common/atomic_file.h): what is on disk under a real name is complete, and
// `feaprep run --resume` continues from the last complete iteration (it removes the
// temporaries a stop left behind). The limits are watched by a thread that samples the wall
// time and the resident memory (/proc/self/statm) every 20 ms, so a stage that allocates faster
// than that can overshoot --max-memory by what it allocates in 20 ms.
#pragma once

#include <string>

namespace feaprep {

struct RunLimits {
  double max_seconds = 0;   // wall time; 0 = none
  double max_bytes = 0;     // resident memory; 0 = none
  // what the message says a stop leaves behind (e.g. "completed iterations stay in DIR;
  // --resume continues")
  std::string after_stop;
};

// Parses "90", "90s", "15m", "2h" (seconds) or "512M", "4G", "1.5G", "800000000" (bytes;
// K, M, G, T are powers of 1024). Throws Error naming the option for anything else.
double parse_duration(const std::string& option, const std::string& text);
double parse_bytes(const std::string& option, const std::string& text);

// Installed for the lifetime of the object (one at a time): signal handlers and, when a limit
// is set, the watchdog thread.
class RunGuard {
 public:
  RunGuard(const std::string& command, const RunLimits& limits);
  ~RunGuard();
  RunGuard(const RunGuard&) = delete;
  RunGuard& operator=(const RunGuard&) = delete;

  // What the command is doing now ("iteration 3: solve"); named by a stop's message.
  static void stage(const std::string& what);
};

}  // namespace feaprep
