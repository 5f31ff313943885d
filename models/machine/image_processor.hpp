// An image processor (paper figure 2.3) and its parts: the ray tracing processor (the C40's
// software as a SystemC process), the I/O processor (ring routing) and the voxel processor, which
// the ray tracing processor drives only through its ports P0 and P1.
#pragma once

#include <algorithm>
#include <array>
#include <cstdint>
#include <functional>
#include <deque>
#include <map>
#include <memory>
#include <vector>

#include <systemc>
#include <tlm>
#include <tlm_utils/simple_initiator_socket.h>
#include <tlm_utils/tlm_quantumkeeper.h>

#include "machine/machine_params.hpp"
#include "machine/ring_link.hpp"
#include "voxel_processor/voxel_processor.hpp"

namespace div2a::machine {

class Div2aMachine;

// What one image processor did in a frame (its three parts write into it).
struct ImageProcessorStats {
  std::uint64_t rays_started = 0, segments = 0, records = 0, messages_sent = 0, messages_forwarded = 0;
  std::uint64_t messages_received = 0;
  std::uint64_t inbox_peak = 0;  // ray messages waiting in the ray tracing processor's memory
  sc_core::sc_time dsp_polling = sc_core::SC_ZERO_TIME;  // of dsp_busy: polls of an empty FIFO
  std::uint64_t finals = 0, searches = 0, traces = 0;
  sc_core::sc_time dsp_busy = sc_core::SC_ZERO_TIME;
};

// The ray tracing processor (2.3): the TMS320C40's software as a SystemC process. It initiates
// rays, previews with search, shades with trace1, composites, and sends ray messages and final
// values; it reaches its voxel processor only through the ports P0 and P1.
class RayTracingProcessor : public sc_core::sc_module {
 public:
  SC_HAS_PROCESS(RayTracingProcessor);
  RayTracingProcessor(sc_core::sc_module_name name, int index, const MachineParams& params, Div2aMachine& machine,
                      ImageProcessorStats& stats);
  tlm_utils::simple_initiator_socket<RayTracingProcessor> iSocketP0, iSocketP1;
  // A ray message for this processor, delivered by its I/O processor into the DSP's memory.
  void deliver(const RayMessage& m) {
    inbox_.push_back(m);
    stats_.inbox_peak = std::max<std::uint64_t>(stats_.inbox_peak, inbox_.size());
    inbox_event_.notify(sc_core::SC_ZERO_TIME);
  }
  std::function<void()> on_start;  // called at the thread's start (the voxel processor's clock alignment)
  // The voxel processor behind P0/P1, used only to charge polls of an empty result FIFO without
  // their port accesses (a simulation shortcut with the same timing; off: every poll a TLM read).
  void enable_fast_polls(vp::VoxelProcessor* vp, bool on) {
    voxel_processor_ = vp;
    fast_polls_ = on;
  }
  static constexpr std::uint64_t kPollLookahead = 1u << 16;  // cycles; a record comes far sooner
  // What the DSP waits for now (for the progress watchdog's diagnosis), and since when.
  enum class Waiting { Nothing, Record, Messages };
  Waiting waiting() const { return waiting_; }
  sc_core::sc_time waiting_since() const { return waiting_since_; }
  std::size_t inbox_size() const { return inbox_.size(); }

 private:
  void run();
  void segment(RayMessage m);
  void segment_work(RayMessage m);
  double local_ns() const;  // the DSP's own time (simulated time plus its quantum keeper's offset)
  void forward_or_finish(RayMessage m, const FixedPoint3& next);
  void send(RayMessage m);
  // DSP-side port accesses (paper 3.1 register map).
  std::uint32_t access(bool write, std::uint32_t address, std::uint32_t data);
  void issue(Opcode op, const FixedPoint3& p, const FixedPoint3& d, std::uint32_t data = 0);
  ResultRecord wait_record(bool flags_only = false);
  void work(int cycles);

  int index_;
  MachineParams params_;
  Div2aMachine& machine_;
  ImageProcessorStats& stats_;
  tlm_utils::tlm_quantumkeeper qk_;
  sc_core::sc_time port_access_time_;  // one register access of the DSP (computed once)
  tlm::tlm_generic_payload payload_;   // reused by every port access
  std::deque<RayMessage> inbox_;       // ray messages for this processor
  sc_core::sc_event inbox_event_;
  Waiting waiting_ = Waiting::Nothing;
  vp::VoxelProcessor* voxel_processor_ = nullptr;
  bool fast_polls_ = true;
  sc_core::sc_time waiting_since_ = sc_core::SC_ZERO_TIME;
};

// The I/O processor (2.3): ring communication. One process per incoming direction, so that a
// forward waiting for room in one direction does not hold up the other (both directions at once).
class IOProcessor : public sc_core::sc_module {
 public:
  SC_HAS_PROCESS(IOProcessor);
  IOProcessor(sc_core::sc_module_name name, int index, Div2aMachine& machine, RayTracingProcessor& rtp,
              ImageProcessorStats& stats);
  // A message for this ring stop arrives after `delay`.
  void arrive(const RayMessage& m, const sc_core::sc_time& delay) {
    const std::size_t d = static_cast<std::size_t>(m.arrived_direction);
    pending_[d].emplace(sc_core::sc_time_stamp() + delay, m);
    arrival_event_[d].notify(delay);
  }

 private:
  void run(int direction);
  void from_left() { run(0); }   // messages travelling towards higher numbers
  void from_right() { run(1); }
  int index_;
  Div2aMachine& machine_;
  RayTracingProcessor& rtp_;
  ImageProcessorStats& stats_;
  std::array<std::multimap<sc_core::sc_time, RayMessage>, 2> pending_;  // on their way here
  std::array<sc_core::sc_event_queue, 2> arrival_event_;
};

// An image processor (figure 2.3): ray tracing processor, I/O processor and voxel processor.
class ImageProcessor : public sc_core::sc_module {
 public:
  using Stats = ImageProcessorStats;
  ImageProcessor(sc_core::sc_module_name name, int index, const MachineParams& params, Div2aMachine& machine);
  ImageProcessor(const ImageProcessor&) = delete;
  ImageProcessor& operator=(const ImageProcessor&) = delete;

  vp::VoxelProcessor voxel_processor;
  void arrive(const RayMessage& m, const sc_core::sc_time& delay) { io_processor_.arrive(m, delay); }
  const Stats& stats() const { return stats_; }
  const RayTracingProcessor& ray_tracing_processor() const { return ray_tracing_processor_; }
  void set_fast_polls(bool on) { ray_tracing_processor_.enable_fast_polls(&voxel_processor, on); }

 private:
  Stats stats_;
  RayTracingProcessor ray_tracing_processor_;
  IOProcessor io_processor_;
};

}  // namespace div2a::machine
