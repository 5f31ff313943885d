// One of the eight voxel memory banks (paper 3.3): a static RAM of 12-bit values and 8-bit
// segment numbers, stage 4 of the pipeline. Own data in the first half, replicated data in the
// second (3.4); the address comes from R3. Reset clears it to zero (the zero border relies on it).
#pragma once

#include <cstdint>
#include <vector>

#include <systemc>

#include "common/formats.hpp"

namespace div2a::vp {

class SramBank : public sc_core::sc_module {
 public:
  SramBank(sc_core::sc_module_name name, std::uint32_t depth, double access_time_ns)
      : sc_core::sc_module(name), value_(depth, 0), segment_(depth, 0), access_time_ns_(access_time_ns) {}

  // One access cycle. A deselected bank drives nothing: the data lines read as zero.
  void access(std::uint32_t address, bool cs, bool we_value, bool we_segment, VoxelValue wvalue,
              SegmentNumber wsegment, VoxelValue& rvalue, SegmentNumber& rsegment) {
    rvalue = 0;
    rsegment = 0;
    if (!cs) return;
    ++accesses_;
    if (we_value || we_segment) {
      if (we_value) value_[address] = wvalue;
      if (we_segment) segment_[address] = wsegment;
      return;
    }
    rvalue = value_[address];
    rsegment = segment_[address];
  }

  std::uint32_t depth() const { return static_cast<std::uint32_t>(value_.size()); }
  double access_time_ns() const { return access_time_ns_; }
  std::uint64_t accesses() const { return accesses_; }
  // Test and fault-injection access to the array (a bit flip in a bank).
  VoxelValue peek_value(std::uint32_t a) const { return value_[a]; }
  SegmentNumber peek_segment(std::uint32_t a) const { return segment_[a]; }
  void poke_value(std::uint32_t a, VoxelValue v) { value_[a] = static_cast<VoxelValue>(v & kValueMax); }
  // Bits 0..11 are the value, 12..19 the segment number of the word.
  void flip_bit(std::uint32_t a, int bit) {
    if (bit < kValueBits) value_[a] = static_cast<VoxelValue>(value_[a] ^ (1u << bit));
    else segment_[a] = static_cast<SegmentNumber>(segment_[a] ^ (1u << (bit - kValueBits)));
  }

 private:
  std::vector<VoxelValue> value_;
  std::vector<SegmentNumber> segment_;
  double access_time_ns_;
  std::uint64_t accesses_ = 0;
};

}  // namespace div2a::vp
