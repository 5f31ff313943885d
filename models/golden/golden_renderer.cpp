#include "golden/golden_renderer.hpp"

#include "golden/voxel_processor_golden.hpp"

namespace golden {

using namespace div2a;

Image render(const Volume& volume, const render::RenderParams& params, RenderStats* stats) {
  VoxelProcessorConfig one;  // one processor holds the whole volume: no partitioning
  one.clen = volume.clen;
  one.p = 1;
  one.ilv = 1;
  GoldenVoxelProcessor vp(one, 0);
  vp.load(volume);
  for (int i = 0; i < kSegmentCount; ++i) {  // the DSP loads the segment lookup table (3.6)
    Instruction w;
    w.op = Opcode::LutWrite;
    w.lut_index = static_cast<std::uint8_t>(i);
    w.lut = params.lut[static_cast<std::size_t>(i)];
    vp.execute(w);
  }
  RenderStats s;
  Image image(params.view.width, params.view.height);
  const int clen = volume.clen;
  auto inside = [clen](const FixedPoint3& p) {
    const Voxel3 v = integer_part(p);
    return v.x >= 0 && v.y >= 0 && v.z >= 0 && v.x < clen && v.y < clen && v.z < clen;
  };
  for (int y = 0; y < params.view.height; ++y)
    for (int x = 0; x < params.view.width; ++x) {
      const render::Ray ray = render::setup_ray(params.view, clen, x, y);
      if (!ray.hits) {
        ++s.background;
        continue;
      }
      ++s.rays;
      render::RayState st;
      st.previewing = params.previewing;
      for (FixedPoint3 p = ray.first; inside(p); p = advance(p, ray.increment)) {
        if (st.previewing) {  // search: trilinear value only, until the threshold is exceeded
          ++s.points_previewed;
          if (vp.resample(p).value <= params.threshold) continue;
          st.previewing = false;
        }
        ++s.points_shaded;  // trace1: value, segment and gradient
        render::shade_and_composite(st, vp.resample_gradient(p), params);
        if (st.terminated) {
          ++s.terminated_early;
          break;
        }
      }
      float* px = image.pixel(x, y);
      px[0] = st.r;
      px[1] = st.g;
      px[2] = st.b;
      px[3] = st.a;
    }
  if (stats) *stats = s;
  return image;
}

}  // namespace golden
