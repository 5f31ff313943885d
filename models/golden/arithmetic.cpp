#include "golden/arithmetic.hpp"

namespace golden {

VoxelValue lerp(VoxelValue a, VoxelValue b, std::uint32_t weight) {
  const std::int32_t d = static_cast<std::int32_t>(b) - static_cast<std::int32_t>(a);
  const std::int32_t step = (d * static_cast<std::int32_t>(weight) + kLerpRound) >> kWeightBits;
  return static_cast<VoxelValue>(static_cast<std::int32_t>(a) + step);
}

VoxelValue trilinear(const OctetValues& c, std::uint32_t wx, std::uint32_t wy, std::uint32_t wz) {
  const VoxelValue x00 = lerp(c[0][0][0], c[0][0][1], wx);  // y = 0, z = 0
  const VoxelValue x10 = lerp(c[0][1][0], c[0][1][1], wx);  // y = 1, z = 0
  const VoxelValue x01 = lerp(c[1][0][0], c[1][0][1], wx);  // y = 0, z = 1
  const VoxelValue x11 = lerp(c[1][1][0], c[1][1][1], wx);  // y = 1, z = 1
  const VoxelValue y0 = lerp(x00, x10, wy);
  const VoxelValue y1 = lerp(x01, x11, wy);
  return lerp(y0, y1, wz);
}

int nearest_offset(std::uint32_t weight) { return weight >= kNearestHalf ? 1 : 0; }

std::uint16_t cordic_sqrt(std::uint32_t v) {
  if (v == 0) return 0;
  // Even normalising shift: u = v / 4^k in [1/4, 1).
  int k = 0;
  while ((static_cast<std::uint64_t>(1) << (2 * k)) <= v) ++k;
  const std::int64_t u = static_cast<std::int64_t>(v) << (kCordicFracBits - 2 * k);
  const std::int64_t quarter = static_cast<std::int64_t>(1) << (kCordicFracBits - 2);
  std::int64_t x = u + quarter, y = u - quarter;
  for (int i : kCordicSchedule) {
    const std::int64_t xs = x >> i, ys = y >> i;
    if (y >= 0) {  // rotate towards y = 0
      x -= ys;
      y -= xs;
    } else {
      x += ys;
      y += xs;
    }
  }
  // x ~ K sqrt(u) in Q.26; times 1/K in Q.18, times 2^k, rounded half up to an integer.
  const std::int64_t scaled = x * static_cast<std::int64_t>(kCordicGainInverse);  // Q.44
  const int shift = kCordicFracBits + kCordicGainFracBits - k;
  const std::int64_t rounded = (scaled + (static_cast<std::int64_t>(1) << (shift - 1))) >> shift;
  return static_cast<std::uint16_t>(rounded);
}

std::int16_t normalize_component(std::int32_t difference, std::uint16_t length) {
  if (length == 0) return 0;
  const std::uint32_t magnitude = static_cast<std::uint32_t>(difference < 0 ? -difference : difference);
  // 16-bit quotient of |g| * 2^16 / L, then the rounding bit: round_half_up(|g| * 2^15 / L).
  std::uint32_t q = ((magnitude << 16) / length + 1) >> 1;
  if (q > static_cast<std::uint32_t>(kNormalMagnitudeMax)) q = kNormalMagnitudeMax;
  const std::int32_t s = static_cast<std::int32_t>(q);
  return static_cast<std::int16_t>(difference < 0 ? -s : s);
}

GradientResult gradient_from_samples(const std::array<VoxelValue, 6>& mp) {
  GradientResult r;
  for (int a = 0; a < 3; ++a) {
    r.difference[a] = static_cast<std::int32_t>(mp[2 * a + 1]) - static_cast<std::int32_t>(mp[2 * a]);
    r.square[a] = static_cast<std::uint32_t>(r.difference[a] * r.difference[a]);
    r.sum_of_squares += r.square[a];
  }
  r.length = cordic_sqrt(r.sum_of_squares);
  for (int a = 0; a < 3; ++a) r.normal[a] = normalize_component(r.difference[a], r.length);
  return r;
}

}  // namespace golden
