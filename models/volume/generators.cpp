#include "volume/generators.hpp"

#include <algorithm>
#include <cmath>
#include <random>

namespace div2a {

Volume make_random_volume(int clen, std::uint32_t seed) {
  Volume v(clen);
  std::mt19937 rng(seed);
  std::uniform_int_distribution<int> value(0, kValueMax);
  std::uniform_int_distribution<int> segment(0, kSegmentCount - 1);
  for (std::size_t i = 0; i < v.value.size(); ++i) {
    v.value[i] = static_cast<VoxelValue>(value(rng));
    v.segment[i] = static_cast<SegmentNumber>(segment(rng));
  }
  return v;
}

Volume make_smooth_volume(int clen, std::uint32_t seed) {
  Volume v(clen);
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> freq(0.5, 3.0), phase(0.0, 6.283185307179586);
  double fx[4], fy[4], fz[4], ph[4];
  for (int k = 0; k < 4; ++k) {
    fx[k] = freq(rng); fy[k] = freq(rng); fz[k] = freq(rng); ph[k] = phase(rng);
  }
  const double w = 6.283185307179586 / clen;
  for (int z = 0; z < clen; ++z)
    for (int y = 0; y < clen; ++y)
      for (int x = 0; x < clen; ++x) {
        double s = 0;
        for (int k = 0; k < 4; ++k) s += std::sin(w * (fx[k] * x + fy[k] * y + fz[k] * z) + ph[k]);
        const double u = 0.5 + s / 8.0;  // in [0, 1]
        const Voxel3 p{x, y, z};
        v.value[v.index(p)] = static_cast<VoxelValue>(std::lround(u * kValueMax));
        v.segment[v.index(p)] = static_cast<SegmentNumber>(std::min(255L, std::lround(u * 4.0)));
      }
  return v;
}

Volume make_sphere_volume(int clen) {
  Volume v(clen);
  const double c = (clen - 1) / 2.0, r = clen * 0.375;
  for (int z = 0; z < clen; ++z)
    for (int y = 0; y < clen; ++y)
      for (int x = 0; x < clen; ++x) {
        const double d = std::sqrt((x - c) * (x - c) + (y - c) * (y - c) + (z - c) * (z - c));
        const double u = 0.5 - 0.5 * std::tanh((d - r) / 2.0);  // smooth edge, two voxels wide
        const Voxel3 p{x, y, z};
        v.value[v.index(p)] = static_cast<VoxelValue>(std::lround(u * kValueMax));
        v.segment[v.index(p)] = d < r ? 1 : 0;
      }
  return v;
}

}  // namespace div2a
