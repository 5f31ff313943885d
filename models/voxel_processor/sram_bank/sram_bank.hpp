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
      : sc_core::sc_module(name), word_(depth, 0), depth_(depth), access_time_ns_(access_time_ns) {}

  // One access cycle. A deselected bank drives nothing: the data lines read as zero.
  void access(std::uint32_t address, bool cs, bool we_value, bool we_segment, VoxelValue wvalue,
              SegmentNumber wsegment, VoxelValue& rvalue, SegmentNumber& rsegment) {
    rvalue = 0;
    rsegment = 0;
    if (!cs) return;
    ++accesses_;
    std::uint32_t& w = word_[address];
    if (we_value || we_segment) {
      if (we_value) w = (w & ~kValueMask) | (static_cast<std::uint32_t>(wvalue) & kValueMask);
      if (we_segment) w = (w & kValueMask) | static_cast<std::uint32_t>(wsegment) << kValueBits;
      return;
    }
    rvalue = value_of(w);
    rsegment = segment_of(w);
  }
  // A read cycle (no write enable), the same as access() without a branch on the chip select
  // (a deselected bank's address lines may hold anything; its data lines read zero).
  void read(std::uint32_t address, bool cs, VoxelValue& rvalue, SegmentNumber& rsegment) {
    const std::uint32_t w = word_[address < depth_ ? address : 0] & (0u - static_cast<std::uint32_t>(cs));
    rvalue = value_of(w);
    rsegment = segment_of(w);
    accesses_ += cs;
  }

  std::uint32_t depth() const { return depth_; }
  double access_time_ns() const { return access_time_ns_; }
  std::uint64_t accesses() const { return accesses_; }
  // Test and fault-injection access to the array (a bit flip in a bank).
  VoxelValue peek_value(std::uint32_t a) const { return value_of(word_[a]); }
  SegmentNumber peek_segment(std::uint32_t a) const { return segment_of(word_[a]); }
  void poke_value(std::uint32_t a, VoxelValue v) { word_[a] = (word_[a] & ~kValueMask) | (v & kValueMask); }
  // Bits 0..11 are the value, 12..19 the segment number of the word.
  void flip_bit(std::uint32_t a, int bit) { word_[a] ^= 1u << bit; }

 private:
  // A bank word is 20 bits (3.3): the 12-bit value in bits 0..11, the segment number above it.
  static constexpr std::uint32_t kValueMask = (1u << kValueBits) - 1;
  static VoxelValue value_of(std::uint32_t w) { return static_cast<VoxelValue>(w & kValueMask); }
  static SegmentNumber segment_of(std::uint32_t w) { return static_cast<SegmentNumber>(w >> kValueBits); }
  std::vector<std::uint32_t> word_;
  std::uint32_t depth_;
  double access_time_ns_;
  std::uint64_t accesses_ = 0;
};

}  // namespace div2a::vp
