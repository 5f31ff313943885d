// The voxel interpolator chip (paper 3.5): its controller copy and instruction FIFO copy; the
// fraction adders of the ray points (carries to the AG); the multiplexor and interpolation tree
// (stages 5-12); the threshold register, comparator, point counter and stop signal (stage 13);
// the gradient unit (16 stages, CORDIC steps as stages) and the normalization unit (9 stages);
// the VI half of the result FIFOs. Written from docs/arithmetic.md; it never calls the golden
// reference.
#pragma once

#include <array>
#include <cstdint>
#include <vector>

#include <systemc>

#include "common/formats.hpp"
#include "voxel_processor/chip_wires.hpp"
#include "voxel_processor/controller.hpp"
#include "voxel_processor/pipeline.hpp"
#include "voxel_processor/ring_fifo.hpp"

namespace div2a::vp {

struct ViOperands {
  Opcode op = Opcode::Reset;
  std::array<std::uint16_t, 3> frac{};      // fractions of the first point: the weights
  std::array<std::uint16_t, 3> inc_frac{};  // fractions of the increment
  VoxelValue value = 0;                     // store value / load threshold
};

// The VI half of a result FIFO entry.
struct ViRecord {
  VoxelValue value = 0;
  std::array<std::int16_t, 3> normal{};
  std::uint16_t length = 0;
  std::uint16_t count = 0;
  std::uint8_t flags = 0;
};

// The VI's stage-13 decision for the SI's copy of the control vector (registered wire).
struct Stage13Outcome {
  bool becomes_end = false;  // the access carries an end record (threshold exceeded, counter full)
  bool squash = false;       // a superfluous point after a stop
};

class VoxelInterpolator : public sc_core::sc_module {
 public:
  explicit VoxelInterpolator(sc_core::sc_module_name name);

  bool fifo_full() const { return fifo_.full(); }
  void push(const ViOperands& op) { fifo_.push(op); }

  // In pipeline cycle t (see VoxelProcessor::step for the order).
  bool hold(std::uint64_t t) const { return results_.full() && record_waiting(t); }  // full, and a record waits
  bool record_waiting(std::uint64_t t) const;     // stage 38 holds a record for the result FIFO
  bool write_result(std::uint64_t t);             // stage 38: the record into the result FIFO, if any
  IssueDecision stage1(std::uint64_t t, bool sync_stop, std::array<std::uint8_t, 3>& carries);
  // The stop wire to the AG during cycle t: the stage-13 output register (threshold exceeded or
  // counter full at the point that was in stage 13 in cycle t - 1).
  bool stop_out(std::uint64_t t) const;
  // The access that entered stage 1 in pipeline cycle `issue`, from its input register (R4, the
  // bank value lines and the AG's decisions, stage 4 -> 5) through stages 5..37. Returns the
  // stage-13 outcome for the SI's copy of its control vector.
  void memory_input(std::uint64_t issue, const MemoryCommand& ag, const BankData& data);
  Stage13Outcome back_end(std::uint64_t issue);
  // Data the VI drives on the bank value lines for a store (stage 4).
  VoxelValue store_value(std::uint64_t issue) const { return slot(issue).store_value; }
  ControlVector cv_of(std::uint64_t issue) const { return slots_[issue].cv; }

  // Result FIFO (VI half).
  int result_count() const { return results_.size(); }
  int result_capacity() const { return results_.capacity(); }
  const ViRecord& result_tail() const { return results_.back(); }
  void set_fifo_depths(int instructions, int results) {
    fifo_.set_capacity(instructions);
    results_.set_capacity(results);
  }
  const ViRecord& result_head() const { return results_.front(); }
  void flush_result() { results_.pop(); }

  void clear_slots(std::uint64_t from = 0, std::uint64_t count = ~0ull) {  // null cycles from `from` on
    slots_.clear(from, count);
  }
  Controller& controller() { return controller_; }
  const Controller& controller() const { return controller_; }
  VoxelValue threshold() const { return threshold_; }

  std::vector<PinGroup> pins() const;

 private:
  struct Slot {
    ControlVector cv;
    bool stop = false;                 // stage 13 raised the stop signal for this point
    std::array<std::uint16_t, 3> w{};  // interpolation weights
    VoxelValue store_value = 0;
    std::array<VoxelValue, kBankCount> bank{};  // R4: the bank value lines
    VoxelValue value = 0;
    ViRecord record;
    // gradient unit registers
    std::array<VoxelValue, 6> samples{};
    std::array<std::int32_t, 3> diff{};
    std::array<std::uint32_t, 3> square{};
    std::uint32_t sum = 0;
    int k = 0;
    std::int64_t cx = 0, cy = 0;
    std::uint16_t length = 0;
    // normalization unit registers
    std::array<std::uint32_t, 3> rem{}, quot{};
    std::array<bool, 3> sat{};
  };
  Slot& slot(std::uint64_t t) { return slots_[t]; }
  const Slot& slot(std::uint64_t t) const { return slots_[t]; }
  void stage13(Slot& s, Stage13Outcome& outcome);
  // The stages of the gradient unit (K = 1..16) and the normalization unit (K = 1..9); each is
  // written without data-dependent branches, as the hardware has none.
  template <int K> static void gradient_stage(Slot& s);
  template <int K> static void normalization_stage(Slot& s);
  void end_record(Slot& s, std::uint8_t flags, VoxelValue value, bool stop, Stage13Outcome& outcome);

  Controller controller_;
  RingFifo<ViOperands, kMaxInstructionFifoDepth> fifo_;
  SlotRing<Slot> slots_;

  // stage 1: the fraction registers of the current point
  ViOperands current_{};
  std::array<std::uint16_t, 3> frac_{};
  // stage 13: threshold register, point counter, the superfluous-point state, gradient capture
  VoxelValue threshold_ = kValueMax;
  std::uint32_t counter_ = 0;
  bool squashing_ = false;
  VoxelValue centre_value_ = 0;
  bool centre_error_ = false;
  std::uint16_t centre_count_ = 0;
  std::array<VoxelValue, 6> samples_{};
  // result FIFO, VI half
  RingFifo<ViRecord, kMaxResultFifoDepth> results_;
};

}  // namespace div2a::vp
