#include "checks/memory_check.hpp"

#include <cstdio>
#include <vector>

#include "golden/addressing.hpp"

namespace div2a::checks {

MemoryCheck check_voxel_memory(const Volume& volume, const vp::VoxelProcessor& model, int max_reports) {
  MemoryCheck out;
  const Geometry& g = model.geometry();
  const int processor = model.params().processor;
  const int n = g.subcubes_per_axis, s = g.sclen;
  // A shell voxel lies in the boxes of several own subcubes: each word is checked once.
  std::vector<std::uint8_t> seen(static_cast<std::size_t>(g.bank_depth) * kBankCount, 0);
  for (int sz = 0; sz < n; ++sz)
    for (int sy = 0; sy < n; ++sy)
      for (int sx = 0; sx < n; ++sx) {
        if (golden::proc(g, golden::Subcube{sx, sy, sz}) != processor) continue;
        // The subcube and its two-voxel shell: every voxel this processor may store for it.
        for (int z = sz * s - 2; z < (sz + 1) * s + 2; ++z)
          for (int y = sy * s - 2; y < (sy + 1) * s + 2; ++y)
            for (int x = sx * s - 2; x < (sx + 1) * s + 2; ++x) {
              const Voxel3 v{x, y, z};
              const auto where = golden::locate(g, processor, v);
              if (!where) continue;
              std::uint8_t& done = seen[static_cast<std::size_t>(where->bank) * g.bank_depth + where->address];
              if (done) continue;
              done = 1;
              const bool inside = x >= 0 && y >= 0 && z >= 0 && x < g.clen && y < g.clen && z < g.clen;
              const VoxelValue want_v = inside ? static_cast<VoxelValue>(volume.value_at(v) & kValueMax) : 0;
              const SegmentNumber want_s = inside ? volume.segment_at(v) : 0;
              const vp::SramBank& b = model.bank(where->bank);
              ++out.words_checked;
              const VoxelValue got_v = b.peek_value(where->address);
              const SegmentNumber got_s = b.peek_segment(where->address);
              if (got_v == want_v && got_s == want_s) continue;
              if (++out.wrong > static_cast<std::uint64_t>(max_reports)) continue;
              char line[256];
              std::snprintf(line, sizeof line,
                            "memory: processor %d, bank %d, address %u (voxel %d,%d,%d): value %u segment %u, the "
                            "volume has value %u segment %u",
                            processor, where->bank, where->address, x, y, z, got_v, got_s, want_v, want_s);
              out.reports.push_back(line);
            }
      }
  return out;
}

}  // namespace div2a::checks
