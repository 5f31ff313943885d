// A volume as plain 3-D arrays: the golden reference's view of voxel data (no banks, no
// addressing). Voxels outside the data cube read as zero, the value the never-written replicated
// shell beyond the border holds (docs/addressing.md).
#pragma once

#include <cstddef>
#include <cstdint>
#include <vector>

#include "common/formats.hpp"

namespace div2a {

struct Volume {
  int clen = 0;
  std::vector<VoxelValue> value;       // x fastest, then y, then z
  std::vector<SegmentNumber> segment;

  Volume() = default;
  explicit Volume(int edge)
      : clen(edge),
        value(static_cast<std::size_t>(edge) * edge * edge, 0),
        segment(static_cast<std::size_t>(edge) * edge * edge, 0) {}

  bool inside(const Voxel3& v) const {
    return v.x >= 0 && v.y >= 0 && v.z >= 0 && v.x < clen && v.y < clen && v.z < clen;
  }
  std::size_t index(const Voxel3& v) const {
    return (static_cast<std::size_t>(v.z) * clen + v.y) * clen + v.x;
  }
  VoxelValue value_at(const Voxel3& v) const { return inside(v) ? value[index(v)] : 0; }
  SegmentNumber segment_at(const Voxel3& v) const { return inside(v) ? segment[index(v)] : 0; }
};

}  // namespace div2a
