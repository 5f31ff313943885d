// Shared by the simulator's tests: where the listings and the toolchain are, and a simulator with
// the TMS320C40's memory map (data sheet SPRS038, "memory map"; User's Guide SPRU063 chapter 3):
// the code region at the listings' link address 0, on-chip RAM blocks 0 and 1 (1K words each at
// 0x002ff800 and 0x002ffc00, no wait states), and external memory on the local bus (0x00300000)
// and on the global bus (0x80000000) with the wait states a test asks for.
#pragma once

#include <sys/stat.h>
#include <cstdlib>
#include <string>

#include "c40/simulator.hpp"

namespace div2a::c40::test {

inline std::string source_dir() { return DIV2A_SOURCE_DIR; }
inline std::string listing_dir() { return source_dir() + "/models/machine/ray_tracing_processor/c40"; }
inline std::string program_dir() { return source_dir() + "/testbench/c40/programs"; }

inline bool file_exists(const std::string& path) {
  struct stat st {};
  return ::stat(path.c_str(), &st) == 0;
}

// The folder scripts/c4x_toolchain.sh installs the tools into, or "" when they are not built
// (the tests that need the real assembler then skip with a message).
inline std::string toolchain_bin() {
  std::string cache;
  if (const char* c = std::getenv("DIV2A_C4X_CACHE"))
    cache = c;
  else if (const char* h = std::getenv("HOME"))
    cache = std::string(h) + "/.cache/div2a/tic4x";
  const std::string bin = cache + "/bin";
  return file_exists(bin + "/tic4x-coff-as") && file_exists(bin + "/tic4x-coff-objdump") ? bin : "";
}

constexpr std::uint32_t kRam0 = 0x002ff800, kRam1 = 0x002ffc00, kLocal = 0x00300000, kGlobal = 0x80000000;

// `code_wait_states`: the code region stands for external memory the listings are linked into.
inline Simulator make_simulator(int local_wait_states = 0, int global_wait_states = 0, int code_wait_states = 0) {
  Simulator sim;
  sim.add_region("code", 0, 0x400, code_wait_states);
  sim.add_region("ram0", kRam0, 0x400, 0);
  sim.add_region("ram1", kRam1, 0x400, 0);
  sim.add_region("local", kLocal, 0x400, local_wait_states);
  sim.add_region("global", kGlobal, 0x400, global_wait_states);
  sim.set_int(SP, static_cast<std::int32_t>(kRam1 + 0x300));  // the stack in RAM block 1
  return sim;
}

// A run's data accesses to the DSP's own memory (on-chip RAM and the local bus's memory, where
// the tests put tables, records, slots and the stack), not to ports: the voxel processor's P1 is
// on the global bus, a communication port's FIFO among the peripherals.
inline std::uint64_t own_memory_accesses(const RunStats& s) {
  return s.in("ram0").data_accesses + s.in("ram1").data_accesses + s.in("local").data_accesses;
}

// A path's fetches and own-memory accesses over its runs: one figure each (`varied` if not).
struct AccessTally {
  std::uint64_t fetches = 0, data_accesses = 0, runs = 0;
  bool varied = false;
  void add(const RunStats& s) {
    const std::uint64_t d = own_memory_accesses(s);
    if (runs && (s.fetches != fetches || d != data_accesses)) varied = true;
    fetches = s.fetches;
    data_accesses = d;
    ++runs;
  }
};

}  // namespace div2a::c40::test
