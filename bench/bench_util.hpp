// Benchmark support (not a test): wall and CPU clocks; the process's memory from
// /proc/self/status; and the memory budget of the machine's goal: the voxel memory of all p voxel processors (8 banks of
// bank_depth words, each a 12-bit value in a std::uint16_t and a segment number in a
// std::uint8_t, as SramBank holds them) plus the volume itself (the same two arrays per voxel).
#pragma once

#include <time.h>

#include <chrono>
#include <cstdint>
#include <cstdio>
#include <cstring>

#include "common/config.hpp"
#include "common/formats.hpp"

namespace bench {

// CPU time of the whole process (all threads; the model runs in one). On a shared machine the
// wall time also holds the time others had the core; CPU time does not.
inline double cpu_seconds() {
  timespec t{};
  clock_gettime(CLOCK_PROCESS_CPUTIME_ID, &t);
  return static_cast<double>(t.tv_sec) + static_cast<double>(t.tv_nsec) * 1e-9;
}

// Wall and CPU seconds since construction (or the last restart()).
class Stopwatch {
 public:
  Stopwatch() { restart(); }
  void restart() {
    wall0_ = std::chrono::steady_clock::now();
    cpu0_ = cpu_seconds();
  }
  double wall() const { return std::chrono::duration<double>(std::chrono::steady_clock::now() - wall0_).count(); }
  double cpu() const { return cpu_seconds() - cpu0_; }

 private:
  std::chrono::steady_clock::time_point wall0_;
  double cpu0_ = 0;
};

// A "VmHWM" / "VmRSS" line of /proc/self/status in MB (10^6 bytes); -1 if there is none.
inline double status_mb(const char* field) {
  FILE* f = std::fopen("/proc/self/status", "r");
  if (!f) return -1;
  char line[256];
  double mb = -1;
  const std::size_t n = std::strlen(field);
  while (std::fgets(line, sizeof line, f))
    if (std::strncmp(line, field, n) == 0 && line[n] == ':') {
      long long kb = 0;
      if (std::sscanf(line + n + 1, "%lld", &kb) == 1) mb = static_cast<double>(kb) * 1024.0 / 1e6;
      break;
    }
  std::fclose(f);
  return mb;
}
inline double peak_mb() { return status_mb("VmHWM"); }
inline double rss_mb() { return status_mb("VmRSS"); }

// Resets VmHWM to the current resident size (Linux 4.0 and later), so that the peak of one
// phase can be read on its own. False if the kernel refuses.
inline bool reset_peak() {
  FILE* f = std::fopen("/proc/self/clear_refs", "w");
  if (!f) return false;
  const bool ok = std::fputs("5", f) >= 0;
  return std::fclose(f) == 0 && ok;
}

constexpr double kBytesPerWord = sizeof(div2a::VoxelValue) + sizeof(div2a::SegmentNumber);  // 3

// The voxel memory of all voxel processors (replicated shell included: every bank is bank_depth
// words, own data in the first half, replicated data in the second).
inline double bank_memory_mb(const div2a::Geometry& g) {
  return static_cast<double>(g.p) * div2a::kBankCount * g.bank_depth * kBytesPerWord / 1e6;
}
inline double volume_mb(int clen) { return static_cast<double>(clen) * clen * clen * kBytesPerWord / 1e6; }
// What the machine needs at least: its banks and the volume it is loaded from.
inline double memory_budget_mb(const div2a::Geometry& g) { return bank_memory_mb(g) + volume_mb(g.clen); }

}  // namespace bench
