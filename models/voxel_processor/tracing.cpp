// Tracing of the voxel processor, apart from its cycle loop: the VCD waveform of a window of
// cycles (each stage's control vector and what the stage computed, R3, the banks' data lines,
// the FIFOs, the wires between the chips), the GTKWave layout beside it, and the transaction
// trace of each instruction from issue to its closing record (docs/traces.md).
#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <string>

#include "voxel_processor/multiplexor.hpp"
#include "voxel_processor/tracing.hpp"

namespace div2a::vp {

namespace {
// The stage whose weight each axis's interpolation takes (x, y, z).
constexpr int kWeightStage[3] = {kStageLerpX, kStageLerpY, kStageLerpZ};
constexpr int kLutComponentBits = 8;                   // formats.hpp: colour, opacity and highlight, a byte each
constexpr int kNormalBits = kNormalMagnitudeBits + 1;  // sign and magnitude, as a signed value
constexpr int bits_for(std::uint32_t max) { return max == 0 ? 1 : 32 - __builtin_clz(max); }
constexpr int kFlagBits =
    bits_for(kFlagError | kFlagGradientInvalid | kFlagEndOfSegment | kFlagThresholdExceeded | kFlagCountLimit);
const char* const kAxis[3] = {"x", "y", "z"};
const char* const kLutPart[5] = {"r", "g", "b", "opacity", "highlight"};
std::array<std::uint8_t, 5> parts(const LutEntry& e) { return {e.r, e.g, e.b, e.opacity, e.highlight}; }
std::string stage_name(int k) { return "stage" + std::to_string(k); }
// The stages whose opcode the waveform shows: issue, the banks, the threshold, the FIFO write.
constexpr int kOpcodeStages[4] = {kStageIssue, kStageMemory, kStageThreshold, kStageFifoWrite};
// An opcode's short name as GTKWave shows a 64-bit vector in ASCII: the first character in the top
// byte, padded with spaces.
std::uint64_t opcode_text(std::uint8_t op) {
  static const char* const names[kOpcodeCount] = {"store_v", "store_s", "store",    "read",   "resample", "res_grad", "search",
                                                  "trace1",  "trace2",  "lut_read", "lut_wr", "load_thr", "reset",    "fifo_clk"};
  const char* n = op < kOpcodeCount ? names[op] : "?";
  std::uint64_t v = 0;
  for (int i = 0; i < 8; ++i) v = v << 8 | static_cast<std::uint8_t>(*n ? *n++ : ' ');
  return v;
}
}  // namespace

void VoxelProcessor::enable_tracing(const std::string& path, std::uint64_t first, std::uint64_t last,
                                    const std::string& time_origin) {
  refuse_loosely_timed("a waveform");
#ifdef DIV2A_NO_TRACING
  throw std::logic_error(
      "enable_tracing: this build has tracing compiled out (cmake -DDIV2A_NO_TRACING=ON); "
      "use a normal build for waveforms");
#endif
  auto t = std::make_unique<TraceState>();
  t->vcd = std::make_unique<VcdWriter>(path, "voxel_processor", time_origin);
  t->vcd_path = path;
  t->first = first;
  t->last = last;
  declare_waveform(*t, geometry_.address_bits);

  lay_out_waveform(*t);
  snapshot_in_flight(*t);
  t->shown_threshold = vi_.threshold();
  t->shown_count = vi_.point_counter();
  trace_ = std::move(t);
}

std::uint64_t VoxelProcessor::waveform_bytes_bound(int address_bits, std::uint64_t cycles) {
  TraceState t;
  t.vcd = std::make_unique<VcdWriter>("", "voxel_processor", kFrameTimeOrigin);  // counts, writes nothing
  declare_waveform(t, address_bits);
  // A cycle: its time line and every variable once (trace_cycle), then the half cycle's time
  // line and the clock falling.
  const std::uint64_t half_cycle = 22 + 1 + 3 + 1;
  return t.vcd->max_bytes(cycles) + cycles * half_cycle;
}

void VoxelProcessor::declare_waveform(TraceState& state, int address_bits) {
  TraceState* t = &state;
  VcdWriter& w = *t->vcd;
  auto at = [](auto& a, int i) -> int& { return a[static_cast<std::size_t>(i)]; };
  t->clk = w.add("clk", 1);
  t->hold = w.add("hold", 1);
  t->sync_stop = w.add("sync_stop", 1);
  t->vi_stop = w.add("vi_stop", 1);
  t->carries = w.add("carries_vi_to_ag", kCarryPins);
  t->instruction_fifo = w.add("instruction_fifo_fill", 4);  // 0..15
  t->result_fifo = w.add("result_fifo_fill", 6);            // 0..63
  w.begin_scope("address_generator");                       // stage 4 (the banks) shows the AG's copy
  t->opcode.fill(-1);
  auto opcode_var = [&](int k) {
    for (int o : kOpcodeStages)
      if (o == k) at(t->opcode, k) = w.add(stage_name(k) + "_opcode", 64);
  };
  for (int k = kStageIssue; k <= kStageMemory; ++k) {
    at(t->cv, k) = w.add(stage_name(k) + "_cv", ControlVector::kBits);
    at(t->valid, k) = w.add(stage_name(k) + "_valid", 1);
    opcode_var(k);
  }
  for (int a = 0; a < 3; ++a) at(t->base, a) = w.add("stage1_base_" + std::string(kAxis[a]), kCoordIntBits);
  w.end_scope();
  w.begin_scope("r3");
  t->r3_cs = w.add("cs", kBankCount);
  t->r3_we_value = w.add("we_value", kBankCount);
  t->r3_we_segment = w.add("we_segment", kBankCount);
  t->r3_mux = w.add("mux_select", 3);
  t->r3_error = w.add("error", 1);
  t->r3_end = w.add("end_of_segment", 1);
  for (int b = 0; b < kBankCount; ++b) at(t->r3_address, b) = w.add("bank" + std::to_string(b) + "_address", address_bits);
  w.end_scope();
  w.begin_scope("banks");  // each bank's data lines (3.3): value to the VI, segment to the SI
  for (int b = 0; b < kBankCount; ++b) {
    at(t->bank_value, b) = w.add("bank" + std::to_string(b) + "_value", kValuePins);
    at(t->bank_segment, b) = w.add("bank" + std::to_string(b) + "_segment", kSegmentPins);
  }
  w.end_scope();
  w.begin_scope("voxel_interpolator");
  for (int k = kStageMux; k <= kStageFifoWrite; ++k) {
    at(t->cv, k) = w.add(stage_name(k) + "_cv", ControlVector::kBits);
    at(t->valid, k) = w.add(stage_name(k) + "_valid", 1);
    opcode_var(k);
  }
  for (int d = 0; d < 8; ++d) at(t->vi_corner, d) = w.add("stage5_mux_corner" + std::to_string(d), kValueBits);
  for (int a = 0; a < 3; ++a) at(t->weight, a) = w.add(stage_name(kWeightStage[a]) + "_weight_" + kAxis[a], kWeightBits);
  t->tree = w.add("stage12_value", kValueBits);
  t->threshold = w.add("stage13_threshold", kValueBits);
  t->exceeded = w.add("stage13_exceeded", 1);
  t->stop = w.add("stage13_stop", 1);
  t->count = w.add("stage13_count", kCounterBits);
  t->gradient_length = w.add(stage_name(kStageNormalizationFirst - 1) + "_length", kLengthBits);
  for (int a = 0; a < 3; ++a) at(t->normal, a) = w.add("stage38_normal_" + std::string(kAxis[a]), kNormalBits);
  t->normal_length = w.add("stage38_length", kLengthBits);
  w.end_scope();
  w.begin_scope("segment_interpolator");
  for (int k = kStageSiMux; k <= kStageLut; ++k) at(t->si_cv, k) = w.add(stage_name(k) + "_cv", ControlVector::kBits);
  for (int d = 0; d < 8; ++d) at(t->si_corner, d) = w.add("stage5_mux_corner" + std::to_string(d), kSegmentBits);
  t->segment = w.add("stage6_segment", kSegmentBits);
  t->lut_address = w.add("stage7_lut_address", kSegmentBits);
  for (int i = 0; i < 5; ++i) at(t->lut, i) = w.add("stage7_lut_" + std::string(kLutPart[i]), kLutComponentBits);
  w.end_scope();
  w.begin_scope("result_fifo");  // the head record, both halves (what a read of the result registers sees)
  t->head_value = w.add("head_value", kValueBits);
  for (int a = 0; a < 3; ++a) at(t->head_normal, a) = w.add("head_normal_" + std::string(kAxis[a]), kNormalBits);
  t->head_length = w.add("head_length", kLengthBits);
  t->head_count = w.add("head_count", kCounterBits);
  t->head_flags = w.add("head_flags", kFlagBits);
  t->head_segment = w.add("head_segment", kSegmentBits);
  for (int i = 0; i < 5; ++i) at(t->head_lut, i) = w.add("head_lut_" + std::string(kLutPart[i]), kLutComponentBits);
  w.end_scope();
}

// The waveform's GTKWave layout: chips in pipeline order, a group per stage, each control vector
// with its fields.
void VoxelProcessor::lay_out_waveform(TraceState& state) {
  TraceState* t = &state;
  VcdWriter& w = *t->vcd;
  auto at = [](auto& a, int i) -> int& { return a[static_cast<std::size_t>(i)]; };
  using F = GtkwaveLayout::Format;
  GtkwaveLayout& l = t->layout;
  auto sig = [&](int h, F f) { l.signal(w.viewer_name(h), f); };
  auto dec = [&](int h) { sig(h, w.width(h) == 1 ? F::Binary : F::Decimal); };
  auto vector = [&](int h) {
    sig(h, F::Hex);
    const std::string name = w.viewer_name(h);
    const std::size_t dot = name.rfind('.') + 1;
    l.begin_group(name.substr(dot, name.rfind('[') - dot) + " fields", true);
    for (const ControlVector::FieldInfo& f : ControlVector::kLayout)
      l.field(w.viewer_name(h), ControlVector::kBits, f.name, f.field, f.width, f.width == 1 ? F::Binary : F::Decimal);
    l.end_group();
  };
  auto stage = [&](int k, auto&& more) {
    l.begin_group("stage " + std::to_string(k));
    vector(at(t->cv, k));
    sig(at(t->valid, k), F::Binary);
    if (at(t->opcode, k) >= 0) sig(at(t->opcode, k), F::Ascii);
    more();
    l.end_group();
  };
  auto nothing = [] {};
  l.begin_group("voxel processor");
  for (int h : {t->clk, t->hold, t->sync_stop, t->vi_stop, t->carries, t->instruction_fifo}) dec(h);
  l.end_group();
  l.begin_group("address generator (stages 1-3)");
  stage(kStageIssue, [&] {
    for (int a = 0; a < 3; ++a) sig(at(t->base, a), F::SignedDecimal);
  });
  stage(kStageMapping, nothing);
  stage(kStageSelect, nothing);
  l.end_group();
  l.begin_group("R3 and the banks (stage 4)");
  stage(kStageMemory, [&] {
    for (int h : {t->r3_cs, t->r3_we_value, t->r3_we_segment}) sig(h, F::Binary);
    for (int h : {t->r3_mux, t->r3_error, t->r3_end}) dec(h);
    for (int b = 0; b < kBankCount; ++b) sig(at(t->r3_address, b), F::Hex);
    for (int b = 0; b < kBankCount; ++b) {
      dec(at(t->bank_value, b));
      dec(at(t->bank_segment, b));
    }
  });
  l.end_group();
  l.begin_group("voxel interpolator (stages 5-38)");
  for (int k = kStageMux; k <= kStageThreshold; ++k)
    stage(k, [&] {
      if (k == kStageMux)
        for (int d = 0; d < 8; ++d) dec(at(t->vi_corner, d));
      for (int a = 0; a < 3; ++a)
        if (k == kWeightStage[a]) dec(at(t->weight, a));
      if (k == kStageTreeOut) dec(t->tree);
      if (k == kStageThreshold)
        for (int h : {t->threshold, t->exceeded, t->stop, t->count}) dec(h);
    });
  l.begin_group("gradient unit (stages 14-29)");
  l.begin_group("stages 14-28", true);
  for (int k = kStageGradientFirst; k < kStageNormalizationFirst - 1; ++k) stage(k, nothing);
  l.end_group();
  stage(kStageNormalizationFirst - 1, [&] { dec(t->gradient_length); });
  l.end_group();
  l.begin_group("normalization unit (stages 30-38)");
  l.begin_group("stages 30-37", true);
  for (int k = kStageNormalizationFirst; k < kStageFifoWrite; ++k) stage(k, nothing);
  l.end_group();
  stage(kStageFifoWrite, [&] {
    for (int a = 0; a < 3; ++a) sig(at(t->normal, a), F::SignedDecimal);
    dec(t->normal_length);
  });
  l.end_group();
  l.end_group();
  l.begin_group("segment interpolator (stages 5-7)");
  for (int k = kStageSiMux; k <= kStageLut; ++k) {
    l.begin_group("stage " + std::to_string(k));
    vector(at(t->si_cv, k));
    if (k == kStageSiMux)
      for (int d = 0; d < 8; ++d) dec(at(t->si_corner, d));
    if (k == kStageSiNearest) dec(t->segment);
    if (k == kStageLut) {
      dec(t->lut_address);
      for (int i = 0; i < 5; ++i) dec(at(t->lut, i));
    }
    l.end_group();
  }
  l.end_group();
  l.begin_group("result FIFO");
  dec(t->result_fifo);
  dec(t->head_value);
  for (int a = 0; a < 3; ++a) sig(at(t->head_normal, a), F::SignedDecimal);
  for (int h : {t->head_length, t->head_count}) dec(h);
  sig(t->head_flags, F::Binary);
  dec(t->head_segment);
  for (int i = 0; i < 5; ++i) dec(at(t->head_lut, i));
  l.end_group();
}

// Accesses already in flight when tracing starts: their vectors as the slots hold them now.
void VoxelProcessor::snapshot_in_flight(TraceState& state) const {
  TraceState* t = &state;
  // Accesses already in flight: their vectors as the slots hold them now (no datapath values:
  // what their stages computed was not kept).
  for (std::uint64_t u = 0; u < static_cast<std::uint64_t>(kSlotRing); ++u) {
    TraceState::Snapshot& z = t->snap[u];
    z.ag[0] = z.ag[1] = z.ag[2] = ag_.cv_of(u).bits();
    z.vi = z.vi_final = vi_.cv_of(u).bits();
    z.si = si_.cv_of(u).bits();
  }
}

void VoxelProcessor::close_tracing() {
  const std::unique_ptr<TraceState> state = std::move(trace_);  // off, even if the layout cannot be written
  TraceState& s = *state;
  // Called from the cycle loop, inside the simulation's processes, when the window ends: what
  // fails (a full disk under the VCD or its layout) is kept for finish_tracing to say, outside
  // them, in one line.
  try {
    s.vcd->close();
    traced_bytes_ = s.vcd->bytes_written();
    // GTKWave opens on the window's first issue (or its start) and a cycle before it, about 40
    // cycles wide: at zoom z its window of the layout's size spans about 4.85 * 2^-z ps (measured
    // with GTKWave 3.3.118).
    const std::uint64_t start_ps = trace_ps(s.first);
    const std::uint64_t from = s.first_issue_ps >= 0 ? static_cast<std::uint64_t>(s.first_issue_ps) : start_ps;
    const double zoom = -std::log2(40.0 * static_cast<double>(trace_period_ps()) / 4.85);
    s.layout.set_view(std::max(start_ps, from >= trace_period_ps() ? from - trace_period_ps() : 0), zoom);
    if (s.first_issue_ps >= 0) s.layout.set_marker(static_cast<std::uint64_t>(s.first_issue_ps));
    s.layout.write(gtkwave_layout_path(s.vcd_path), s.vcd_path);
  } catch (const std::exception& e) {
    tracing_failure_ = e.what();
  }
}

std::uint64_t VoxelProcessor::finish_tracing() {
  if (trace_) close_tracing();
  if (!tracing_failure_.empty()) {
    std::string failure;
    failure.swap(tracing_failure_);
    throw std::runtime_error(failure);
  }
  const std::uint64_t bytes = traced_bytes_;
  traced_bytes_ = 0;
  return bytes;
}

void VoxelProcessor::trace_capture(std::uint64_t t) {
  TraceState::Snapshot& z = trace_->snap[slot_of(t)];
  // Stage 4: R3's command and the banks' data lines (on a store the VI and SI drive them).
  z.r3 = r3_.q.read();
  for (std::size_t b = 0; b < kBankCount; ++b) {
    z.lines[b] = bank_bus_[b];
    if (z.r3.we_value >> b & 1) z.lines[b].value = bank_[b]->storeValueIn.read();
    if (z.r3.we_segment >> b & 1) z.lines[b].segment = bank_[b]->storeSegmentIn.read();
  }
  const ControlVector issued(z.ag[0]);
  if (issued.valid() && issued.access() != ControlVector::kNoAccess) z.base = ag_.base_of(t);
  // After stage 1's step the controller holds the instruction of the access it issued (a new one
  // at its first access).
  if (issued.valid()) z.op = static_cast<std::uint8_t>(ag_.controller().state().op);
  const ControlVector vi = vi_.cv_of(t);
  z.vi_final = vi.bits();
  if (vi_.interpolates(t)) {  // stages 5-12: the multiplexor (5), the weights (6, 8, 10), the tree (12)
    std::array<std::int32_t, 8> octet;
    route_octet(vi_.r4_of(t), vi.mux_select(), octet);
    for (std::size_t d = 0; d < 8; ++d) z.vi_corner[d] = static_cast<VoxelValue>(octet[d]);
    z.weight = vi_.weights_of(t);
    z.tree = vi_.tree_value_of(t);
  }
  z.at_stage13 = vi.valid();  // back_end took it through stage 13
  if (z.at_stage13) {
    z.threshold = vi_.threshold();
    z.count = vi_.point_counter();
    z.stop = vi_.stop_of(t);
  }
  if (vi_.computes_gradient(t)) {  // stages 14-38
    z.gradient_length = vi_.record_of(t).length;
    z.normal = vi_.record_of(t).normal;
  }
  if (si_.cv_of(t).valid()) {  // stages 5-6
    z.si_corner = si_.octet_of(t);
    z.segment = si_.segment_of(t);
  }
  z.lut_address = si_.lut_address_of(t);  // stage 7
  if (z.lut_address >= 0) z.lut = si_.lut()[static_cast<std::size_t>(z.lut_address)];
}

void VoxelProcessor::trace_cycle(bool hold, bool sync_stop, bool vi_stop, const Carries& carries) {
  TraceState& s = *trace_;
  const std::uint64_t c = cycle_ - 1;  // the cycle just simulated
  if (c < s.first || c > s.last) return;
  VcdWriter& w = *s.vcd;
  const std::uint64_t period_ps = trace_period_ps();
  // Simulated time, as the machine's other traces show it: cycle_origin_ is the cycle at time 0
  // (the frame's start in the machine; 0 for a voxel processor on its own).
  const std::uint64_t at = trace_ps(c);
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
  // entered stage 1 in cycle t - (k - 1), and shows what the stage computed for it.
  const std::uint64_t t = t_ - 1;
  static const TraceState::Snapshot kEmpty{};
  auto snapshot = [&](int stage) -> const TraceState::Snapshot& {
    return t + 1 >= static_cast<std::uint64_t>(stage) ? s.snap[slot_of(t - static_cast<std::uint64_t>(stage - 1))] : kEmpty;
  };
  auto idx = [](int i) { return static_cast<std::size_t>(i); };
  const TraceState::Snapshot& z1 = snapshot(kStageIssue);
  if (s.first_issue_ps < 0 && ControlVector(z1.ag[0]).valid() && ControlVector(z1.ag[0]).flag(ControlVector::kFirst))
    s.first_issue_ps = static_cast<std::int64_t>(at);
  for (int a = 0; a < 3; ++a) w.set(s.base[idx(a)], static_cast<std::uint64_t>(z1.base[idx(a)]));
  const TraceState::Snapshot& z4 = snapshot(kStageMemory);
  const MemoryCommand& q = z4.r3;
  w.set(s.r3_cs, q.cs);
  w.set(s.r3_we_value, q.we_value);
  w.set(s.r3_we_segment, q.we_segment);
  w.set(s.r3_mux, q.mux_select);
  w.set(s.r3_error, q.error);
  w.set(s.r3_end, q.end_of_segment);
  for (std::size_t b = 0; b < kBankCount; ++b) {
    w.set(s.r3_address[b], q.cs >> b & 1 ? q.address[b] : 0);
    w.set(s.bank_value[b], z4.lines[b].value);
    w.set(s.bank_segment[b], z4.lines[b].segment);
  }
  for (int k = kStageIssue; k <= kStageFifoWrite; ++k) {
    const TraceState::Snapshot& z = snapshot(k);
    // The AG's copy after stages 1, 2, 3 (stage 4 shows it as R3 holds it); the VI's after its
    // input register, and from stage 13 on as stage 13 (the last to change it) left it.
    const std::uint32_t bits = k <= kStageMemory ? z.ag[std::min(k, kStageSelect) - 1] : k < kStageThreshold ? z.vi : z.vi_final;
    w.set(s.cv[idx(k)], bits);
    w.set(s.valid[idx(k)], ControlVector(bits).valid());
    if (s.opcode[idx(k)] >= 0) w.set(s.opcode[idx(k)], ControlVector(bits).valid() ? opcode_text(z.op) : 0);
  }
  const TraceState::Snapshot& z5 = snapshot(kStageMux);
  for (std::size_t d = 0; d < 8; ++d) {
    w.set(s.vi_corner[d], z5.vi_corner[d]);
    w.set(s.si_corner[d], z5.si_corner[d]);
  }
  for (int a = 0; a < 3; ++a) w.set(s.weight[idx(a)], snapshot(kWeightStage[a]).weight[idx(a)]);
  w.set(s.tree, snapshot(kStageTreeOut).tree);
  const TraceState::Snapshot& z13 = snapshot(kStageThreshold);
  if (z13.at_stage13) {  // else stage 13's registers hold
    s.shown_threshold = z13.threshold;
    s.shown_count = z13.count;
  }
  w.set(s.threshold, s.shown_threshold);
  w.set(s.count, s.shown_count);
  w.set(s.exceeded, ControlVector(z13.vi_final).flag(ControlVector::kExceeded));
  w.set(s.stop, z13.at_stage13 && z13.stop);
  w.set(s.gradient_length, snapshot(kStageNormalizationFirst - 1).gradient_length);
  const TraceState::Snapshot& z38 = snapshot(kStageFifoWrite);
  for (int a = 0; a < 3; ++a) w.set(s.normal[idx(a)], static_cast<std::uint16_t>(z38.normal[idx(a)]));
  w.set(s.normal_length, z38.gradient_length);
  for (int k = kStageSiMux; k <= kStageLut; ++k) w.set(s.si_cv[idx(k)], snapshot(k).si);
  w.set(s.segment, snapshot(kStageSiNearest).segment);
  const TraceState::Snapshot& z7 = snapshot(kStageLut);
  w.set(s.lut_address, z7.lut_address < 0 ? 0 : static_cast<std::uint64_t>(z7.lut_address));
  const auto lut = parts(z7.lut);
  for (std::size_t i = 0; i < 5; ++i) w.set(s.lut[i], lut[i]);
  // The result FIFO's head now (both halves; zero when empty).
  const ResultRecord head = result_head();
  w.set(s.head_value, head.value);
  for (std::size_t a = 0; a < 3; ++a) w.set(s.head_normal[a], static_cast<std::uint16_t>(head.normal[a]));
  w.set(s.head_length, head.length);
  w.set(s.head_count, head.count);
  w.set(s.head_flags, head.flags);
  w.set(s.head_segment, head.segment);
  const auto hl = parts(head.lut);
  for (std::size_t i = 0; i < 5; ++i) w.set(s.head_lut[i], hl[i]);
  w.time(at + period_ps / 2);
  w.set(s.clk, 0);
}

namespace {
const char* opcode_name(Opcode op) {
  static const char* const names[kOpcodeCount] = {
      "store value", "store segment", "store",  "read voxel", "resample",  "resample with gradient",
      "search",      "trace1",        "trace2", "LUT read",   "LUT write", "load threshold",
      "reset",       "FIFO clock"};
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
                      kStageFifoWrite * params_.clock_period_ns, "cycle",
                      c - static_cast<std::uint64_t>(cycle_origin_));  // from the frame's start, as trace.vcd_from_cycle
    return;
  }
  if (open_count_ == open_.size()) return;  // cannot happen: the FIFO and pipeline hold fewer
  open_[(open_head_ + open_count_++) % open_.size()] = OpenInstruction{c, op};
}

void VoxelProcessor::trace_record(std::uint8_t flags) {
  if (open_count_ == 0) return;
  const OpenInstruction& o = open_[open_head_];
  if (is_ray(o.op) && !(flags & kFlagEndOfSegment)) return;  // a point record: the instruction goes on
  const std::uint64_t end = cycle_;                          // the record is in the FIFO at the end of this cycle
  events_->complete(params_.processor, TraceRecorder::kVoxelProcessor, opcode_name(o.op), cycle_ns(o.issue_cycle),
                    static_cast<double>(end - o.issue_cycle) * params_.clock_period_ns, "cycle",
                    o.issue_cycle - static_cast<std::uint64_t>(cycle_origin_), "cycles", end - o.issue_cycle);
  open_head_ = (open_head_ + 1) % open_.size();
  --open_count_;
}

}  // namespace div2a::vp
