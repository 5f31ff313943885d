// Register R3 between AG stage 3 and the memory banks (paper 3.7). In figure 3.8 it is an
// external Advanced BiCMOS register, clocked earlier than the chips by the clock skew, which also
// buffers the address lines; in figure 3.7 it is inside the AG. Both hold the same bits for one
// cycle, so the cycle behaviour is the same: the placement changes the pins and the minimum
// clock period (the timing model), which is why it is a parameter here.
#pragma once

#include <utility>

#include <systemc>

#include "voxel_processor/chip_wires.hpp"

namespace div2a::vp {

enum class R3Placement { InsideAddressGenerator /* figure 3.7 */, External /* figure 3.8 */ };

class R3Register : public sc_core::sc_module {
 public:
  R3Register(sc_core::sc_module_name name, R3Placement placement)
      : sc_core::sc_module(name), placement_(placement) {}
  MemoryCommand& d() { return d_; }               // stage 3 drives R3's inputs
  void clock() { std::swap(d_, q_); }              // end of stage 3 (d is rewritten every cycle)
  const MemoryCommand& q() const { return q_; }   // drives the banks in stage 4
  R3Placement placement() const { return placement_; }

 private:
  R3Placement placement_;
  MemoryCommand d_{}, q_{};
};

}  // namespace div2a::vp
