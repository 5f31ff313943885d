// The controller, replicated in all three chips (paper 3.2, figure 3.2). Each copy reads the
// opcode at the head of its own chip's instruction FIFO and makes the stage-1 control vector.
// The copies are kept in step by one synchronisation wire from the scheduler in the AG,
// `sync_stop`: the current search or trace leaves stage 1 this cycle. Given the same FIFO
// contents and the same sync_stop, the copies compute the same state; the testbench compares them
// every cycle (VoxelProcessor::set_lockstep_check) and can upset one (inject_controller_upset).
#pragma once

#include <array>
#include <cstdint>

#include "common/formats.hpp"
#include "voxel_processor/control_vector.hpp"
#include "voxel_processor/pipeline.hpp"

namespace div2a::vp {

struct ControllerState {
  std::uint8_t busy = 0;    // an instruction holds stage 1 beyond its first cycle
  std::uint8_t op = 0;      // its opcode
  std::uint8_t phase = 0;   // gradient access 0..6 of the current point
  std::uint8_t tag = 0;     // parity of the instruction count
  std::uint32_t issued = 0; // instructions taken from the FIFO (wraps)
  friend bool operator==(const ControllerState& a, const ControllerState& b) {
    return a.busy == b.busy && a.op == b.op && a.phase == b.phase && a.tag == b.tag && a.issued == b.issued;
  }
  friend bool operator!=(const ControllerState& a, const ControllerState& b) { return !(a == b); }
};

struct IssueDecision {
  ControlVector cv;     // for the access entering stage 1 this cycle
  bool pop = false;     // the FIFO head is taken (first access of a new instruction)
  bool new_point = false;  // a ray's next point: chips advance their point registers by the increment
};

class Controller {
 public:
  // One cycle: `head_valid`/`head` describe this chip's FIFO head; sync_stop frees stage 1.
  IssueDecision step(bool head_valid, Opcode head, bool sync_stop);
  const ControllerState& state() const { return state_; }
  ControlVector continuation() const { return continuation_; }
  // n single-cycle instructions taken back to back while idle (a bulk load of stores).
  void skip_issues(std::uint32_t n) {
    state_.issued += n;
    state_.tag ^= static_cast<std::uint8_t>(n & 1u);
  }
  ControllerState& state_for_fault_injection() { return state_; }
  bool ray_active() const;

 private:
  ControllerState state_;
  ControlVector continuation_;  // derived from state_.op when it was taken; not part of the compared state
};

// Stage 1's readout, the same in every chip: the controller copy decides from this chip's FIFO
// head; on a new instruction the chip takes its operands off its FIFO copy.
template <typename Operands, typename Fifo>
IssueDecision read_out(Controller& controller, Fifo& fifo, bool sync_stop, Operands& current) {
  const bool head = !fifo.empty();
  const IssueDecision d = controller.step(head, head ? fifo.front().op : Opcode::Reset, sync_stop);
  if (d.cv.valid() && d.pop) {
    current = fifo.front();
    fifo.pop();
  }
  return d;
}

// The fraction adders of the VI and the SI (3.5, 3.6: the SI has "the same adder circuitry"):
// the 12-bit sums stay in the chip; the carries go to the AG (the VI's are the ones wired).
inline void add_fractions(std::array<std::uint16_t, 3>& frac, const std::array<std::uint16_t, 3>& increment,
                          std::array<std::uint8_t, 3>& carries) {
  for (std::size_t a = 0; a < 3; ++a) {
    const std::uint32_t sum = static_cast<std::uint32_t>(frac[a]) + increment[a];
    carries[a] = static_cast<std::uint8_t>(sum >> kCoordFracBits);
    frac[a] = static_cast<std::uint16_t>(sum & kFracMask);
  }
}

}  // namespace div2a::vp
