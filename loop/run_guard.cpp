// run_guard.cpp: see run_guard.h. Everything the signal handler and the watchdog touch is
// prepared beforehand in fixed buffers: they only call write(2) and _exit(2), which are
// async-signal-safe.
#include "loop/run_guard.h"

#include <signal.h>
#include <unistd.h>

#include <atomic>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <thread>

#include "common/atomic_file.h"
#include "common/error.h"

namespace feaprep {
namespace {

// The stage text, double-buffered: stage() fills the buffer not being read and then flips
// the index, so a reader never sees a half-written text.
char g_stage[2][200];
std::atomic<int> g_stage_now{0};
char g_command[32] = "feaprep";
char g_after[400] = "";
std::atomic<bool> g_installed{false};
struct sigaction g_old_int, g_old_term;

void put(const char* s) {
  size_t n = std::strlen(s);
  while (n > 0) {
    const ssize_t w = ::write(2, s, n);
    if (w <= 0) return;
    s += w;
    n -= static_cast<size_t>(w);
  }
}

// "<command>: <why> during <stage>; <after>\n", then exit (removing the temporary of a write
// in progress: nothing half-written is left, even under a hidden name).
[[noreturn]] void stop(const char* why, int code) {
  if (g_temporary_in_progress[0]) ::unlink(g_temporary_in_progress);
  put(g_command);
  put(": ");
  put(why);
  const char* st = g_stage[g_stage_now.load()];
  if (*st) {
    put(" during ");
    put(st);
  }
  if (*g_after) {
    put("; ");
    put(g_after);
  }
  put("\n");
  ::_exit(code);
}

void on_signal(int sig) {
  stop(sig == SIGINT ? "interrupted (SIGINT)" : "terminated (SIGTERM)", 128 + sig);
}

long resident_bytes() {
  std::FILE* f = std::fopen("/proc/self/statm", "r");
  if (!f) return 0;
  long pages_total = 0, pages_resident = 0;
  const int got = std::fscanf(f, "%ld %ld", &pages_total, &pages_resident);
  std::fclose(f);
  return got == 2 ? pages_resident * ::sysconf(_SC_PAGESIZE) : 0;
}

std::string human_bytes(double b) {
  char s[64];
  if (b >= 1024.0 * 1024 * 1024) std::snprintf(s, sizeof s, "%.2f GiB", b / (1024.0 * 1024 * 1024));
  else std::snprintf(s, sizeof s, "%.0f MiB", b / (1024.0 * 1024));
  return s;
}

std::atomic<bool> g_watch{false};
std::thread g_watchdog;

double parse_number_with_suffix(const std::string& option, const std::string& text, char* suffix) {
  char* end = nullptr;
  const double x = std::strtod(text.c_str(), &end);
  if (end == text.c_str() || !std::isfinite(x) || x <= 0)
    throw Error("options", "", "", -1, option + " '" + text + "' is not a positive number");
  *suffix = *end;
  if (*end && end[1]) throw Error("options", "", "", -1, option + " '" + text + "': unexpected '" + std::string(end) + "'");
  return x;
}

}  // namespace

double parse_duration(const std::string& option, const std::string& text) {
  char unit = 0;
  const double x = parse_number_with_suffix(option, text, &unit);
  switch (unit) {
    case 0:
    case 's': return x;
    case 'm': return 60 * x;
    case 'h': return 3600 * x;
    default: throw Error("options", "", "", -1, option + " '" + text + "': the unit must be s, m or h");
  }
}

double parse_bytes(const std::string& option, const std::string& text) {
  char unit = 0;
  const double x = parse_number_with_suffix(option, text, &unit);
  switch (unit) {
    case 0: return x;
    case 'K': return x * 1024;
    case 'M': return x * 1024 * 1024;
    case 'G': return x * 1024 * 1024 * 1024;
    case 'T': return x * 1024 * 1024 * 1024 * 1024;
    default: throw Error("options", "", "", -1, option + " '" + text + "': the unit must be K, M, G or T");
  }
}

RunGuard::RunGuard(const std::string& command, const RunLimits& limits) {
  FEAPREP_ASSERT(!g_installed.exchange(true));
  std::snprintf(g_command, sizeof g_command, "%s", command.c_str());
  std::snprintf(g_after, sizeof g_after, "%s", limits.after_stop.c_str());
  g_stage[0][0] = g_stage[1][0] = 0;
  struct sigaction sa {};
  sa.sa_handler = on_signal;
  sigemptyset(&sa.sa_mask);
  sigaction(SIGINT, &sa, &g_old_int);
  sigaction(SIGTERM, &sa, &g_old_term);
  if (limits.max_seconds > 0 || limits.max_bytes > 0) {
    // the messages are made now: the watchdog only picks one
    static char time_msg[160], memory_msg[160];
    std::snprintf(time_msg, sizeof time_msg, "stopped: --max-time %.0f s reached", limits.max_seconds);
    std::snprintf(memory_msg, sizeof memory_msg, "stopped: --max-memory %s exceeded",
                  human_bytes(limits.max_bytes).c_str());
    g_watch = true;
    g_watchdog = std::thread([limits] {
      const auto t0 = std::chrono::steady_clock::now();
      while (g_watch) {
        std::this_thread::sleep_for(std::chrono::milliseconds(20));
        const double t = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
        if (limits.max_seconds > 0 && t > limits.max_seconds) stop(time_msg, 4);
        if (limits.max_bytes > 0 && resident_bytes() > limits.max_bytes) stop(memory_msg, 4);
      }
    });
  }
}

RunGuard::~RunGuard() {
  if (g_watchdog.joinable()) {
    g_watch = false;
    g_watchdog.join();
  }
  sigaction(SIGINT, &g_old_int, nullptr);
  sigaction(SIGTERM, &g_old_term, nullptr);
  g_installed = false;
}

void RunGuard::stage(const std::string& what) {
  const int next = 1 - g_stage_now.load();
  std::snprintf(g_stage[next], sizeof g_stage[next], "%s", what.c_str());
  g_stage_now.store(next);
}

}  // namespace feaprep
