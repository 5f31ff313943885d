#include "voxel_processor/controller.hpp"

namespace div2a::vp {

namespace {
bool is_ray(Opcode op) { return op == Opcode::Search || op == Opcode::Trace1 || op == Opcode::Trace2; }
bool has_gradient(Opcode op) { return op == Opcode::ResampleGradient || op == Opcode::Trace1; }
}  // namespace

bool Controller::ray_active() const { return state_.busy && is_ray(static_cast<Opcode>(state_.op)); }

ControlVector Controller::first_access(Opcode op) {
  ControlVector cv;
  cv.set_flag(ControlVector::kValid);
  cv.set_flag(ControlVector::kFirst);
  cv.set_flag(ControlVector::kTag, state_.tag & 1u);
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

IssueDecision Controller::step(bool head_valid, Opcode head, bool sync_stop) {
  IssueDecision d;
  if (sync_stop && ray_active()) state_.busy = 0;  // the ray leaves stage 1 this cycle
  if (state_.busy) {
    const Opcode op = static_cast<Opcode>(state_.op);
    ControlVector cv = continuation_;
    state_.phase = has_gradient(op) ? static_cast<std::uint8_t>((state_.phase + 1) % kGradientAccesses) : 0;
    cv.set(ControlVector::kGradientPoint, state_.phase, 3);
    if (has_gradient(op) && state_.phase == kGradientAccesses - 1) cv.set_flag(ControlVector::kRecord);
    d.new_point = is_ray(op) && state_.phase == 0;
    if (op == Opcode::ResampleGradient && state_.phase == kGradientAccesses - 1) state_.busy = 0;
    d.cv = cv;
    return d;
  }
  if (!head_valid) return d;  // null cycle
  d.pop = true;
  d.cv = first_access(head);
  continuation_ = d.cv;  // the later accesses of the instruction: the same vector without "first"
  continuation_.set_flag(ControlVector::kFirst, false);
  state_.op = static_cast<std::uint8_t>(head);
  state_.phase = 0;
  state_.busy = (head == Opcode::ResampleGradient || is_ray(head)) ? 1 : 0;
  state_.tag ^= 1u;
  ++state_.issued;
  return d;
}

}  // namespace div2a::vp
