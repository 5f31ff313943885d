// An image processor (paper figure 2.3): the ray tracing processor (the C40's software as a
// SystemC process), the I/O processor (ring routing) and the voxel processor, which the ray
// tracing processor drives only through its ports P0 and P1.
#pragma once

#include <cstdint>
#include <array>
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

class ImageProcessor : public sc_core::sc_module {
 public:
  SC_HAS_PROCESS(ImageProcessor);
  ImageProcessor(sc_core::sc_module_name name, int index, const MachineParams& params, Div2aMachine& machine);

  tlm_utils::simple_initiator_socket<ImageProcessor> iSocketP0, iSocketP1;
  vp::VoxelProcessor voxel_processor;

  // The I/O processor: a message for this ring stop arrives at `when`.
  // Each ring direction has its own receiving side, so that a forward waiting for room in one
  // direction does not hold up the other (2.3: both directions at once).
  void arrive(const RayMessage& m, const sc_core::sc_time& delay) {
    const std::size_t d = static_cast<std::size_t>(m.arrived_direction);
    pending_[d].emplace(sc_core::sc_time_stamp() + delay, m);
    arrival_event_[d].notify(delay);
  }

  struct Stats {
    std::uint64_t rays_started = 0, segments = 0, records = 0, messages_sent = 0, messages_forwarded = 0;
    std::uint64_t messages_received = 0;
    std::uint64_t inbox_peak = 0;  // ray messages waiting in the ray tracing processor's memory
    sc_core::sc_time dsp_polling = sc_core::SC_ZERO_TIME;  // of dsp_busy: polls of an empty FIFO
    std::uint64_t finals = 0, searches = 0, traces = 0;
    sc_core::sc_time dsp_busy = sc_core::SC_ZERO_TIME;
  };
  const Stats& stats() const { return stats_; }
  ImageProcessor(const ImageProcessor&) = delete;
  ImageProcessor& operator=(const ImageProcessor&) = delete;

 private:
  void rtp_main();
  void iop_main(int direction);
  void iop_from_left() { iop_main(0); }   // messages travelling towards higher numbers
  void iop_from_right() { iop_main(1); }
  void segment(RayMessage m);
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
  tlm_utils::tlm_quantumkeeper qk_;
  sc_core::sc_time port_access_time_;  // one register access of the DSP (computed once)
  std::array<std::multimap<sc_core::sc_time, RayMessage>, 2> pending_;  // on their way to this IOP
  std::array<sc_core::sc_event_queue, 2> arrival_event_;
  std::deque<RayMessage> inbox_;                        // ray messages for this RTP
  sc_core::sc_event inbox_event_;
  Stats stats_;
};

}  // namespace div2a::machine
