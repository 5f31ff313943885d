// The voxel memory check: every word of a SystemC voxel processor's eight banks against what the
// golden reference's addressing (golden::locate, written independently of the AG's mapping) says
// belongs there, read from the plain volume. It names each wrong word by processor, bank, address
// and voxel. Run after a frame that differs from the golden renderer's, or on request
// (docs/faults.md). Plain C++ over the model's bank arrays; it is a check, not part of the model.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "common/volume.hpp"
#include "voxel_processor/voxel_processor.hpp"

namespace div2a::checks {

struct MemoryCheck {
  std::uint64_t words_checked = 0, wrong = 0;
  std::vector<std::string> reports;  // the first few wrong words, one line each
};

MemoryCheck check_voxel_memory(const Volume& volume, const vp::VoxelProcessor& model, int max_reports = 5);

}  // namespace div2a::checks
