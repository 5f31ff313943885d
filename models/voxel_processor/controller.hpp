// The controller, replicated in all three chips (paper 3.2, figure 3.2). Each copy reads the
// opcode at the head of its own chip's instruction FIFO and makes the stage-1 control vector.
// The copies are kept in step by one synchronisation wire from the scheduler in the AG,
// `sync_stop`: the current search or trace leaves stage 1 this cycle. Given the same FIFO
// contents and the same sync_stop, the copies compute the same state; the testbench compares them
// every cycle (VoxelProcessor::set_lockstep_check) and can upset one (inject_controller_upset).
#pragma once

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
  ControlVector first_access(Opcode op);
  ControllerState state_;
  ControlVector continuation_;  // derived from state_.op when it was taken; not part of the compared state
};

}  // namespace div2a::vp
