// A frame: RGBA floats, row 0 at the top, as the frame buffer unit assembles it (paper 2.3).
#pragma once

#include <cstddef>
#include <vector>

namespace div2a {

struct Image {
  int width = 0, height = 0;
  std::vector<float> rgba;  // 4 floats a pixel, row-major
  Image() = default;
  Image(int w, int h) : width(w), height(h), rgba(static_cast<std::size_t>(w) * h * 4, 0.0f) {}
  float* pixel(int x, int y) { return &rgba[(static_cast<std::size_t>(y) * width + x) * 4]; }
  const float* pixel(int x, int y) const { return &rgba[(static_cast<std::size_t>(y) * width + x) * 4]; }
};

}  // namespace div2a
