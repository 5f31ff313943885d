#include "machine/image_processor.hpp"

#include "machine/div2a_machine.hpp"
#include "voxel_processor/processor_interface/register_map.hpp"

namespace div2a::machine {

namespace regs = vp::regs;

namespace {
vp::VoxelProcessorParams vp_params(const MachineParams& p, int index) {
  vp::VoxelProcessorParams q;
  q.memory = p.memory;
  q.processor = index;
  q.clock_period_ns = p.vp_clock_period_ns;
  q.sram_access_ns = p.sram_access_ns;
  q.r3 = p.r3;
  q.corner = p.corner;
  q.instruction_fifo_depth = p.instruction_fifo_depth;
  q.result_fifo_depth = p.result_fifo_depth;
  return q;
}
std::uint32_t coord_bits(FixedCoord c) { return static_cast<std::uint32_t>(c) & ((1u << kCoordBits) - 1); }
}  // namespace

ImageProcessor::ImageProcessor(sc_core::sc_module_name name, int index, const MachineParams& params, Div2aMachine& m)
    : sc_core::sc_module(name),
      voxel_processor("voxel_processor", vp_params(params, index)),
      ray_tracing_processor_("ray_tracing_processor", index, params, m, stats_),
      io_processor_("io_processor", index, m, ray_tracing_processor_, stats_) {
  ray_tracing_processor_.iSocketP0.bind(voxel_processor.tSocketP0);
  ray_tracing_processor_.iSocketP1.bind(voxel_processor.tSocketP1);
  ray_tracing_processor_.on_start = [this] { voxel_processor.align_clock_to_now(); };
  ray_tracing_processor_.enable_fast_polls(&voxel_processor, true);
}

RayTracingProcessor::RayTracingProcessor(sc_core::sc_module_name name, int index, const MachineParams& params,
                                         Div2aMachine& m, ImageProcessorStats& stats)
    : sc_core::sc_module(name),
      iSocketP0("iSocketP0"),
      iSocketP1("iSocketP1"),
      index_(index),
      params_(params),
      machine_(m),
      stats_(stats) {
  port_access_time_ = sc_core::sc_time(params.dsp.cycle_ns * params.dsp.port_access_cycles, sc_core::SC_NS);
  tlm_utils::tlm_quantumkeeper::set_global_quantum(sc_core::sc_time(1, sc_core::SC_US));
  qk_.reset();
  SC_THREAD(run);
}

IOProcessor::IOProcessor(sc_core::sc_module_name name, int index, Div2aMachine& machine, RayTracingProcessor& rtp,
                         ImageProcessorStats& stats)
    : sc_core::sc_module(name), index_(index), machine_(machine), rtp_(rtp), stats_(stats) {
  SC_THREAD(from_left);
  SC_THREAD(from_right);
}

void RayTracingProcessor::work(int cycles) {
  const sc_core::sc_time t =
      cycles == params_.dsp.port_access_cycles ? port_access_time_ : sc_core::sc_time(params_.dsp.cycle_ns * cycles, sc_core::SC_NS);
  qk_.inc(t);
  stats_.dsp_busy += t;
}

std::uint32_t RayTracingProcessor::access(bool write, std::uint32_t address, std::uint32_t data) {
  tlm::tlm_generic_payload& t = payload_;  // one payload for every access: constructing one allocates
  regs::word_payload(t, write, address, &data);
  sc_core::sc_time delay = qk_.get_local_time();
  // Instructions go through P0, results come back through P1 (docs/register-map.md).
  (write ? iSocketP0 : iSocketP1)->b_transport(t, delay);
  if (t.get_response_status() != tlm::TLM_OK_RESPONSE)
    SC_REPORT_ERROR("div2a/ray_tracing_processor", "voxel processor port access refused");
  qk_.set(delay);
  work(params_.dsp.port_access_cycles);
  if (qk_.need_sync()) qk_.sync();
  return data;
}

void RayTracingProcessor::issue(Opcode op, const FixedPoint3& p, const FixedPoint3& d, std::uint32_t data) {
  access(true, regs::kX, coord_bits(p.x));
  access(true, regs::kY, coord_bits(p.y));
  access(true, regs::kZ, coord_bits(p.z));
  access(true, regs::kDX, coord_bits(d.x));
  access(true, regs::kDY, coord_bits(d.y));
  access(true, regs::kDZ, coord_bits(d.z));
  if (op == Opcode::LoadThreshold) access(true, regs::kData, data);
  access(true, regs::kOpcode, static_cast<std::uint32_t>(op));
}

ResultRecord RayTracingProcessor::wait_record(bool flags_only) {
  std::uint32_t v;
  waiting_ = Waiting::Record;
  waiting_since_ = sc_core::sc_time_stamp() + qk_.get_local_time();
  while (!((v = access(false, regs::kResultValue, 0)) & regs::kResultValidBit)) {
    stats_.dsp_polling += port_access_time_;
    if (!fast_polls_ || !voxel_processor_) continue;
    // The polls that will still find the FIFO empty, charged without their port accesses: the
    // DSP polls every port_access_time_, an empty read changes nothing in the voxel processor,
    // and the pipeline, run ahead to its next record, says which poll is the first to see it.
    // The same time, the same work and the same syncs as polling one by one (a test compares).
    // A lookahead that finds no record still tells: the FIFO stays empty up to the cycle it reached.
    const bool found = voxel_processor_->run_until_result(kPollLookahead);
    const std::uint64_t first_full = voxel_processor_->cycle() + (found ? 0 : 1);  // polls before it find nothing
    sc_core::sc_time next = sc_core::sc_time_stamp() + qk_.get_local_time();  // the next poll's time
    while (voxel_processor_->cycle_at(next) < first_full) {
      work(params_.dsp.port_access_cycles);
      if (qk_.need_sync()) qk_.sync();
      stats_.dsp_polling += port_access_time_;
      next = sc_core::sc_time_stamp() + qk_.get_local_time();
    }
  }
  waiting_ = Waiting::Nothing;
  ResultRecord r;
  r.value = static_cast<VoxelValue>(v & 0xFFF);
  r.flags = static_cast<std::uint8_t>((v >> 16) & 0x1F);
  if (flags_only && !(r.flags & kFlagEndOfSegment)) {  // a record to drop: only flush it
    access(true, regs::kFlush, 0);
    ++stats_.records;
    return r;
  }
  if (!(r.flags & kFlagEndOfSegment)) {  // a point record: the rest of its fields
    const std::uint32_t xy = access(false, regs::kResultNormalXY, 0), zl = access(false, regs::kResultNormalZLength, 0);
    r.normal = {regs::decode_normal(xy & 0xFFFF), regs::decode_normal(xy >> 16), regs::decode_normal(zl & 0xFFFF)};
    r.length = static_cast<std::uint16_t>(zl >> 16);
    const std::uint32_t l = access(false, regs::kResultLut, 0);
    r.lut = LutEntry{static_cast<std::uint8_t>(l), static_cast<std::uint8_t>(l >> 8), static_cast<std::uint8_t>(l >> 16),
                     static_cast<std::uint8_t>(l >> 24), static_cast<std::uint8_t>(access(false, regs::kResultHighlight, 0))};
  }
  const std::uint32_t cs = access(false, regs::kResultCountSegment, 0);
  r.count = static_cast<std::uint16_t>(cs & 0xFFFF);
  r.segment = static_cast<SegmentNumber>(cs >> 16);
  access(true, regs::kFlush, 0);
  ++stats_.records;
  return r;
}

void RayTracingProcessor::send(RayMessage m) {
  work(params_.dsp.message_cycles);
  qk_.sync();  // messages leave at the DSP's own time
  ++stats_.messages_sent;
  machine_.route(index_, m);
}

void RayTracingProcessor::forward_or_finish(RayMessage m, const FixedPoint3& next) {
  if (!render::inside_cube(next, params_.memory.clen)) {  // the ray leaves the volume: done
    qk_.sync();
    machine_.final_value(index_, m);
    ++stats_.finals;
    return;
  }
  m.first = next;
  m.destination = render::owner(next, machine_.geometry().sclen, params_.memory.p);
  machine_.handover(index_, m.destination);
  if (m.destination == index_) {  // the next subcube is this processor's own: it stays in memory
    m.arrived_on_link = -1;
    inbox_.push_back(m);
    return;
  }
  send(m);
}

double RayTracingProcessor::local_ns() const {
  return (sc_core::sc_time_stamp() + qk_.get_local_time()).to_seconds() * 1e9;
}

void RayTracingProcessor::segment(RayMessage m) {
  TraceRecorder* const events = machine_.event_trace();
  if (events) {  // the whole segment on the DSP's track: previewing, shading, the hand-over
    const double start = local_ns();
    const std::uint64_t records = stats_.records;
    segment_work(m);
    events->complete(index_, TraceRecorder::kDsp, "segment", start, local_ns() - start, "pixel", m.pixel, "records",
                     stats_.records - records);
    return;
  }
  segment_work(m);
}

void RayTracingProcessor::segment_work(RayMessage m) {
  ++stats_.segments;
  render::RayState& st = m.state;
  FixedPoint3 p = m.first;
  if (st.previewing) {  // previewing: search until the threshold or the end of the segment
    ++stats_.searches;
    issue(Opcode::Search, p, m.increment);
    const ResultRecord end = wait_record();
    if (!(end.flags & kFlagThresholdExceeded)) {
      forward_or_finish(m, render::advance(p, m.increment, end.count));
      return;
    }
    p = render::advance(p, m.increment, end.count - 1u);  // the point that exceeded it
    st.previewing = false;
  }
  ++stats_.traces;
  issue(Opcode::Trace1, p, m.increment);
  for (;;) {
    const ResultRecord r = wait_record(st.terminated);
    if (r.flags & kFlagEndOfSegment) {
      if (st.terminated) {
        qk_.sync();
        machine_.final_value(index_, m);
        ++stats_.finals;
      } else {
        forward_or_finish(m, render::advance(p, m.increment, r.count));
      }
      return;
    }
    if (st.terminated) continue;  // the rest of the segment is read and dropped
    work(params_.dsp.shade_cycles + params_.dsp.composite_cycles);
    render::shade_and_composite(st, r, params_.render);
  }
}

void RayTracingProcessor::run() {
  if (on_start) on_start();
  // Load the segment lookup table and the previewing threshold.
  for (int s = 0; s < kSegmentCount; ++s) {
    const LutEntry& e = params_.render.lut[static_cast<std::size_t>(s)];
    access(true, regs::kLutIndex, static_cast<std::uint32_t>(s));
    access(true, regs::kLutEntry, e.r | e.g << 8 | e.b << 16 | static_cast<std::uint32_t>(e.opacity) << 24);
    access(true, regs::kLutHighlight, e.highlight);
    access(true, regs::kOpcode, static_cast<std::uint32_t>(Opcode::LutWrite));
  }
  issue(Opcode::LoadThreshold, FixedPoint3{}, FixedPoint3{}, params_.render.threshold);
  // Ray initiation (2.2): the rays whose first point lies in one of this processor's subcubes.
  const render::ViewParams& v = params_.render.view;
  const int clen = params_.memory.clen, sclen = machine_.geometry().sclen;
  const double initiation_start = local_ns();
  // The DSP keeps in step with the rest of the machine while it sets its rays up (the quantum
  // keeper's syncs), so that its clock never runs a whole initiation ahead of the others; its own
  // rays still come first, before any message that arrived meanwhile (the software's order).
  {  // a block: this thread never returns, so what it keeps on its stack past here is never freed
  std::deque<RayMessage> own;
  for (int y = 0; y < v.height; ++y)
    for (int x = 0; x < v.width; ++x) {
      const render::Ray ray = render::setup_ray(v, clen, x, y);
      if (!ray.hits) {
        if (index_ == 0) machine_.count_background();
        continue;
      }
      if (render::owner(ray.first, sclen, params_.memory.p) != index_) continue;
      work(params_.dsp.ray_setup_cycles);
      RayMessage m;
      m.pixel = static_cast<std::uint32_t>(y * v.width + x);
      m.first = ray.first;
      m.increment = ray.increment;
      m.state.previewing = params_.render.previewing;
      m.destination = index_;
      ++stats_.rays_started;
      machine_.ray_started(m.pixel);
      own.push_back(m);
      if (qk_.need_sync()) qk_.sync();
    }
  inbox_.insert(inbox_.begin(), own.begin(), own.end());
  stats_.inbox_peak = std::max<std::uint64_t>(stats_.inbox_peak, inbox_.size());
  }
  if (TraceRecorder* events = machine_.event_trace())
    events->complete(index_, TraceRecorder::kDsp, "ray initiation", initiation_start, local_ns() - initiation_start,
                     "rays", stats_.rays_started);
  for (;;) {
    while (!inbox_.empty()) {
      RayMessage m = inbox_.front();
      inbox_.pop_front();
      if (m.arrived_on_link >= 0) work(params_.dsp.message_cycles);  // unpack a message from the ring
      segment(m);
    }
    qk_.sync();
    if (inbox_.empty()) {
      waiting_ = Waiting::Messages;
      waiting_since_ = sc_core::sc_time_stamp();
      sc_core::wait(inbox_event_);
      waiting_ = Waiting::Nothing;
    }
  }
}

void IOProcessor::run(int direction) {
  auto& pending = pending_[static_cast<std::size_t>(direction)];
  for (;;) {
    sc_core::wait(arrival_event_[static_cast<std::size_t>(direction)].default_event());
    // The clock is read again for every message: a forward may have waited for room meanwhile,
    // and messages that arrived during the wait are due now.
    while (!pending.empty() && pending.begin()->first <= sc_core::sc_time_stamp()) {
      RayMessage m = pending.begin()->second;
      pending.erase(pending.begin());
      if (m.destination == index_) {  // for this processor: into the ray tracing processor's memory
        ++stats_.messages_received;
        machine_.release_link(m);
        rtp_.deliver(m);
      } else {  // store and forward, further along the same direction, once there is room
        ++stats_.messages_forwarded;
        RayMessage out = m;
        machine_.route(index_, out);
        machine_.release_link(m);
      }
    }
  }
}

}  // namespace div2a::machine
