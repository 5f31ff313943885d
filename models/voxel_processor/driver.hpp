// A DSP-like driver of the voxel processor's direct interface: feeds a program as fast as the
// instruction FIFO takes it and reads every result as soon as it is there, or only every
// read_every-th cycle (a slow reader). Used by the main job, the tests and the benchmarks.
#pragma once

#include <cstdint>
#include <vector>

#include "voxel_processor/voxel_processor.hpp"

namespace div2a::vp {

struct DriveResult {
  std::vector<ResultRecord> records;
  std::uint64_t cycles = 0;
  bool finished = false;  // false: max_cycles ran out first
};

// The same into `r`, whose record vector keeps its capacity (a benchmark reuses one, as it does
// for the golden's records, so that neither side's time includes growing or first touching it).
inline void drive_into(DriveResult& r, VoxelProcessor& vp, const std::vector<Instruction>& program, int read_every = 1,
                       std::uint64_t max_cycles = 1ull << 34) {
  r.records.clear();
  r.finished = false;
  std::size_t next = 0;
  const std::uint64_t start = vp.cycle();
  while (vp.cycle() - start < max_cycles) {
    while (next < program.size() && vp.push(program[next])) ++next;
    if (next == program.size() && vp.idle() && vp.result_count() == 0) {
      r.finished = true;
      break;
    }
    vp.step();
    if (read_every <= 1 || vp.cycle() % static_cast<std::uint64_t>(read_every) == 0)
      while (vp.result_count() > 0) {
        r.records.push_back(vp.result_head());
        vp.flush();
        if (read_every > 1) break;
      }
  }
  r.cycles = vp.cycle() - start;
}

inline DriveResult drive(VoxelProcessor& vp, const std::vector<Instruction>& program, int read_every = 1,
                         std::uint64_t max_cycles = 1ull << 34) {
  DriveResult r;
  drive_into(r, vp, program, read_every, max_cycles);
  return r;
}

}  // namespace div2a::vp
