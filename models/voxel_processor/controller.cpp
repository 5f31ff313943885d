#include "voxel_processor/controller.hpp"

namespace div2a::vp {

namespace {
constexpr bool is_ray(Opcode op) { return op == Opcode::Search || op == Opcode::Trace1 || op == Opcode::Trace2; }
constexpr bool has_gradient(Opcode op) { return op == Opcode::ResampleGradient || op == Opcode::Trace1; }

// The controller's decoder (figure 3.2): the control vector of an instruction's first access,
// without the tag bit (the parity the controller adds).
constexpr ControlVector decode(Opcode op) {
  ControlVector cv;
  cv.set_flag(ControlVector::kValid);
  cv.set_flag(ControlVector::kFirst);
  switch (op) {
    case Opcode::StoreValue:
    case Opcode::StoreSegment:
    case Opcode::StoreBoth:
      cv.set(ControlVector::kAccess, ControlVector::kVoxelWrite, 2);
      cv.set_flag(ControlVector::kWriteValue, op != Opcode::StoreSegment);
      cv.set_flag(ControlVector::kWriteSegment, op != Opcode::StoreValue);
      break;
    case Opcode::ReadVoxel:
      cv.set(ControlVector::kAccess, ControlVector::kVoxelRead, 2);
      cv.set_flag(ControlVector::kRecord);
      break;
    case Opcode::Resample:
      cv.set(ControlVector::kAccess, ControlVector::kOctetRead, 2);
      cv.set_flag(ControlVector::kRecord);
      break;
    case Opcode::ResampleGradient:
      cv.set(ControlVector::kAccess, ControlVector::kOctetRead, 2);
      cv.set_flag(ControlVector::kWithGradient);
      break;
    case Opcode::Search:
      cv.set(ControlVector::kAccess, ControlVector::kOctetRead, 2);
      cv.set_flag(ControlVector::kRay);
      cv.set_flag(ControlVector::kSearch);
      break;
    case Opcode::Trace1:
      cv.set(ControlVector::kAccess, ControlVector::kOctetRead, 2);
      cv.set_flag(ControlVector::kRay);
      cv.set_flag(ControlVector::kWithGradient);
      break;
    case Opcode::Trace2:
      cv.set(ControlVector::kAccess, ControlVector::kOctetRead, 2);
      cv.set_flag(ControlVector::kRay);
      cv.set_flag(ControlVector::kRecord);
      break;
    case Opcode::LutRead:
      cv.set(ControlVector::kLutOp, ControlVector::kLutRead, 2);
      cv.set_flag(ControlVector::kRecord);
      break;
    case Opcode::LutWrite:
      cv.set(ControlVector::kLutOp, ControlVector::kLutWrite, 2);
      break;
    case Opcode::LoadThreshold:
      cv.set_flag(ControlVector::kLoadThreshold);
      break;
    case Opcode::Reset:
      cv.set_flag(ControlVector::kReset);
      break;
    case Opcode::FifoClock:
      break;  // never reaches the pipeline: the interface executes it (no pipeline cycle)
  }
  return cv;
}

// The decoder as the ROM it is: one entry per opcode, with what the controller's sequencing
// needs of it (a gradient's seven accesses, a ray's points).
struct DecodedOp {
  ControlVector first;
  bool ray, gradient, multi_cycle;
};
// 16 entries, one per value of the 4-bit opcode register (14 and 15 decode to no access; only
// an upset can put them there).
struct DecodeRom {
  DecodedOp op[16];
  std::uint8_t next_phase[8];  // the gradient access counter, modulo 7
};
constexpr DecodeRom make_rom() {
  DecodeRom rom{};
  for (int i = 0; i < 16; ++i) {
    const Opcode o = static_cast<Opcode>(i < kOpcodeCount ? i : static_cast<int>(Opcode::FifoClock));
    rom.op[i] = DecodedOp{decode(o), is_ray(o), has_gradient(o), o == Opcode::ResampleGradient || is_ray(o)};
  }
  for (int ph = 0; ph < 8; ++ph) rom.next_phase[ph] = static_cast<std::uint8_t>((ph + 1) % kGradientAccesses);
  return rom;
}
constexpr DecodeRom kRom = make_rom();
const DecodedOp& decoded(std::uint8_t op) { return kRom.op[op & 15]; }
}  // namespace

bool Controller::ray_active() const { return state_.busy & decoded(state_.op).ray; }

IssueDecision Controller::step(bool head_valid, Opcode head, bool sync_stop) {
  IssueDecision d;
  if (sync_stop && ray_active()) state_.busy = 0;  // the ray leaves stage 1 this cycle
  if (state_.busy) {
    const DecodedOp& op = decoded(state_.op);
    ControlVector cv = continuation_;
    state_.phase = static_cast<std::uint8_t>(kRom.next_phase[state_.phase & 7] & (0u - static_cast<unsigned>(op.gradient)));
    cv.set(ControlVector::kGradientPoint, state_.phase, 3);
    const bool last_gradient_access = op.gradient & (state_.phase == kGradientAccesses - 1);
    if (last_gradient_access) cv.set_flag(ControlVector::kRecord);
    d.new_point = op.ray & (state_.phase == 0);
    state_.busy = static_cast<std::uint8_t>(state_.busy & !(last_gradient_access & !op.ray));  // resample with gradient: seven accesses
    d.cv = cv;
    return d;
  }
  if (!head_valid) return d;  // null cycle
  const DecodedOp& op = decoded(static_cast<std::uint8_t>(head));
  d.pop = true;
  d.cv = op.first;
  d.cv.set_flag(ControlVector::kTag, state_.tag & 1u);
  continuation_ = d.cv;  // the later accesses of the instruction: the same vector without "first"
  continuation_.set_flag(ControlVector::kFirst, false);
  state_.op = static_cast<std::uint8_t>(head);
  state_.phase = 0;
  state_.busy = op.multi_cycle ? 1 : 0;
  state_.tag ^= 1u;
  ++state_.issued;
  return d;
}

}  // namespace div2a::vp
