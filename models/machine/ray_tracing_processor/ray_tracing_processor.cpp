#include "machine/ray_tracing_processor/ray_tracing_processor.hpp"

#include "machine/central_bus/central_bus.hpp"
#include "machine/ring.hpp"
#include "voxel_processor/processor_interface/register_map.hpp"

namespace div2a::machine {

namespace regs = vp::regs;

namespace {
std::uint32_t coord_bits(FixedCoord c) { return static_cast<std::uint32_t>(c) & ((1u << kCoordBits) - 1); }
}  // namespace

RayTracingProcessor::RayTracingProcessor(sc_core::sc_module_name name, int index, const MachineParams& params,
                                         const Geometry& geometry, ImageProcessorStats& stats, const sc_core::sc_event& start)
    : sc_core::sc_module(name),
      iSocketP0("iSocketP0"),
      iSocketP1("iSocketP1"),
      iSocketRing("iSocketRing"),
      tSocketRing("tSocketRing"),
      iSocketBus("iSocketBus"),
      index_(index),
      params_(params),
      geometry_(geometry),
      stats_(stats),
      start_(start),
      cycle_ns_(params.dsp.effective_cycle_ns()),
      rays_in_flight_(static_cast<std::size_t>(params.dsp.rays_in_flight)),
      reading_(params.dsp.result_reading),
      counted_(params.dsp.cost_model == DspCostModelKind::Counted),
      shared_memory_(params.io.kind != IoKind::Free),
      handovers_(static_cast<std::size_t>(geometry.p) + 1, 0) {
  const DspCostModel& d = params.dsp;
  // Counted: the access is its interface's bus time (a faster DSP does not make the voxel
  // processor's bus faster); estimated: the table's cycles of the DSP, as before.
  port_access_time_ = counted_ ? sc_core::sc_time(std::max(d.port_access_ns, cycle_ns_), sc_core::SC_NS)
                               : sc_core::sc_time(cycle_ns_ * d.port_access_cycles, sc_core::SC_NS);
  // Counted: each fetch and data access pays its memory's wait states (docs/c40.md, "Where code,
  // data and messages live"), the CALL's fetch and push included; the messages beyond on-chip RAM
  // wait in dsp.inbox_memory. Estimated: no memory is modelled, the inbox unbounded as before.
  const int w_code = counted_ ? d.wait_states(d.code_memory) : 0, w_data = counted_ ? d.wait_states(d.data_memory) : 0;
  inbox_on_chip_ = counted_ ? static_cast<std::size_t>(d.inbox_on_chip_messages()) : static_cast<std::size_t>(-1);
  for (int i = 0; i < kDspPathCount; ++i) {
    const DspPath p = static_cast<DspPath>(i);
    const DspPathInfo& in = info(p);
    int c = 0;
    if (p == DspPath::InboxExternalRead)  // a word: its wait states (the instruction's cycle is the routine's)
      c = counted_ ? d.inbox_wait_states() : 0;
    else if (p == DspPath::InboxExternalWrite)  // its listing already counts the store at the data's wait states
      c = counted_ ? std::max(0, d.inbox_wait_states() - w_data) : 0;
    else if (p == DspPath::PortAccess)
      c = counted_ ? 0 : d.port_access_cycles;  // counted: its time is the interface's, not the DSP's cycles
    else if (p == DspPath::Interrupt)           // counted: the response only, the handler is interrupt.asm's
      c = counted_ ? d.interrupt_latency_cycles : d.interrupt_cycles;
    else if (p == DspPath::DmaRecord)  // estimated only: counted, dma.asm's paths take its place
      c = counted_ ? 0 : d.dma_record_cycles;
    else if (counted_)
      c = in.counted + (in.called ? kCallCycles : 0) + (in.fetches + (in.called ? kCallFetches : 0)) * w_code +
          (in.data_accesses + (in.called ? kCallDataAccesses : 0)) * w_data;
    else  // the estimated table: what it names, nothing for the rest
      switch (p) {
        case DspPath::RaySetupParallelHit:
        case DspPath::RaySetupParallelHit1:
        case DspPath::RaySetupParallelHit2:
        case DspPath::RaySetupPerspectiveHit:
        case DspPath::RaySetupPerspectiveHit1:
        case DspPath::RaySetupPerspectiveHit2:
          c = d.ray_setup_cycles;
          break;
        case DspPath::ShadeTransparent:
        case DspPath::ShadeUnlit:
        case DspPath::ShadeDiffuse:
        case DspPath::ShadeSpecular:
          c = d.shade_cycles;
          break;
        case DspPath::Composite:
          c = d.composite_cycles;
          break;
        case DspPath::MessageToRing:
        case DspPath::Unpack:
          c = d.message_cycles;
          break;
        default:
          break;
      }
    path_cycles_[static_cast<std::size_t>(i)] = c;
    path_time_[static_cast<std::size_t>(i)] =
        p == DspPath::PortAccess ? port_access_time_
        : p == DspPath::SharedMemory
            ? sc_core::sc_time(
                  params.io.kind == IoKind::Free ? 0.0 : kRayMessageWords * std::max(params.io.dsp_access_ns, cycle_ns_),
                  sc_core::SC_NS)
            : sc_core::sc_time(cycle_ns_ * c, sc_core::SC_NS);
  }
  poll_period_ = path_time_[static_cast<std::size_t>(DspPath::PortAccess)] + path_time_[static_cast<std::size_t>(DspPath::Poll)];
  tlm_utils::tlm_quantumkeeper::set_global_quantum(sc_core::sc_time(params.dsp.quantum_ns, sc_core::SC_NS));
  qk_.reset();
  tSocketRing.register_b_transport(this, &RayTracingProcessor::from_ring);
  SC_THREAD(run);
}

void RayTracingProcessor::charge(DspPath p) {
  const std::size_t i = static_cast<std::size_t>(p);
  const sc_core::sc_time& t = path_time_[i];
  qk_.inc(t);
  stats_.dsp_busy += t;
  ImageProcessorStats::PathCount& c = stats_.paths[i];
  ++c.calls;
  c.cycles += static_cast<std::uint64_t>(path_cycles_[i]);
  c.time += t;
}

void RayTracingProcessor::charge_inbox_words(DspPath p, int words) {
  const std::size_t i = static_cast<std::size_t>(p);
  const sc_core::sc_time t = path_time_[i] * static_cast<double>(words);
  qk_.inc(t);
  stats_.dsp_busy += t;
  ImageProcessorStats::PathCount& c = stats_.paths[i];
  c.calls += static_cast<std::uint64_t>(words);
  c.cycles += static_cast<std::uint64_t>(words) * static_cast<std::uint64_t>(path_cycles_[i]);
  c.time += t;
}

// A new message's slot: on-chip while on-chip RAM has one free, else in external memory.
// `takes_slot` false: it waits outside the DSP's memory (the I/O processor's) and takes none.
bool RayTracingProcessor::place_in_inbox(bool takes_slot) {
  if (!takes_slot) return false;
  ++inbox_slots_used_;
  stats_.inbox_peak_words = std::max<std::uint64_t>(stats_.inbox_peak_words, inbox_slots_used_ * kRayMessageWords);
  if (inbox_on_chip_used_ < inbox_on_chip_) {
    ++inbox_on_chip_used_;
    return false;
  }
  ++stats_.inbox_external;
  return true;
}

void RayTracingProcessor::note_inbox_peak() { stats_.inbox_peak = std::max<std::uint64_t>(stats_.inbox_peak, inbox_.size()); }

void RayTracingProcessor::idle(const sc_core::sc_time& t) { qk_.inc(t); }

void RayTracingProcessor::mark() {
  reached_ = sc_core::sc_time_stamp() + qk_.get_local_time();
  if (!polling_) work_horizon_ = reached_;
}

void RayTracingProcessor::stop_out_of_time() {
  out_of_time_ = true;
  sc_core::sc_stop();
  qk_.reset();
  for (;;) sc_core::wait(never_);  // the simulation has stopped: this process is not resumed
}

void RayTracingProcessor::wait_for(Waiting w) {
  waiting_ = w;
  waiting_since_ = sc_core::sc_time_stamp() + qk_.get_local_time();
}

void RayTracingProcessor::finish_at(const sc_core::sc_time& end) {
  if (reached_ <= end) return;
  sc_core::sc_time beyond = reached_ - end;
  if (beyond > stats_.dsp_busy) beyond = stats_.dsp_busy;
  stats_.dsp_busy -= beyond;
  stats_.dsp_beyond_end += beyond;
  if (polling_) stats_.dsp_polling -= beyond > stats_.dsp_polling ? stats_.dsp_polling : beyond;  // stopped while polling
  if (stats_.dsp_polling > stats_.dsp_busy) stats_.dsp_polling = stats_.dsp_busy;
  reached_ = end;
}

std::uint32_t RayTracingProcessor::access(bool write, std::uint32_t address, std::uint32_t data, bool poll) {
  tlm::tlm_generic_payload& t = payload_;  // one payload for every access: constructing one allocates
  regs::word_payload(t, write, address, &data);
  sc_core::sc_time delay = qk_.get_local_time();
  // Instructions go through P0, results come back through P1 (docs/register-map.md).
  (write ? iSocketP0 : iSocketP1)->b_transport(t, delay);
  if (t.get_response_status() != tlm::TLM_OK_RESPONSE)
    SC_REPORT_ERROR("div2a/ray_tracing_processor", "voxel processor port access refused");
  qk_.set(delay);
  // A poll that finds the result FIFO empty is not work (the watchdog's rule); the read that
  // finds a record is.
  if (poll) polling_ = !(data & regs::kResultValidBit);
  if (dma_access_) {  // the DMA channel's bus cycle: the CPU does not spend it (docs/machine.md)
    qk_.inc(port_access_time_);
    stats_.dma_time += port_access_time_;
  } else {
    charge(DspPath::PortAccess);
  }
  if (qk_.need_sync()) sync();
  return data;
}

void RayTracingProcessor::issue(Opcode op, const FixedPoint3& p, const FixedPoint3& d, std::uint32_t data) {
  charge(op == Opcode::LoadThreshold ? DspPath::IssueLoadThreshold : DspPath::IssueInstruction);  // issue.asm
  access(true, regs::kX, coord_bits(p.x));
  access(true, regs::kY, coord_bits(p.y));
  access(true, regs::kZ, coord_bits(p.z));
  access(true, regs::kDX, coord_bits(d.x));
  access(true, regs::kDY, coord_bits(d.y));
  access(true, regs::kDZ, coord_bits(d.z));
  if (op == Opcode::LoadThreshold) access(true, regs::kData, data);
  access(true, regs::kOpcode, static_cast<std::uint32_t>(op));
}

std::uint64_t RayTracingProcessor::cycles_to_sync() const {
  const std::uint64_t target = voxel_processor_->cycle_at(qk_.next_sync_point()), c = voxel_processor_->cycle();
  return target > c ? target - c : 0;
}

// Interrupt or DMA: no polls. The DSP idles until the voxel processor's result-valid line rises;
// the C40 samples its IIOF pins once per cycle, so it sees the line at the first DSP cycle at or
// after the record's write (the pipeline run ahead to it says when, as for the fast polls).
bool RayTracingProcessor::idle_until_record(bool may_leave) {
  polling_ = true;  // not work, for the watchdog
  const sc_core::sc_time step(cycle_ns_, sc_core::SC_NS);
  for (;;) {
    // May leave: the pipeline runs no further than the DSP's next sync, where a message may make
    // it issue; so an instruction never enters the FIFO later than the DSP wrote it.
    const bool found = voxel_processor_->run_until_result(may_leave ? cycles_to_sync() : kPollLookahead);
    const std::uint64_t first_full = voxel_processor_->cycle() + (found ? 0 : 1);
    const sc_core::sc_time t0 = sc_core::sc_time_stamp() + qk_.get_local_time();
    if (voxel_processor_->cycle_at(t0) < first_full) {  // the fewest DSP cycles n that see it
      std::uint64_t hi = 1;
      while (voxel_processor_->cycle_at(t0 + step * static_cast<double>(hi)) < first_full) hi *= 2;
      std::uint64_t lo = hi / 2;  // cycle_at(t0 + lo steps) < first_full (or lo = 0)
      while (hi - lo > 1) {
        const std::uint64_t mid = lo + (hi - lo) / 2;
        (voxel_processor_->cycle_at(t0 + step * static_cast<double>(mid)) < first_full ? lo : hi) = mid;
      }
      idle(step * static_cast<double>(hi));
    }
    if (qk_.need_sync()) sync();
    if (found) break;
    if (may_leave && !inbox_.empty()) return false;
  }
  polling_ = false;
  return true;
}

bool RayTracingProcessor::wait_record(ResultRecord& r, bool flags_only, bool may_leave) {
  std::uint32_t v;
  wait_for(Waiting::Record);
  mark();  // the work before the polls
  const bool dma = reading_ == ResultReading::Dma;
  dma_access_ = dma;  // DMA: the channel checks, reads and flushes the record
  auto leave = [&] {  // a message came and a slot is free: issue first, the record waits
    polling_ = false;
    waiting_ = Waiting::Nothing;
    dma_access_ = false;
    return false;
  };
  const bool polling = reading_ == ResultReading::Polling;
  if (polling) charge(DspPath::PollCallReturn);                                    // CALL poll (its RETS is charged with it)
  if (reading_ == ResultReading::Interrupt) charge(DspPath::InterruptCallReturn);  // CALL wait_irq, its RETSLT
  while (!((v = access(false, regs::kResultValue, 0, true)) & regs::kResultValidBit)) {
    if (!polling) {
      if (!idle_until_record(may_leave)) return leave();
      if (reading_ == ResultReading::Interrupt) {  // the interrupt service routine reads the record
        ++stats_.interrupts;
        charge(DspPath::Interrupt);      // the response
        charge(DspPath::InterruptWait);  // interrupt.asm: the read's branch, IDLE, RETI, the branch back
      }
      continue;
    }
    charge(DspPath::Poll);  // the branch back
    stats_.dsp_polling += poll_period_;
    if (may_leave && !inbox_.empty()) return leave();
    if (!fast_polls_ || !voxel_processor_) continue;
    // The polls that will still find the FIFO empty, charged without their port accesses: the
    // DSP polls every poll_period_, an empty read changes nothing in the voxel processor,
    // and the pipeline, run ahead to its next record, says which poll is the first to see it.
    // The same time, the same work and the same syncs as polling one by one (a test compares).
    // A lookahead that finds no record still tells: the FIFO stays empty up to the cycle it reached.
    // With a slot free for a message (several rays in flight), no further than the next sync.
    const bool found = voxel_processor_->run_until_result(may_leave ? cycles_to_sync() : kPollLookahead);
    const std::uint64_t first_full = voxel_processor_->cycle() + (found ? 0 : 1);  // polls before it find nothing
    sc_core::sc_time next = sc_core::sc_time_stamp() + qk_.get_local_time();       // the next poll's time
    polling_ = true;
    while (voxel_processor_->cycle_at(next) < first_full) {
      charge(DspPath::PortAccess);
      charge(DspPath::Poll);
      if (qk_.need_sync()) sync();
      stats_.dsp_polling += poll_period_;
      if (may_leave && !inbox_.empty()) return leave();
      next = sc_core::sc_time_stamp() + qk_.get_local_time();
    }
  }
  polling_ = false;
  waiting_ = Waiting::Nothing;
  if (polling) charge(DspPath::Poll);  // the last poll's branch, not taken
  r = ResultRecord{};
  r.value = static_cast<VoxelValue>(v & 0xFFF);
  r.flags = static_cast<std::uint8_t>((v >> 16) & 0x1F);
  if (dma && counted_) return dma_record(r, flags_only);
  // The record's routine before its accesses (the listing's flush is its last instruction but one).
  if (flags_only && !(r.flags & kFlagEndOfSegment)) {  // a record to drop: only flush it
    charge(DspPath::ReadRecordDropped);
    access(true, regs::kFlush, 0);
  } else {
    charge(r.flags & kFlagEndOfSegment ? DspPath::ReadRecordEndOfSegment : DspPath::ReadRecordPoint);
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
  }
  ++stats_.records;
  if (dma) {  // the CPU takes the record from the memory the DMA channel wrote it to
    dma_access_ = false;
    charge(DspPath::DmaRecord);
  }
  return true;
}

// Counted, dma: channel 0 of dma.asm reads the record's six result registers into the buffer and
// writes FLUSH (its bus cycles, not the CPU's: dma_time), whatever the record is; then the CPU takes
// the channel's interrupt (the response, dsp.interrupt_latency_cycles) and runs dma_record: IDLE,
// the handler's RETI, the decode from the buffer by read_record's rule, the re-arm.
bool RayTracingProcessor::dma_record(ResultRecord& r, bool flags_only) {
  const std::uint32_t xy = access(false, regs::kResultNormalXY, 0), zl = access(false, regs::kResultNormalZLength, 0);
  const std::uint32_t cs = access(false, regs::kResultCountSegment, 0), l = access(false, regs::kResultLut, 0);
  const std::uint32_t h = access(false, regs::kResultHighlight, 0);
  access(true, regs::kFlush, 0);
  dma_access_ = false;
  ++stats_.records;
  charge(DspPath::Interrupt);
  if (flags_only && !(r.flags & kFlagEndOfSegment)) {
    charge(DspPath::DmaRecordDropped);
    return true;
  }
  r.count = static_cast<std::uint16_t>(cs & 0xFFFF);
  r.segment = static_cast<SegmentNumber>(cs >> 16);
  if (r.flags & kFlagEndOfSegment) {
    charge(DspPath::DmaRecordEndOfSegment);
    return true;
  }
  r.normal = {regs::decode_normal(xy & 0xFFFF), regs::decode_normal(xy >> 16), regs::decode_normal(zl & 0xFFFF)};
  r.length = static_cast<std::uint16_t>(zl >> 16);
  r.lut = LutEntry{static_cast<std::uint8_t>(l), static_cast<std::uint8_t>(l >> 8), static_cast<std::uint8_t>(l >> 16),
                   static_cast<std::uint8_t>(l >> 24), static_cast<std::uint8_t>(h)};
  charge(DspPath::DmaRecordPoint);
  return true;
}

// A ray message onto the ring, through the I/O processor: the call returns once the port has
// taken it (it waits while the port's FIFOs hold a message the next processor has no room for).
void RayTracingProcessor::send(const RayMessage& m) {
  charge(DspPath::MessageToRing);
  if (shared_memory_) charge(DspPath::SharedMemory);  // its words written where the I/O processor reads them
  sync();                                             // messages leave at the DSP's own time
  ++stats_.messages_sent;
  encode(m, out_words_.data());
  write_payload(ring_payload_, static_cast<std::uint64_t>(m.destination), out_words_.data(), kRayMessageBytes);
  wait_for(Waiting::Ring);
  sc_core::sc_time delay = sc_core::SC_ZERO_TIME;
  iSocketRing->b_transport(ring_payload_, delay);
  require_ok(ring_payload_, "div2a/ray_tracing_processor", "a ray message to the ring");
  waiting_ = Waiting::Nothing;
}

// The ray's final value over the central bus to the frame buffer unit (the call returns when
// the bus has carried it).
void RayTracingProcessor::final_value(const RayMessage& m) {
  charge(DspPath::FinalValue);  // final.asm: the five words written; their transfer is the bus's time
  sync();
  encode_final(m, final_words_.data());
  write_payload(bus_payload_, kFrameBufferBase + m.pixel, final_words_.data(), kFinalValueBytes);
  wait_for(Waiting::Bus);
  sc_core::sc_time delay = sc_core::SC_ZERO_TIME;
  iSocketBus->b_transport(bus_payload_, delay);
  require_ok(bus_payload_, "div2a/ray_tracing_processor", "a final value to the frame buffer unit");
  waiting_ = Waiting::Nothing;
  ++stats_.finals;
}

// A ray message for this processor, from its I/O processor into the DSP's memory.
void RayTracingProcessor::from_ring(tlm::tlm_generic_payload& t, sc_core::sc_time&) {
  tlm::tlm_response_status refused = check_ray_message(t, geometry_.p);
  if (refused == tlm::TLM_OK_RESPONSE && t.get_address() != static_cast<std::uint64_t>(index_))
    refused = tlm::TLM_ADDRESS_ERROR_RESPONSE;  // a message for another processor
  if (refused != tlm::TLM_OK_RESPONSE) {
    t.set_response_status(refused);
    return;
  }
  RayMessage m = decode(words_of(t));
  m.hops = 1;  // from the ring: the DSP unpacks it (a hand-over within the processor is 0)
  // Its words reach the DSP's memory by the port's DMA (no CPU time); with an I/O processor it
  // waits in their shared memory instead and takes no slot of the DSP's.
  const bool slot = !shared_memory_;
  const bool external = place_in_inbox(slot);
  inbox_.push_back(InboxEntry{m, external, slot && !external});
  note_inbox_peak();
  inbox_event_.notify(sc_core::SC_ZERO_TIME);
  t.set_response_status(tlm::TLM_OK_RESPONSE);
}

void RayTracingProcessor::forward_or_finish(RayMessage m, const FixedPoint3& next) {
  if (!render::inside_cube(next, params_.vp.memory.clen)) {  // the ray leaves the volume: done
    charge(DspPath::MessageLeaves);
    final_value(m);
    return;
  }
  m.first = next;
  m.destination = render::owner(next, geometry_.sclen, params_.vp.memory.p);
  const int d = ring_distance(index_, m.destination, geometry_.p);
  ++handovers_[static_cast<std::size_t>(d + geometry_.p / 2)];
  if (m.destination == index_) {  // the next subcube is this processor's own: it stays in memory
    charge(DspPath::MessageOwnSubcube);
    m.hops = 0;
    const bool external = place_in_inbox(true);
    if (external) charge_inbox_words(DspPath::InboxExternalWrite, kRayMessageWords);  // message build writes its 12 words there
    inbox_.push_back(InboxEntry{m, external, !external});
    note_inbox_peak();
    return;
  }
  m.origin = index_;
  m.hops = 0;
  send(m);
}

double RayTracingProcessor::local_ns() const { return (sc_core::sc_time_stamp() + qk_.get_local_time()).to_seconds() * 1e9; }

void RayTracingProcessor::start_segment(const RayMessage& m) {
  Flight f;
  f.start_ns = events_ ? local_ns() : 0.0;
  ++stats_.segments;
  f.m = m;
  f.p = m.first;
  f.search = m.state.previewing;  // previewing: search until the threshold or the end of the segment
  issue_flight(f);
}

// The flight's instruction into the voxel processor (search, or trace1 from its point).
void RayTracingProcessor::issue_flight(Flight f) {
  ++(f.search ? stats_.searches : stats_.traces);
  issue(f.search ? Opcode::Search : Opcode::Trace1, f.p, f.m.increment);
  flights_.push_back(f);
  stats_.in_flight_peak = std::max<std::uint64_t>(stats_.in_flight_peak, flights_.size() + ready_.size());
}

void RayTracingProcessor::close_flight(const Flight& f) {
  if (events_)  // the whole segment on the DSP's track: previewing, shading, the hand-over
    events_->complete(index_, TraceRecorder::kDsp, "segment", f.start_ns, local_ns() - f.start_ns, "pixel", f.m.pixel, "records",
                      f.records);
}

// A record for the oldest segment in flight (the voxel processor answers in issue order).
void RayTracingProcessor::record_for_head(const ResultRecord& r) {
  Flight& f = flights_.front();
  ++f.records;
  // Each branch charges dispatch.asm's `record` path that makes the same choice.
  if (f.search) {  // the search's one record: the end of the segment, or the point over the threshold
    Flight g = f;
    flights_.pop_front();
    if (!(r.flags & kFlagThresholdExceeded)) {
      charge(DspPath::RecordSearchEnd);
      forward_or_finish(g.m, render::advance(g.p, g.m.increment, r.count));
      close_flight(g);
      return;
    }
    g.p = render::advance(g.p, g.m.increment, r.count - 1u);  // the point that exceeded it
    g.m.state.previewing = false;
    g.search = false;
    // Its trace1 joins the back of the line. With fewer instructions outstanding than the FIFO
    // holds it cannot find the FIFO full; otherwise it waits its turn in the DSP (ready_).
    if (flights_.size() < static_cast<std::size_t>(params_.vp.instruction_fifo_depth)) {
      charge(DspPath::RecordThresholdIssued);
      issue_flight(g);
    } else {
      charge(DspPath::RecordThresholdQueued);
      ready_.push_back(g);
    }
    return;
  }
  render::RayState& st = f.m.state;
  if (r.flags & kFlagEndOfSegment) {
    charge(st.terminated ? DspPath::RecordEndFinal : DspPath::RecordEndForward);
    const Flight g = f;
    flights_.pop_front();
    if (g.m.state.terminated)
      final_value(g.m);
    else
      forward_or_finish(g.m, render::advance(g.p, g.m.increment, r.count));
    close_flight(g);
    return;
  }
  if (st.terminated) {  // the rest of the segment is read and dropped
    charge(DspPath::RecordDropped);
    return;
  }
  charge(DspPath::RecordPoint);
  static constexpr DspPath kShade[] = {DspPath::ShadeTransparent, DspPath::ShadeUnlit, DspPath::ShadeDiffuse,
                                       DspPath::ShadeSpecular};
  if (on_shade) on_shade(r, st);
  const render::ShadePath path = render::shade_and_composite(st, r, params_.render);
  charge(kShade[static_cast<int>(path)]);
  // The listing composites only what it shaded; the estimated table charges every record both.
  if (path != render::ShadePath::Transparent || !counted_) charge(DspPath::Composite);
}

// Whether an instruction may be written now without waiting: with fewer outstanding than the
// FIFO holds it may; otherwise the status register says (one port access).
bool RayTracingProcessor::instruction_room() {
  if (flights_.size() < static_cast<std::size_t>(params_.vp.instruction_fifo_depth)) return true;
  return !(access(false, regs::kStatus, 0) & regs::kStatusInstructionFull);
}

void RayTracingProcessor::begin_frame(const render::ViewParams& view) {
  params_.render.view = view;
  stats_ = ImageProcessorStats{};
  background_ = 0;
  started_.clear();
  std::fill(handovers_.begin(), handovers_.end(), 0);
  work_horizon_ = reached_ = sc_core::sc_time_stamp();
  ++frame_;
}

void RayTracingProcessor::run() {
  sc_core::wait(start_);      // loading is done: the frame's time 0
  for (;;) frame_software();  // returns when the next frame of a sequence starts
}

void RayTracingProcessor::frame_software() {
  const std::uint64_t frame = frame_;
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
  if (counted_ && reading_ == ResultReading::Dma) charge(DspPath::DmaSetup);  // dma.asm: the channel started
  // Ray initiation (2.2): the rays whose first point lies in one of this processor's subcubes.
  const render::ViewParams& v = params_.render.view;
  const int clen = params_.vp.memory.clen, sclen = geometry_.sclen;
  const double initiation_start = local_ns();
  // The DSP keeps in step with the rest of the machine while it sets its rays up (the quantum
  // keeper's syncs), so that its clock never runs a whole initiation ahead of the others; its own
  // rays still come first, before any message that arrived meanwhile (the software's order).
  {  // a block: this thread never returns, so what it keeps on its stack past here is never freed
    std::deque<InboxEntry> own;
    for (int y = 0; y < v.height; ++y)
      for (int x = 0; x < v.width; ++x) {
        const render::Ray ray = render::setup_ray(v, clen, x, y);
        if (!ray.hits) {
          if (index_ == 0) ++background_;
          continue;
        }
        if (render::owner(ray.first, sclen, params_.vp.memory.p) != index_) continue;
        // The hit's path by the axes it is parallel to (a direction is parallel to two at most).
        charge(static_cast<DspPath>(
            static_cast<int>(v.perspective ? DspPath::RaySetupPerspectiveHit : DspPath::RaySetupParallelHit) +
            std::min(ray.parallel_axes, 2)));
        RayMessage m;
        m.pixel = static_cast<std::uint32_t>(y * v.width + x);
        m.first = ray.first;
        m.increment = ray.increment;
        m.state.previewing = params_.render.previewing;
        m.destination = index_;
        ++stats_.rays_started;
        started_.push_back(m.pixel);
        const bool external = place_in_inbox(true);
        if (external) charge_inbox_words(DspPath::InboxExternalWrite, kRaySetupSlotWords);  // ray set-up writes its words there
        own.push_back(InboxEntry{m, external, !external});
        if (qk_.need_sync()) sync();
      }
    inbox_.insert(inbox_.begin(), own.begin(), own.end());
    note_inbox_peak();
  }
  if (events_)
    events_->complete(index_, TraceRecorder::kDsp, "ray initiation", initiation_start, local_ns() - initiation_start, "rays",
                      stats_.rays_started);
  mark();
  if (on_initiated) on_initiated();
  // The DSP's loop: issue while a slot is free and a segment waits (a trace1 after its search
  // first, then the inbox's messages in their order), else take the next record.
  // Each choice charges dispatch.asm's `dispatch` path that makes it (STATUS read or not).
  const std::size_t depth = static_cast<std::size_t>(params_.vp.instruction_fifo_depth);
  for (;;) {
    bool room = true;
    while (!ready_.empty()) {
      const bool asked = flights_.size() >= depth;  // instruction_room reads STATUS
      if (!(room = instruction_room())) {
        charge(DspPath::DispatchWaitFullReady);
        break;
      }
      charge(asked ? DspPath::DispatchIssueReadyStatus : DspPath::DispatchIssueReady);
      issue_flight(ready_.front());
      ready_.pop_front();
    }
    while (room && ready_.empty() && flights_.size() < rays_in_flight_ && !inbox_.empty()) {
      const bool asked = flights_.size() >= depth;
      if (!(room = instruction_room())) {
        charge(DspPath::DispatchWaitFullTake);
        break;
      }
      charge(asked ? DspPath::DispatchTakeMessageStatus : DspPath::DispatchTakeMessage);
      const InboxEntry e = inbox_.front();
      inbox_.pop_front();
      const RayMessage& m = e.m;
      if (e.on_chip) --inbox_on_chip_used_;
      if (e.on_chip || e.external) --inbox_slots_used_;
      if (m.hops > 0) {  // unpack a message from the ring, read from the memory shared with the I/O processor
        if (shared_memory_) charge(DspPath::SharedMemory);
        charge(DspPath::Unpack);
      }
      // From an external slot its 12 words are read once (unpacking's reads, or the start's copy
      // into the segment's on-chip slot).
      if (e.external) charge_inbox_words(DspPath::InboxExternalRead, kRayMessageWords);
      start_segment(m);
    }
    if (flights_.empty()) {  // (the inbox is empty too: a message would have been taken)
      charge(DspPath::DispatchIdle);
      sync();
      if (inbox_.empty()) {
        wait_for(Waiting::Messages);
        sc_core::wait(inbox_event_ | start_);  // a message, or a sequence's next frame
        waiting_ = Waiting::Nothing;
        if (frame_ != frame) return;
      }
      continue;
    }
    if (room) charge(DspPath::DispatchWait);  // (a full FIFO's wait is charged above)
    const Flight& f = flights_.front();
    ResultRecord r;
    const bool may_leave = room && flights_.size() + ready_.size() < rays_in_flight_;
    if (wait_record(r, !f.search && f.m.state.terminated, may_leave)) record_for_head(r);
  }
}

}  // namespace div2a::machine
