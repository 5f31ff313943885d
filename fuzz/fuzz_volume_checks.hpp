// What the fuzz targets check on a volume file that reads without error: the Samples are
// consistent, and make_volume either refuses them with a VolumeError or gives a cube that holds
// them, scaled into 0..4095 with the largest sample at 4095 (volume_files.hpp).
#pragma once

#include <algorithm>
#include <cmath>

#include "fuzz_common.hpp"
#include "volume/volume_files.hpp"

namespace div2a_fuzz {

inline void check_samples(const div2a::Samples& s) {
  if (s.nx < 1 || s.ny < 1 || s.nz < 1 || s.nx > 512 || s.ny > 512 || s.nz > 512) violated("dimensions 1 to 512");
  if (s.values.size() != static_cast<std::size_t>(s.nx) * s.ny * s.nz) violated("one sample per voxel");
}

// Values, and the same samples as labels (remapped or not). Only for volumes of at most 64 on
// each side: a wider one pads into a cube of 128^3 to 512^3 (6 to 384 MB), slow to fuzz but not wrong.
inline void check_make_volume(const std::string& path, const div2a::Samples& s, bool remap) {
  if (std::max({s.nx, s.ny, s.nz}) > 64) return;
  div2a::Volume v;
  try {
    v = div2a::make_volume(path, s);
  } catch (const div2a::VolumeError&) {
    return;  // e.g. a sample that is not finite
  }
  if (v.clen < 32 || v.clen < std::max({s.nx, s.ny, s.nz}) || (v.clen & (v.clen - 1)) != 0)
    violated("the smallest power-of-two cube of at least 32 that holds the samples");
  const std::size_t n = static_cast<std::size_t>(v.clen) * v.clen * v.clen;
  if (v.value.size() != n || v.segment.size() != n) violated("a value and a segment per voxel");
  const auto [lo, hi] = std::minmax_element(s.values.begin(), s.values.end());
  bool top = false;
  for (div2a::VoxelValue x : v.value) {
    if (x > div2a::kValueMax) violated("values 0 to 4095");
    top = top || x == div2a::kValueMax;
  }
  if (*hi > *lo && !top) violated("the largest sample scales to 4095");
  try {
    const div2a::Volume l = div2a::make_volume(path, s, &s, path, remap);
    (void)l;
  } catch (const div2a::VolumeError&) {
  }
}

}  // namespace div2a_fuzz
