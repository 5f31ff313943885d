// The ray tracing processor (paper 2.3): the TMS320C40's software as a SystemC process. It
// initiates rays, previews with search, shades with trace1, composites, and sends ray messages
// and final values. It talks only through its sockets: iSocketP0 / iSocketP1 to its voxel
// processor, iSocketRing to its I/O processor (a ray message for another processor; the call
// returns when the message is on its way, docs/machine.md), tSocketRing from it (a message for
// this processor, into the DSP's memory), iSocketBus to the central bus (a final value; the call
// returns when the bus has carried it to the frame buffer unit).
//
// Up to dsp.rays_in_flight segments, each of a different ray, are in flight at a time: their
// instructions issued, their records not all read (1: the paper's serial software). The voxel
// processor returns records in the order of its instructions, so the records belong to the
// in-flight segments in issue order (flights_); each ray has one segment in flight, so its
// compositing stays front to back. The messages waiting for the DSP are its inbox.
// docs/machine.md "Several rays in flight".
#pragma once

#include <algorithm>
#include <cstdint>
#include <deque>
#include <functional>
#include <vector>

#include <tlm_utils/simple_initiator_socket.h>
#include <tlm_utils/simple_target_socket.h>
#include <tlm_utils/tlm_quantumkeeper.h>
#include <systemc>
#include <tlm>

#include "common/config.hpp"
#include "machine/machine_params.hpp"
#include "machine/ray_message.hpp"
#include "machine/ray_tracing_processor/dsp_routines.hpp"
#include "output/trace_events.hpp"
#include "voxel_processor/voxel_processor.hpp"

namespace div2a::machine {

// What one image processor did in a frame (its ray tracing and I/O processors write into it).
struct ImageProcessorStats {
  std::uint64_t rays_started = 0, segments = 0, records = 0, messages_sent = 0, messages_forwarded = 0;
  std::uint64_t messages_received = 0;
  std::uint64_t inbox_peak = 0;                          // ray messages waiting in the ray tracing processor's memory
  std::uint64_t inbox_peak_words = 0;                    // the words they take at their peak (12 a message)
  std::uint64_t inbox_external = 0;                      // messages placed in external memory (dsp.inbox_memory)
  sc_core::sc_time dsp_polling = sc_core::SC_ZERO_TIME;  // of dsp_busy: polls of an empty FIFO
  std::uint64_t finals = 0, searches = 0, traces = 0;
  sc_core::sc_time dsp_busy = sc_core::SC_ZERO_TIME;
  // Several rays in flight, interrupts and DMA (docs/statistics.md).
  std::uint64_t in_flight_peak = 0;                   // segments in flight at once
  std::uint64_t interrupts = 0;                       // records the DSP waited for with result_reading interrupt
  sc_core::sc_time dma_time = sc_core::SC_ZERO_TIME;  // the DMA channel's port accesses (not dsp_busy)
  // What dsp_busy is made of: each routine's path, how often it ran and the time charged for it
  // (dsp_routines.hpp); their sum less dsp_beyond_end (charged past the frame's end, dropped) is dsp_busy.
  struct PathCount {
    std::uint64_t calls = 0, cycles = 0;
    sc_core::sc_time time = sc_core::SC_ZERO_TIME;
  };
  std::array<PathCount, kDspPathCount> paths{};
  sc_core::sc_time dsp_beyond_end = sc_core::SC_ZERO_TIME;
};

class RayTracingProcessor : public sc_core::sc_module {
 public:
  SC_HAS_PROCESS(RayTracingProcessor);
  tlm_utils::simple_initiator_socket<RayTracingProcessor> iSocketP0, iSocketP1;
  tlm_utils::simple_initiator_socket<RayTracingProcessor> iSocketRing;
  tlm_utils::simple_target_socket<RayTracingProcessor> tSocketRing;
  tlm_utils::simple_initiator_socket<RayTracingProcessor> iSocketBus;

  // `start`: the frame's start (loading done), notified by the machine.
  RayTracingProcessor(sc_core::sc_module_name name, int index, const MachineParams& params, const Geometry& geometry,
                      ImageProcessorStats& stats, const sc_core::sc_event& start);
  std::function<void()> on_start;      // called when the frame starts (the voxel processor's clock alignment)
  std::function<void()> on_initiated;  // called when ray initiation is done (progress of the background pixels)
  // Called with each point record the software shades and the ray before it (the tests replay
  // these inputs on the C40 listings).
  std::function<void(const ResultRecord&, const render::RayState&)> on_shade;
  // The voxel processor behind P0/P1, used only to charge polls of an empty result FIFO without
  // their port accesses (a simulation shortcut with the same timing; off: every poll a TLM read).
  void enable_fast_polls(vp::VoxelProcessor* vp, bool on) {
    voxel_processor_ = vp;
    fast_polls_ = on;
  }
  static constexpr std::uint64_t kPollLookahead = 1u << 16;  // cycles; a record comes far sooner
  // SystemC's time is a 64-bit count (2^64 ps, 213 days at the default resolution) that wraps
  // without a word: the DSP's clock stops the simulation once it is past half of it, before its own
  // time (simulated time plus its quantum's offset, at most one task beyond) could wrap.
  static constexpr std::uint64_t kTimeLimit = std::uint64_t(1) << 63;  // in sc_time's resolution
  bool out_of_time() const { return out_of_time_; }
  void set_event_trace(TraceRecorder* t) { events_ = t; }

  // What the DSP waits for now (for the watchdog's diagnosis), and since when.
  enum class Waiting { Nothing, Record, Messages, Ring, Bus };
  Waiting waiting() const { return waiting_; }
  sc_core::sc_time waiting_since() const { return waiting_since_; }
  std::size_t inbox_size() const { return inbox_.size(); }
  // The end of the DSP's last work (its polls of an empty result FIFO excluded), as far as it has
  // gone: the watchdog counts work up to it as progress.
  sc_core::sc_time work_horizon() const { return work_horizon_; }
  // Counted for the frame's statistics and checks.
  std::uint64_t background() const { return background_; }  // pixels whose ray misses the cube (P0 counts them)
  const std::vector<std::uint32_t>& started_pixels() const { return started_; }
  const std::vector<std::uint64_t>& handovers_by_ddist() const { return handovers_; }  // index ddist + p/2
  // Closes the statistics at the frame's end (work the DSP's clock ran ahead beyond it is dropped).
  void finish_at(const sc_core::sc_time& end);
  // The next frame of a sequence (sequence.frames), before its start is notified: the view, and the
  // frame's counters from zero. The software then sets up the view's rays as for the first frame.
  void begin_frame(const render::ViewParams& view);

 private:
  void run();
  void frame_software();  // one frame: set-up, ray initiation, then segments until the next frame starts
  // One segment in flight: its ray, the point its instruction starts at, search or trace1.
  struct Flight {
    RayMessage m;
    FixedPoint3 p;
    bool search = false;
    double start_ns = 0;        // for the event trace
    std::uint64_t records = 0;  // read so far (for the event trace)
  };
  void start_segment(const RayMessage& m);
  void issue_flight(Flight f);
  void record_for_head(const ResultRecord& r);
  void close_flight(const Flight& f);
  bool instruction_room();
  std::uint64_t cycles_to_sync() const;  // voxel processor cycles up to the DSP's next sync
  bool idle_until_record(bool may_leave);
  double local_ns() const;  // the DSP's own time (simulated time plus its quantum keeper's offset)
  void forward_or_finish(RayMessage m, const FixedPoint3& next);
  void send(const RayMessage& m);
  void final_value(const RayMessage& m);
  void from_ring(tlm::tlm_generic_payload& t, sc_core::sc_time& delay);
  // DSP-side port accesses (paper 3.1 register map).
  std::uint32_t access(bool write, std::uint32_t address, std::uint32_t data, bool poll = false);
  void issue(Opcode op, const FixedPoint3& p, const FixedPoint3& d, std::uint32_t data = 0);
  // The head record of the result FIFO, read and flushed. With `may_leave` (a slot free for a
  // waiting message), the wait gives up as soon as the inbox holds a message: false, nothing read.
  bool wait_record(ResultRecord& r, bool flags_only, bool may_leave);
  bool dma_record(ResultRecord& r, bool flags_only);  // counted dma: the channel's reads, dma.asm's CPU part
  void idle(const sc_core::sc_time& t);               // the DSP's clock advances without work (waiting for an interrupt)
  void charge(DspPath p);                             // the DSP runs one path of a routine (its time from path_time_)
  void mark();                                        // before the DSP's process may be suspended: how far its clock has gone
  void sync() {
    mark();
    if (reached_.value() > kTimeLimit) stop_out_of_time();
    qk_.sync();
  }
  void wait_for(Waiting w);
  [[noreturn]] void stop_out_of_time();

  int index_;
  MachineParams params_;
  Geometry geometry_;
  ImageProcessorStats& stats_;
  const sc_core::sc_event& start_;
  struct QuantumKeeper : tlm_utils::tlm_quantumkeeper {
    sc_core::sc_time next_sync_point() const { return m_next_sync_point; }
  } qk_;
  double cycle_ns_;  // the DSP's cycle: dsp.cycle_ns / dsp.speed_factor
  std::size_t rays_in_flight_;
  ResultReading reading_;
  bool dma_access_ = false;            // port accesses are the DMA channel's, not the CPU's
  std::deque<Flight> flights_;         // issued, in issue order: the next record is the front's
  std::deque<Flight> ready_;           // trace1s after their search, waiting for FIFO room
  std::uint64_t frame_ = 0;            // frames begun after the first (begin_frame)
  sc_core::sc_time port_access_time_;  // one register access of the DSP (computed once)
  bool counted_;                       // dsp.cost_model counted
  bool shared_memory_;                 // io.kind router or c40: messages pass through the memory shared with the I/O processor
  std::array<int, kDspPathCount> path_cycles_{};             // each path's cycles, CALL included (computed once)
  std::array<sc_core::sc_time, kDspPathCount> path_time_{};  // and their time
  sc_core::sc_time poll_period_;                             // an empty poll: its access and its branch
  tlm::tlm_generic_payload payload_;                         // reused by every port access
  tlm::tlm_generic_payload ring_payload_, bus_payload_;
  RayWords out_words_{};
  FinalWords final_words_{};
  // A ray message waiting for the DSP, and whether its slot is in external memory.
  struct InboxEntry {
    RayMessage m;
    bool external = false;  // its slot is in external memory
    bool on_chip = false;   // its slot is on-chip (neither: it waits in the I/O processor's memory)
  };
  std::deque<InboxEntry> inbox_;  // ray messages for this processor
  // Slots: the messages on-chip RAM holds (derived: DspCostModel::inbox_on_chip_messages), those in use.
  std::size_t inbox_on_chip_ = 0, inbox_on_chip_used_ = 0, inbox_slots_used_ = 0;
  bool place_in_inbox(bool takes_slot);           // a slot for a new message: true when it is external
  void charge_inbox_words(DspPath p, int words);  // words written to or read from an external slot
  void note_inbox_peak();
  sc_core::sc_event inbox_event_;
  bool out_of_time_ = false;
  sc_core::sc_event never_;  // what a DSP out of time waits for
  Waiting waiting_ = Waiting::Nothing;
  vp::VoxelProcessor* voxel_processor_ = nullptr;
  bool fast_polls_ = true, polling_ = false;
  sc_core::sc_time waiting_since_ = sc_core::SC_ZERO_TIME;
  sc_core::sc_time work_horizon_ = sc_core::SC_ZERO_TIME, reached_ = sc_core::SC_ZERO_TIME;
  std::uint64_t background_ = 0;
  std::vector<std::uint32_t> started_;
  std::vector<std::uint64_t> handovers_;
  TraceRecorder* events_ = nullptr;
};

}  // namespace div2a::machine
