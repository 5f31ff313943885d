// The multiplexor of the voxel and segment interpolators (paper 3.5, 3.6): corner d (dz.dy.dx)
// of the octet comes from bank d xor m, m being the parities bz.by.bx of the octet's base. An
// xor by m is three butterfly stages: lanes 1, 2 and 4 apart trade places when bits 0, 1 and 2
// of m are set. Here the eight lanes are packed into 64-bit words, so each stage is a couple of
// shifts and masks instead of eight indexed moves.
#pragma once

#include <array>
#include <cstdint>
#include <cstring>

#include "common/formats.hpp"

namespace div2a::vp {

static_assert(__BYTE_ORDER__ == __ORDER_LITTLE_ENDIAN__, "the lanes are packed little-endian");

// A butterfly stage passes or swaps by the select bit, as a multiplexor does: no branch on it.
inline std::uint64_t select(int bit, std::uint64_t if_set, std::uint64_t if_clear) {
  const std::uint64_t mask = 0 - static_cast<std::uint64_t>(bit != 0);
  return (if_set & mask) | (if_clear & ~mask);
}

// Eight 8-bit lanes (segment numbers): lane d at bits 8d.
inline std::array<SegmentNumber, 8> route_octet(const std::array<SegmentNumber, 8>& bank, int m) {
  std::uint64_t x;
  std::memcpy(&x, bank.data(), 8);
  x = select(m & 1, ((x & 0x00FF00FF00FF00FFull) << 8) | ((x >> 8) & 0x00FF00FF00FF00FFull), x);
  x = select(m & 2, ((x & 0x0000FFFF0000FFFFull) << 16) | ((x >> 16) & 0x0000FFFF0000FFFFull), x);
  x = select(m & 4, (x << 32) | (x >> 32), x);
  std::array<SegmentNumber, 8> out;
  std::memcpy(out.data(), &x, 8);
  return out;
}

// Eight 16-bit lanes (voxel values): lanes 0-3 in lo, 4-7 in hi; widened for the tree.
inline void route_octet(const std::array<VoxelValue, 8>& bank, int m, std::array<std::int32_t, 8>& octet) {
  static_assert(sizeof(VoxelValue) == 2, "16-bit lanes");
  std::uint64_t w[2];
  std::memcpy(w, bank.data(), 16);
  for (std::uint64_t& x : w) {
    x = select(m & 1, ((x & 0x0000FFFF0000FFFFull) << 16) | ((x >> 16) & 0x0000FFFF0000FFFFull), x);
    x = select(m & 2, (x << 32) | (x >> 32), x);
  }
  const std::uint64_t lo = w[0], hi = w[1];
  w[0] = select(m & 4, hi, lo);
  w[1] = select(m & 4, lo, hi);
  std::array<VoxelValue, 8> lanes;
  std::memcpy(lanes.data(), w, 16);
  for (std::size_t d = 0; d < 8; ++d) octet[d] = lanes[d];
}

}  // namespace div2a::vp
