#include "golden/instruction_timing.hpp"

#include <algorithm>

namespace golden {

using div2a::Opcode;

std::uint32_t blocking_cycles(Opcode op, const RayOutcome& ray) {
  switch (op) {
    case Opcode::StoreValue:
    case Opcode::StoreSegment:
    case Opcode::StoreBoth:
    case Opcode::ReadVoxel:
    case Opcode::Resample:
    case Opcode::LutRead:
    case Opcode::LutWrite:
    case Opcode::LoadThreshold:
    case Opcode::Reset:
      return 1;
    case Opcode::ResampleGradient:
      return 7;
    case Opcode::Search:
      // Exceeding is seen in stage 13; leaving the subcubes is known after stage 3 (3.8).
      return ray.threshold_exceeded ? std::min(13 + ray.m, 2 + ray.n) : 2 + ray.n;
    case Opcode::Trace1:
      return 2 + 7 * ray.n;
    case Opcode::Trace2:
      return 2 + ray.n;
    case Opcode::FifoClock:
      return 0;
  }
  return 0;
}

}  // namespace golden
