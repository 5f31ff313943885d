// The golden voxel processor: the instruction set of section 3.8, untimed, returning exactly the
// records the hardware puts in its result FIFOs. It reads voxels from plain 3-D arrays; the
// addressing functions only say whether a voxel is stored at this processor.
#pragma once

#include <array>
#include <cstdint>
#include <vector>

#include "common/config.hpp"
#include "common/formats.hpp"
#include "common/volume.hpp"
#include "golden/arithmetic.hpp"

namespace golden {

using namespace div2a;

// Everything the gradient computation makes, for tests of the stages.
struct GradientDetail {
  std::array<FixedPoint3, 6> points{};      // (x-1), (x+1), (y-1), (y+1), (z-1), (z+1)
  std::array<VoxelValue, 6> samples{};      // trilinear value at each
  std::array<bool, 6> stored{};             // was each point's octet stored
  GradientResult gradient;
  bool invalid = false;
};

// The next ray point: the fraction adders' sum with the carry into the integer part (3.5, 3.7).
FixedPoint3 advance(const FixedPoint3& p, const FixedPoint3& increment);
Voxel3 integer_part(const FixedPoint3& p);

class GoldenVoxelProcessor {
 public:
  GoldenVoxelProcessor(const VoxelProcessorConfig& config, int processor);

  // Runs one instruction and appends its result records (none for stores, LUT writes, etc).
  // Operands are taken as the port registers hold them (23-bit points, 11-bit voxel coordinates).
  void execute(const Instruction& instruction, std::vector<ResultRecord>& out);
  std::vector<ResultRecord> execute(const Instruction& instruction) {
    std::vector<ResultRecord> out;
    execute(instruction, out);
    return out;
  }

  // Presents a whole volume voxel by voxel, as the DSP does with store-both instructions;
  // returns how many were kept (the others are no-ops).
  std::uint64_t load(const Volume& volume);

  // Pieces of the instruction semantics, for tests.
  bool octet_stored(const Voxel3& base) const;
  ResultRecord resample(const FixedPoint3& p) const;
  ResultRecord resample_gradient(const FixedPoint3& p) const;  // the resample-with-gradient record
  GradientDetail gradient(const FixedPoint3& p) const;
  // n: points of the segment from p on (until the first point outside the own subcubes).
  std::uint32_t segment_length(const FixedPoint3& p, const FixedPoint3& increment) const;

  const Geometry& geometry() const { return geometry_; }
  int processor() const { return processor_; }
  VoxelValue threshold() const { return threshold_; }
  const std::array<LutEntry, kSegmentCount>& lut() const { return lut_; }

 private:
  void store(const Instruction& in);
  void point_record(const FixedPoint3& p, bool with_gradient, std::uint16_t count, ResultRecord& r) const;
  void ray(const Instruction& in, std::vector<ResultRecord>& out) const;
  VoxelValue sample(const FixedPoint3& p) const;  // trilinear, assumes the octet is stored

  Geometry geometry_;
  int processor_;
  Volume memory_;  // what this processor has stored (zero elsewhere)
  std::vector<std::uint8_t> stored_;  // 1 where locate() gives an address (cache of the rule)
  std::array<LutEntry, kSegmentCount> lut_{};
  VoxelValue threshold_ = kValueMax;
};

}  // namespace golden
