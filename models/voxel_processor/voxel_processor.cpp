#include "voxel_processor/voxel_processor.hpp"

#include <cmath>
#include <sstream>

#include "voxel_processor/processor_interface/register_map.hpp"

namespace div2a::vp {

namespace {
const Geometry& checked(const Geometry& g, const VoxelProcessorParams& p) {
  if (p.processor < 0 || p.processor >= g.p)
    throw ConfigError("processor", "must be from 0 to p-1 = " + std::to_string(g.p - 1) + " (got " +
                                       std::to_string(p.processor) + ")");
  if (!(p.clock_period_ns > 0) || p.clock_period_ns > 1e6)
    throw ConfigError("clock_period_ns", "must be above 0 and at most 1e6 ns (got " + std::to_string(p.clock_period_ns) + ")");
  if (!(p.sram_access_ns > 0) || p.sram_access_ns > 1e6) {
    std::ostringstream s;
    s << "must be above 0 and at most 1e6 ns (got " << p.sram_access_ns << ")";
    throw ConfigError("sram_access_ns", s.str());
  }
  // The memory is one pipeline stage (3.3): the whole path R3 -> banks -> R4 must fit in a clock
  // period, or the model would compute what the hardware cannot (3.7).
  const std::string v = timing::setup_violation(p.delays, p.r3, p.corner, p.sram_access_ns, p.clock_period_ns);
  if (!v.empty()) throw ConfigError("clock_period_ns", v);
  if (p.instruction_fifo_depth < 1 || p.instruction_fifo_depth > kMaxInstructionFifoDepth)
    throw ConfigError("instruction_fifo_depth", "must be from 1 to " + std::to_string(kMaxInstructionFifoDepth) +
                                                    " (got " + std::to_string(p.instruction_fifo_depth) + ")");
  if (p.result_fifo_depth < 1 || p.result_fifo_depth > kMaxResultFifoDepth)
    throw ConfigError("result_fifo_depth", "must be from 1 to " + std::to_string(kMaxResultFifoDepth) + " (got " +
                                               std::to_string(p.result_fifo_depth) + ")");
  return g;
}
}  // namespace

VoxelProcessor::VoxelProcessor(sc_core::sc_module_name name, const VoxelProcessorParams& params)
    : sc_core::sc_module(name),
      tSocketP0("tSocketP0"),
      tSocketP1("tSocketP1"),
      params_(params),
      geometry_(checked(make_geometry(params.memory), params)),
      ag_("address_generator", geometry_, params.processor),
      vi_("voxel_interpolator"),
      si_("segment_interpolator"),
      r3_("r3", params.r3, ag_.commandOut.groups()) {
  for (int b = 0; b < kBankCount; ++b) {
    banks_.push_back(std::make_unique<SramBank>(("bank" + std::to_string(b)).c_str(), b, geometry_.bank_depth,
                                                geometry_.address_bits, params.sram_access_ns));
    bank_[static_cast<std::size_t>(b)] = banks_.back().get();
  }
  // The wires of figure 3.1 (and 3.7, 3.8): AG -> R3 -> banks; banks <-> VI (value lines) and SI
  // (segment lines); the AG's decisions and sync to the VI and SI; the VI's carries, stop and
  // hold to the AG (the hold also to the SI); the VI's stage-13 outcome to the SI.
  r3_.d.bind(ag_.commandOut);
  for (std::size_t b = 0; b < kBankCount; ++b) bank_[b]->dataOut.place_in(bank_bus_[b]);
  for (std::size_t b = 0; b < kBankCount; ++b) {
    SramBank& bank = *bank_[b];
    bank.commandIn.bind(r3_.q, "bank address, CS, WE value, WE segment (x8)", kBankCount);
    bank.storeValueIn.bind(vi_.storeValueOut);
    bank.storeSegmentIn.bind(si_.storeSegmentOut);
    vi_.bankValueIn[b].bind(bank.dataOut, "value lines");
    si_.bankSegmentIn[b].bind(bank.dataOut, "segment lines");
  }
  vi_.decisionsIn.bind(r3_.q, "stage-2/3 decisions to VI and SI");
  si_.decisionsIn.bind(r3_.q, "stage-2/3 decisions to VI and SI");
  vi_.syncIn.bind(ag_.syncOut);
  si_.syncIn.bind(ag_.syncOut);
  ag_.carriesIn.bind(vi_.carriesOut);
  ag_.stopIn.bind(vi_.stopOut);
  ag_.holdIn.bind(vi_.holdOut);
  si_.holdIn.bind(vi_.holdOut);
  si_.stage13In.bind(vi_.stage13Out);
  vi_.end_of_binding();
  si_.end_of_binding();
  for (const Connection& c : netlist())
    if (c.from.empty()) throw std::logic_error(std::string(this->name()) + ": " + c.to + " is not bound");
  ag_.set_fifo_depth(params.instruction_fifo_depth);
  vi_.set_fifo_depths(params.instruction_fifo_depth, params.result_fifo_depth);
  si_.set_fifo_depths(params.instruction_fifo_depth, params.result_fifo_depth);
  reset_statistics();
  tSocketP0.register_b_transport(this, &VoxelProcessor::b_transport);
  tSocketP1.register_b_transport(this, &VoxelProcessor::b_transport);
}

struct VoxelProcessor::TraceState {
  std::unique_ptr<VcdWriter> vcd;
  std::uint64_t first = 0, last = 0;
  int clk = 0, hold = 0, sync_stop = 0, vi_stop = 0, carries = 0, instruction_fifo = 0, result_fifo = 0;
  int r3_cs = 0, r3_we_value = 0, r3_we_segment = 0, r3_mux = 0, r3_error = 0, r3_end = 0;
  std::array<int, kBankCount> r3_address{};
  std::array<int, kStageFifoWrite + 1> cv{}, valid{};  // per stage: the copy of the chip that works there
  std::array<int, kStageLut + 1> si_cv{};
  // What the waveform needs of each access that the slots do not keep: its AG control vector
  // after stages 1, 2 and 3, the VI's and SI's copies after their input register (before stage
  // 13 and 14 add to them), and the command R3 drove for it; indexed like the slots.
  struct Snapshot {
    std::uint32_t ag[3] = {0, 0, 0};
    std::uint32_t vi = 0, si = 0;
    MemoryCommand r3;
  };
  std::array<Snapshot, kSlotRing> snap{};
};

VoxelProcessor::~VoxelProcessor() { finish_tracing(); }

void VoxelProcessor::enable_tracing(const std::string& path, std::uint64_t first, std::uint64_t last) {
#ifdef DIV2A_NO_TRACING
  throw std::logic_error("enable_tracing: this build has tracing compiled out (cmake -DDIV2A_NO_TRACING=ON); "
                         "use a normal build for waveforms");
#endif
  auto t = std::make_unique<TraceState>();
  t->vcd = std::make_unique<VcdWriter>(path, "voxel_processor");
  t->first = first;
  t->last = last;
  VcdWriter& w = *t->vcd;
  t->clk = w.add("clk", 1);
  t->hold = w.add("hold", 1);
  t->sync_stop = w.add("sync_stop", 1);
  t->vi_stop = w.add("vi_stop", 1);
  t->carries = w.add("carries_vi_to_ag", 3);
  t->instruction_fifo = w.add("instruction_fifo_fill", 4);  // 0..15
  t->result_fifo = w.add("result_fifo_fill", 6);  // 0..63
  w.begin_scope("address_generator");  // stage 4 (the banks) shows the AG's copy
  for (int k = kStageIssue; k <= kStageMemory; ++k) {
    t->cv[static_cast<std::size_t>(k)] = w.add("stage" + std::to_string(k) + "_cv", ControlVector::kBits);
    t->valid[static_cast<std::size_t>(k)] = w.add("stage" + std::to_string(k) + "_valid", 1);
  }
  w.end_scope();
  w.begin_scope("r3");
  t->r3_cs = w.add("cs", kBankCount);
  t->r3_we_value = w.add("we_value", kBankCount);
  t->r3_we_segment = w.add("we_segment", kBankCount);
  t->r3_mux = w.add("mux_select", 3);
  t->r3_error = w.add("error", 1);
  t->r3_end = w.add("end_of_segment", 1);
  for (int b = 0; b < kBankCount; ++b)
    t->r3_address[static_cast<std::size_t>(b)] = w.add("bank" + std::to_string(b) + "_address", geometry_.address_bits);
  w.end_scope();
  w.begin_scope("voxel_interpolator");
  for (int k = kStageMux; k <= kStageFifoWrite; ++k) {
    t->cv[static_cast<std::size_t>(k)] = w.add("stage" + std::to_string(k) + "_cv", ControlVector::kBits);
    t->valid[static_cast<std::size_t>(k)] = w.add("stage" + std::to_string(k) + "_valid", 1);
  }
  w.end_scope();
  w.begin_scope("segment_interpolator");
  for (int k = kStageSiMux; k <= kStageLut; ++k)
    t->si_cv[static_cast<std::size_t>(k)] = w.add("stage" + std::to_string(k) + "_cv", ControlVector::kBits);
  w.end_scope();
  // Accesses already in flight: their vectors as the slots hold them now.
  for (std::uint64_t u = 0; u < static_cast<std::uint64_t>(kSlotRing); ++u) {
    TraceState::Snapshot& z = t->snap[u];
    z.ag[0] = z.ag[1] = z.ag[2] = ag_.cv_of(u).bits();
    z.vi = vi_.cv_of(u).bits();
    z.si = si_.cv_of(u).bits();
  }
  trace_ = std::move(t);
}

std::uint64_t VoxelProcessor::finish_tracing() {
  if (trace_) {
    trace_->vcd->close();
    traced_bytes_ = trace_->vcd->bytes_written();
    trace_.reset();
  }
  const std::uint64_t bytes = traced_bytes_;
  traced_bytes_ = 0;
  return bytes;
}

void VoxelProcessor::trace_cycle(bool hold, bool sync_stop, bool vi_stop, const Carries& carries) {
  TraceState& s = *trace_;
  const std::uint64_t c = cycle_ - 1;  // the cycle just simulated
  if (c < s.first || c > s.last) return;
  VcdWriter& w = *s.vcd;
  const std::uint64_t period_ps = static_cast<std::uint64_t>(params_.clock_period_ns * 1000.0 + 0.5);
  // Simulated time, as the machine's other traces show it: cycle_origin_ is the cycle at time 0
  // (the frame's start in the machine; 0 for a voxel processor on its own).
  const std::uint64_t at = (c - static_cast<std::uint64_t>(cycle_origin_)) * period_ps;
  w.time(at);
  w.set(s.clk, 1);
  w.set(s.hold, hold);
  w.set(s.sync_stop, sync_stop);
  w.set(s.vi_stop, vi_stop);
  w.set(s.carries, static_cast<std::uint64_t>(carries[0] | carries[1] << 1 | carries[2] << 2));
  w.set(s.instruction_fifo, static_cast<std::uint64_t>(ag_.fifo_count()));
  w.set(s.result_fifo, static_cast<std::uint64_t>(vi_.result_count()));
  // The stage registers after the last pipeline cycle that worked: t_ - 1 (a held cycle shows
  // the registers as they stay, the same as the cycle before it). Stage k holds the access that
  // entered stage 1 in cycle t - (k - 1).
  const std::uint64_t t = t_ - 1;
  auto snapshot = [&](int stage) -> const TraceState::Snapshot* {
    return t + 1 >= static_cast<std::uint64_t>(stage) ? &s.snap[slot_of(t - static_cast<std::uint64_t>(stage - 1))]
                                                      : nullptr;
  };
  static const MemoryCommand kNone{};
  const TraceState::Snapshot* in_r3 = snapshot(kStageMemory);
  const MemoryCommand& q = in_r3 ? in_r3->r3 : kNone;
  w.set(s.r3_cs, q.cs);
  w.set(s.r3_we_value, q.we_value);
  w.set(s.r3_we_segment, q.we_segment);
  w.set(s.r3_mux, q.mux_select);
  w.set(s.r3_error, q.error);
  w.set(s.r3_end, q.end_of_segment);
  for (int b = 0; b < kBankCount; ++b)
    w.set(s.r3_address[static_cast<std::size_t>(b)], q.cs >> b & 1 ? q.address[static_cast<std::size_t>(b)] : 0);
  for (int k = kStageIssue; k <= kStageFifoWrite; ++k) {
    const TraceState::Snapshot* z = snapshot(k);
    std::uint32_t bits = 0;
    if (z && k <= kStageMemory) bits = z->ag[std::min(k, kStageSelect) - 1];
    else if (z && k < kStageThreshold) bits = z->vi;
    else if (z) bits = vi_.cv_of(t - static_cast<std::uint64_t>(k - 1)).bits();  // stage 13 is the last to change it
    w.set(s.cv[static_cast<std::size_t>(k)], bits);
    w.set(s.valid[static_cast<std::size_t>(k)], ControlVector(bits).valid());
  }
  for (int k = kStageSiMux; k <= kStageLut; ++k) {
    const TraceState::Snapshot* z = snapshot(k);
    w.set(s.si_cv[static_cast<std::size_t>(k)], z ? z->si : 0);
  }
  w.time(at + period_ps / 2);
  w.set(s.clk, 0);
}

bool VoxelProcessor::push(const Instruction& in) {
  if (in.op == Opcode::FifoClock) {
    flush();
    return true;
  }
  if (ag_.fifo_full()) return false;
  // The interface is distributed over the chips (3.2): each latches the operand fields it uses.
  const FixedPoint3 p{wrap_coord(in.point.x), wrap_coord(in.point.y), wrap_coord(in.point.z)};
  const FixedPoint3 d{wrap_coord(in.increment.x), wrap_coord(in.increment.y), wrap_coord(in.increment.z)};
  AgOperands a;
  a.op = in.op;
  a.voxel = {wrap_int(in.voxel.x), wrap_int(in.voxel.y), wrap_int(in.voxel.z)};
  a.point_int = {coord_int(p.x), coord_int(p.y), coord_int(p.z)};
  a.inc_int = {coord_int(d.x), coord_int(d.y), coord_int(d.z)};
  ViOperands v;
  v.op = in.op;
  v.frac = {static_cast<std::uint16_t>(coord_frac(p.x)), static_cast<std::uint16_t>(coord_frac(p.y)),
            static_cast<std::uint16_t>(coord_frac(p.z))};
  v.inc_frac = {static_cast<std::uint16_t>(coord_frac(d.x)), static_cast<std::uint16_t>(coord_frac(d.y)),
                static_cast<std::uint16_t>(coord_frac(d.z))};
  v.value = static_cast<VoxelValue>(in.value & kValueMax);
  SiOperands s;
  s.op = in.op;
  s.frac = v.frac;
  s.inc_frac = v.inc_frac;
  s.segment = in.segment;
  s.lut_index = in.lut_index;
  s.lut = in.lut;
  ag_.push(a);
  vi_.push(v);
  si_.push(s);
  return true;
}

ResultRecord VoxelProcessor::result_head() const {
  ResultRecord r;
  if (vi_.result_count() == 0) return r;
  const ViRecord& v = vi_.result_head();
  const SiRecord& s = si_.result_head();
  r.value = v.value;
  r.normal = v.normal;
  r.length = v.length;
  r.count = v.count;
  r.flags = v.flags;
  r.segment = s.segment;
  r.lut = s.lut;
  return r;
}

bool VoxelProcessor::flush() {
  if (vi_.result_count() == 0) return false;
  vi_.flush_result();
  si_.flush_result();
  return true;
}

bool VoxelProcessor::idle() const {
  return ag_.fifo_count() == 0 && !ag_.controller().state().busy &&
         (!ever_issued_ || t_ >= last_access_t_ + kStageFifoWrite);
}

std::uint64_t VoxelProcessor::store_volume(const Volume& volume) {
  if (!idle() || trace_) {  // not idle, or a waveform wants every cycle: the stages do it
    const std::vector<Instruction> stores = store_program(volume);
    const std::uint64_t c0 = cycle_;
    std::size_t next = 0;
    while (next < stores.size()) {
      while (next < stores.size() && push(stores[next])) ++next;
      step();
    }
    return cycle_ - c0;
  }
  // Every voxel is presented (one store cycle each); the AG's mapping keeps what it keeps.
  const std::uint64_t n = static_cast<std::uint64_t>(volume.clen) * volume.clen * volume.clen;
  VoxelValue rv;
  SegmentNumber rs;
  for (int z = 0; z < volume.clen; ++z)
    for (int y = 0; y < volume.clen; ++y)
      ag_.store_row(y, z, [&](int x, int bank, std::uint32_t address) {
        const Voxel3 v{x, y, z};
        banks_[static_cast<std::size_t>(bank)]->access(address, true, true, true,
                                                       static_cast<VoxelValue>(volume.value_at(v) & kValueMax),
                                                       volume.segment_at(v), rv, rs);
      });
  // n instructions entered stage 1 back to back; their later stages do nothing for a store.
  ag_.controller().skip_issues(static_cast<std::uint32_t>(n));
  vi_.controller().skip_issues(static_cast<std::uint32_t>(n));
  si_.controller().skip_issues(static_cast<std::uint32_t>(n));
  skip_idle_cycles(n);  // the stages past stage 4 do nothing for a store: as empty as idle ones
  stats_.instruction_fifo_empty -= n;  // they were issuing cycles, not idle ones
  stats_.issuing += n;
  stats_.instructions[static_cast<std::size_t>(Opcode::StoreBoth)] += n;
  last_access_t_ = t_ - 1;
  ever_issued_ = true;
  return n;
}

void VoxelProcessor::inject_controller_upset(int chip, std::uint64_t at, int bit) { upset_ = Upset{chip, at, bit}; }

bool VoxelProcessor::inject_sram_bit_flip(const Voxel3& v, int bit, int& bank, std::uint32_t& address) {
  if (!ag_.store_address({v.x, v.y, v.z}, bank, address)) return false;
  banks_[static_cast<std::size_t>(bank)]->flip_bit(address, bit);
  return true;
}

void VoxelProcessor::step() {
  if (upset_ && upset_->at == cycle_) {  // a single-event upset in one controller copy
    Controller& c = upset_->chip == 0 ? ag_.controller() : upset_->chip == 1 ? vi_.controller() : si_.controller();
    ControllerState& s = c.state_for_fault_injection();
    const int b = upset_->bit % 5;  // which field of the state
    if (b == 0) s.busy ^= 1u;
    else if (b == 1) s.op ^= 1u;
    else if (b == 2) s.phase ^= 1u;
    else if (b == 3) s.tag ^= 1u;
    else s.issued ^= 1u;
    upset_.reset();
  }
  ++cycle_;
  ++stats_.instruction_fifo_fill[static_cast<std::size_t>(ag_.fifo_count())];
  ++stats_.result_fifo_fill[static_cast<std::size_t>(vi_.result_count())];
  vi_.drive_hold(t_, cycle_ > stuck_fifo_at_);
  if (ag_.holdIn.read()) {  // the result FIFO takes no record: every stage holds (docs)
    ++stats_.result_fifo_full;
    if (lockstep_check_) check_lockstep(IssueDecision{}, IssueDecision{}, IssueDecision{});
#ifndef DIV2A_NO_TRACING  // a build without waveforms: no test per cycle
    if (trace_) {
      vi_.drive_stop(t_);
      trace_cycle(true, false, vi_.stopOut.read(), {0, 0, 0});
    }
#endif
    return;
  }
  // One pipeline cycle. Every stage's state belongs to that stage alone (the banks to stage 4,
  // the threshold register and counter to stage 13, the lookup table to the SI's stage 7, ...),
  // and accesses pass each stage in the order they entered stage 1. So an access can be taken
  // through all its stages in the cycle it enters stage 1: each stage sees the accesses in the
  // same order and the same state as in the clocked pipeline. What crosses between accesses in
  // time is wired with its delay: the stage-38 write into the result FIFO (and the hold) reads
  // the slot of the access issued 37 cycles before, the scheduler's stop the slots 2 and 14
  // cycles before. (docs/scheduler.md; the tests compare every record and cycle with the paper's
  // formulas and the golden reference.)
  const std::uint64_t t = t_;
  ag_.drive_sync(t);
  vi_.drive_stop(t);
  if (vi_.write_result(t)) {  // stage 38
    si_.write_result(t);
    ++stats_.records;
    if (events_) trace_record(vi_.result_tail().flags);
  }
  const bool in_instruction = ag_.controller().state().busy;
  const bool waiting = ag_.fifo_count() > 0;
  const IssueDecision dv = vi_.stage1(t);  // drives the carries the AG's stage 1 adds
  const IssueDecision da = ag_.stage1(t);
  const IssueDecision ds = si_.stage1(t);
  if (lockstep_check_) check_lockstep(da, dv, ds);
#ifndef DIV2A_NO_TRACING
  TraceState::Snapshot* snap = trace_ ? &trace_->snap[slot_of(t)] : nullptr;
  if (snap) *snap = TraceState::Snapshot{};
#else
  constexpr TraceState::Snapshot* snap = nullptr;
#endif
  if (da.cv.valid() || dv.cv.valid() || ds.cv.valid()) {  // each chip acts on its own copy
    if (snap) snap->ag[0] = ag_.cv_of(t).bits();
    ag_.stage2(t);
    if (snap) snap->ag[1] = ag_.cv_of(t).bits();
    ag_.stage3(t);
    if (snap) snap->ag[2] = ag_.cv_of(t).bits();
    r3_.clock();  // stage 4: R3 drives the banks
    const MemoryCommand& cmd = r3_.q.read();
    if (snap) snap->r3 = cmd;
    vi_.drive_store(t);
    si_.drive_store(t);
    for (SramBank* bank : bank_) bank->cycle();  // a deselected bank drives zero
    vi_.memory_input(t);
    si_.memory_input(t);
    if (snap) {
      snap->vi = vi_.cv_of(t).bits();
      snap->si = si_.cv_of(t).bits();
    }
    vi_.back_end(t);  // drives the stage-13 outcome the SI takes at stage 14
    si_.back_end(t);
  }
  if (da.cv.valid()) {
    ++stats_.issuing;
    last_access_t_ = t;
    ever_issued_ = true;
    if (da.pop) {
      const Opcode op = static_cast<Opcode>(ag_.controller().state().op);
      ++stats_.instructions[static_cast<std::size_t>(op)];
      if (issue_log_) issue_log_->push_back(IssueEvent{cycle_ - 1, op});
      if (events_) trace_issue(op);
    }
  } else if (in_instruction) {
    ++stats_.within_instruction;
  } else if (waiting) {
    ++stats_.structural_hazard;
  } else {
    ++stats_.instruction_fifo_empty;
  }
  ag_.clock_stop_input();
  ++t_;
#ifndef DIV2A_NO_TRACING
  if (trace_) trace_cycle(false, ag_.syncOut.read(), vi_.stopOut.read(), vi_.carriesOut.read());
#endif
}

void VoxelProcessor::check_lockstep(const IssueDecision& a, const IssueDecision& v, const IssueDecision& s) {
  if (mismatch_) return;
  const ControllerState& ca = ag_.controller().state();
  const ControllerState& cv = vi_.controller().state();
  const ControllerState& cs = si_.controller().state();
  std::string what;
  if (ca != cv || ag_.controller().continuation() != vi_.controller().continuation())
    what = "VI controller state differs from the AG's";
  else if (ca != cs || ag_.controller().continuation() != si_.controller().continuation())
    what = "SI controller state differs from the AG's";
  else if (a.cv != v.cv || a.pop != v.pop) what = "VI stage-1 control vector differs from the AG's";
  else if (a.cv != s.cv || a.pop != s.pop) what = "SI stage-1 control vector differs from the AG's";
  if (!what.empty()) {
    mismatch_ = LockstepMismatch{cycle_ - 1, what};
    if (stop_on_mismatch_) sc_core::sc_stop();
  }
}

std::vector<VoxelProcessor::ChipPins> VoxelProcessor::pin_report() const {
  std::vector<ChipPins> out;
  auto add = [&](const std::string& chip, const Chip& c) {
    ChipPins p;
    p.chip = chip;
    for (const PinGroup& g : c.pins()) p.groups.emplace_back(g.name, g.count);
    p.signal_pins = c.signal_pins();
    out.push_back(p);
  };
  add("address generator", ag_);
  add("voxel interpolator", vi_);
  add("segment interpolator", si_);
  return out;
}

std::vector<VoxelProcessor::Connection> VoxelProcessor::netlist() const {
  std::vector<const Chip*> chips = {&ag_, &vi_, &si_, &r3_};
  for (const SramBank* b : bank_) chips.push_back(b);
  std::vector<Connection> out;
  for (const Chip* c : chips)
    for (const PortBase* p : c->ports()) {
      if (p->is_output()) continue;
      const PortBase* from = p->driver();
      out.push_back(Connection{from ? from->path() : std::string(), p->path(), p->pins()});
    }
  return out;
}

// ---- Ports P0 / P1 ----

void VoxelProcessor::catch_up(const sc_core::sc_time& now) {
  const std::int64_t target = static_cast<std::int64_t>(cycle_at(now));
  if (trace_ && cycle_ > trace_->last) {  // past the waveform's window: close it, skip idle cycles again
    trace_->vcd->close();
    traced_bytes_ = trace_->vcd->bytes_written();
    trace_.reset();
  }
  while (static_cast<std::int64_t>(cycle_) < target) {
    const std::uint64_t gap = static_cast<std::uint64_t>(target) - cycle_;
    // Idle cycles are skipped unless a waveform wants them (before its window they may go).
    if (idle_skip_ && gap >= kStopSignalRegisters && (!trace_ || cycle_ + gap < trace_->first) && !upset_ && idle()) {
      skip_idle_cycles(gap);
      break;
    }
    step();
  }
}

bool VoxelProcessor::run_until_result(std::uint64_t max_cycles) {
  for (std::uint64_t n = 0; vi_.result_count() == 0; ++n) {
    if (n == max_cycles || idle()) return false;  // idle: nothing will come without a new instruction
    step();
  }
  return true;
}

void VoxelProcessor::skip_idle_cycles(std::uint64_t n) {
  // Nothing waits and nothing is in flight: n cycles would only write empty vectors into the
  // slots of cycles t_ .. t_+n-1 (all of them after a ring's worth) and shift empty registers;
  // the stages never look at older slots again (the last access is past stage 38), and the stop
  // signal's two registers are empty after two null cycles.
  ag_.clear_slots(t_, n);
  vi_.clear_slots(t_, n);
  si_.clear_slots(t_, n);
#ifndef DIV2A_NO_TRACING
  if (trace_)
    for (std::uint64_t k = 0; k < std::min<std::uint64_t>(n, kSlotRing); ++k) trace_->snap[slot_of(t_ + k)] = {};
#endif
  cycle_ += n;
  t_ += n;
  stats_.instruction_fifo_empty += n;
  stats_.instruction_fifo_fill[0] += n;
  stats_.result_fifo_fill[static_cast<std::size_t>(vi_.result_count())] += n;
}

void VoxelProcessor::reset_statistics() {
  stats_ = VoxelProcessorStats{};
  stats_.instruction_fifo_fill.assign(static_cast<std::size_t>(params_.instruction_fifo_depth) + 1, 0);
  stats_.result_fifo_fill.assign(static_cast<std::size_t>(params_.result_fifo_depth) + 1, 0);
}

namespace {
const char* opcode_name(Opcode op) {
  static const char* const names[kOpcodeCount] = {"store value", "store segment", "store", "read voxel",
                                                   "resample", "resample with gradient", "search", "trace1",
                                                   "trace2", "LUT read", "LUT write", "load threshold",
                                                   "reset", "FIFO clock"};
  return names[static_cast<std::size_t>(op)];
}
bool has_record(Opcode op) {
  return op == Opcode::ReadVoxel || op == Opcode::Resample || op == Opcode::ResampleGradient || op == Opcode::Search ||
         op == Opcode::Trace1 || op == Opcode::Trace2 || op == Opcode::LutRead;
}
bool is_ray(Opcode op) { return op == Opcode::Search || op == Opcode::Trace1 || op == Opcode::Trace2; }
}  // namespace

void VoxelProcessor::trace_issue(Opcode op) {
  const std::uint64_t c = cycle_ - 1;
  if (!has_record(op)) {  // its one access leaves the pipeline at stage 38
    events_->complete(params_.processor, TraceRecorder::kVoxelProcessor, opcode_name(op), cycle_ns(c),
                      kStageFifoWrite * params_.clock_period_ns, "cycle", c);
    return;
  }
  if (open_count_ == open_.size()) return;  // cannot happen: the FIFO and pipeline hold fewer
  open_[(open_head_ + open_count_++) % open_.size()] = OpenInstruction{c, op};
}

void VoxelProcessor::trace_record(std::uint8_t flags) {
  if (open_count_ == 0) return;
  const OpenInstruction& o = open_[open_head_];
  if (is_ray(o.op) && !(flags & kFlagEndOfSegment)) return;  // a point record: the instruction goes on
  const std::uint64_t end = cycle_;  // the record is in the FIFO at the end of this cycle
  events_->complete(params_.processor, TraceRecorder::kVoxelProcessor, opcode_name(o.op), cycle_ns(o.issue_cycle),
                    static_cast<double>(end - o.issue_cycle) * params_.clock_period_ns, "cycle", o.issue_cycle,
                    "cycles", end - o.issue_cycle);
  open_head_ = (open_head_ + 1) % open_.size();
  --open_count_;
}

void VoxelProcessor::align_clock_to_now() {
  const double period = params_.clock_period_ns;
  cycle_origin_ = static_cast<std::int64_t>(cycle_) -
                  static_cast<std::int64_t>(std::floor(sc_core::sc_time_stamp().to_seconds() * 1e9 / period + 1e-9));
}

std::uint32_t VoxelProcessor::read_register(std::uint32_t address) {
  using namespace regs;
  const bool have = vi_.result_count() > 0;
  if (address >= kResultValue && address <= kResultHighlight && !have) {
    sticky_ |= kStickyEmptyRead;
    return 0;  // empty: every result register reads 0, the valid bit included
  }
  const ResultRecord r = result_head();
  switch (address) {
    case kStatus: {
      std::uint32_t s = static_cast<std::uint32_t>(ag_.fifo_count()) << kStatusInstructionCountShift |
                        static_cast<std::uint32_t>(vi_.result_count()) << kStatusResultCountShift;
      if (have) s |= kStatusResultValid;
      if (ag_.fifo_full()) s |= kStatusInstructionFull;
      if (!idle()) s |= kStatusBusy;
      return s | sticky_;
    }
    case kResultValue:
      return kResultValidBit | static_cast<std::uint32_t>(r.flags) << 16 | r.value;
    case kResultNormalXY:
      return encode_normal(r.normal[0]) | encode_normal(r.normal[1]) << 16;
    case kResultNormalZLength:
      return encode_normal(r.normal[2]) | static_cast<std::uint32_t>(r.length) << 16;
    case kResultCountSegment:
      return r.count | static_cast<std::uint32_t>(r.segment) << 16;
    case kResultLut:
      return r.lut.r | static_cast<std::uint32_t>(r.lut.g) << 8 | static_cast<std::uint32_t>(r.lut.b) << 16 |
             static_cast<std::uint32_t>(r.lut.opacity) << 24;
    case kResultHighlight:
      return r.lut.highlight;
    case kCycle:
      return static_cast<std::uint32_t>(cycle_);
    case kOpcode:
    case kFlush:
      return 0;  // write-only
    default:
      return operand_regs_[address / 4 % operand_regs_.size()];  // operand registers read back
  }
}

void VoxelProcessor::write_register(std::uint32_t address, std::uint32_t data, sc_core::sc_time& delay, bool& ok) {
  using namespace regs;
  ok = true;
  if (address <= kLutHighlight) {
    operand_regs_[address / 4] = data;
    return;
  }
  switch (address) {
    case kOpcode: {
      if ((data & 0xF) >= static_cast<std::uint32_t>(kOpcodeCount)) {
        sticky_ |= kStickyBadOpcode;
        ok = false;
        return;
      }
      Instruction in;
      in.op = static_cast<Opcode>(data & 0xF);
      auto coord = [&](std::uint32_t reg) { return wrap_coord(static_cast<std::int32_t>(operand_regs_[reg / 4])); };
      in.point = FixedPoint3{coord(kX), coord(kY), coord(kZ)};
      in.voxel = Voxel3{coord_int(in.point.x), coord_int(in.point.y), coord_int(in.point.z)};
      in.increment = FixedPoint3{coord(kDX), coord(kDY), coord(kDZ)};
      in.value = static_cast<VoxelValue>(operand_regs_[kData / 4] & kValueMax);
      in.segment = static_cast<SegmentNumber>((operand_regs_[kData / 4] >> 12) & 0xFF);
      in.lut_index = static_cast<std::uint8_t>(operand_regs_[kLutIndex / 4] & 0xFF);
      const std::uint32_t e = operand_regs_[kLutEntry / 4];
      in.lut = LutEntry{static_cast<std::uint8_t>(e), static_cast<std::uint8_t>(e >> 8), static_cast<std::uint8_t>(e >> 16),
                        static_cast<std::uint8_t>(e >> 24), static_cast<std::uint8_t>(operand_regs_[kLutHighlight / 4])};
      if (in.op == Opcode::FifoClock) {  // the same as a FLUSH write
        if (!flush()) sticky_ |= kStickyUnderflow;
        return;
      }
      // A full instruction FIFO makes the write wait (wait states) until an entry is free. From a
      // thread the wait is real simulated time, so that another initiator (the DSP's other bus,
      // reading results through P1) runs meanwhile; otherwise the pipeline is stepped here and the
      // wait added to the delay. If nothing frees an entry for kWriteWaitLimit cycles while the
      // pipeline is held by a full result FIFO, the DSP would hang: the write is refused instead.
      const sc_core::sc_time period(params_.clock_period_ns, sc_core::SC_NS);
      const sc_core::sc_process_handle me = sc_core::sc_get_current_process_handle();
      const bool in_thread = me.valid() && (me.proc_kind() == sc_core::SC_THREAD_PROC_ ||
                                            me.proc_kind() == sc_core::SC_CTHREAD_PROC_);
      if (in_thread && !ag_.fifo_full()) return void(push(in));
      if (in_thread) {
        sc_core::wait(delay);  // the initiator's local time becomes simulated time
        delay = sc_core::SC_ZERO_TIME;
      }
      constexpr std::uint64_t kWriteWaitLimit = 1u << 20;
      std::uint64_t held_waiting = 0;
      while (!push(in)) {
        if (in_thread) {
          sc_core::wait(period);
          catch_up(sc_core::sc_time_stamp());
        } else {
          step();
          delay += period;
        }
        held_waiting = ag_.holdIn.read() ? held_waiting + 1 : 0;  // the last cycle held
        if (held_waiting > kWriteWaitLimit) {
          sticky_ |= kStickyOverflow;
          ok = false;
          return;
        }
      }
      return;
    }
    case kFlush:
      if (!flush()) sticky_ |= kStickyUnderflow;
      return;
    case kStatus:
      sticky_ &= ~data;
      return;
    default:
      ok = false;  // read-only register
      return;
  }
}

void VoxelProcessor::b_transport(tlm::tlm_generic_payload& trans, sc_core::sc_time& delay) {
  const std::uint64_t address = trans.get_address();
  if (trans.get_data_length() != 4 || trans.get_streaming_width() < 4) {
    trans.set_response_status(tlm::TLM_BURST_ERROR_RESPONSE);
    return;
  }
  if (const unsigned char* be = trans.get_byte_enable_ptr()) {  // whole words only
    const unsigned n = trans.get_byte_enable_length();
    for (unsigned i = 0; i < 4; ++i)
      if (n == 0 || be[i % n] != TLM_BYTE_ENABLED) {
        trans.set_response_status(tlm::TLM_BYTE_ENABLE_ERROR_RESPONSE);
        return;
      }
  }
  if (address % 4 != 0 || address > regs::kLastRegister) {
    trans.set_response_status(tlm::TLM_ADDRESS_ERROR_RESPONSE);
    return;
  }
  catch_up(sc_core::sc_time_stamp() + delay);  // the pipeline runs up to the access's time
  std::uint32_t* data = reinterpret_cast<std::uint32_t*>(trans.get_data_ptr());
  const std::uint32_t a = static_cast<std::uint32_t>(address);
  if (trans.is_read()) {
    *data = read_register(a);
    trans.set_response_status(tlm::TLM_OK_RESPONSE);
  } else if (trans.is_write()) {
    bool ok = true;
    write_register(a, *data, delay, ok);
    trans.set_response_status(ok ? tlm::TLM_OK_RESPONSE : tlm::TLM_GENERIC_ERROR_RESPONSE);
  } else {
    trans.set_response_status(tlm::TLM_COMMAND_ERROR_RESPONSE);
  }
}

}  // namespace div2a::vp
