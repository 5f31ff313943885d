// The DIV2A machine (paper figure 2.2): p image processors in a ring of bidirectional links, the
// central bus, and the central processor whose frame buffer unit assembles the image. The units
// talk only through TLM-2.0 sockets, bound here at elaboration (netlist() lists them):
//   ray tracing processor -> voxel processor P0/P1 (inside each image processor)
//   ray tracing processor <-> I/O processor -> ring link direction -> next I/O processor
//   ray tracing processors, central processor -> central bus -> frame buffer unit
//   central bus -> each image processor (the volume's broadcast)
// docs/machine.md describes the transaction model.
#pragma once

#include <cstdint>
#include <functional>
#include <memory>
#include <string>
#include <utility>
#include <vector>

#include <systemc>

#include "common/image.hpp"
#include "common/volume.hpp"
#include "machine/central_bus/central_bus.hpp"
#include "machine/central_processor/central_processor.hpp"
#include "machine/checks.hpp"
#include "machine/image_processor/image_processor.hpp"
#include "machine/machine_params.hpp"
#include "machine/netlist.hpp"
#include "machine/ray_message.hpp"
#include "machine/ring_link/ring_link.hpp"

namespace div2a::machine {

class Watchdog;

struct FrameStats {
  std::uint64_t pixels = 0, rays_started = 0, rays_finished = 0, background = 0;
  std::uint64_t messages = 0, messages_received = 0, hops = 0, pixels_written_twice = 0;
  // The frame's length: the last final value's arrival in the frame buffer; for a frame that did
  // not complete (a check stopped it, or nothing was left to happen), the simulated time it ran.
  sc_core::sc_time frame_time = sc_core::SC_ZERO_TIME;
  bool complete = false;               // every pixel done and no check stopped it
  bool stopped_by_check = false;       // a check (its diagnosis says which) stopped it
  bool out_of_time = false;            // a DSP's clock passed half of SystemC's time range (ray_tracing_processor.hpp)
  std::uint64_t load_cycles = 0;       // store cycles of each voxel processor
  std::uint64_t broadcast_bursts = 0;  // the volume's rows on the central bus
  sc_core::sc_time broadcast_time = sc_core::SC_ZERO_TIME;  // the volume on the central bus
  sc_core::sc_time load_time = sc_core::SC_ZERO_TIME;       // the slower of the bus and the stores
  std::vector<vp::VoxelProcessorStats> vp;                  // per processor, over the frame (docs/statistics.md)
  // Segment hand-overs by the directed ring distance ddist (paper 2.4, Table 2.1) from the
  // processor that finished a segment to the owner of the next one: index ddist + p/2. ddist 0
  // (the next subcube is the processor's own) stays in the DSP's memory, off the ring.
  std::vector<std::uint64_t> handovers_by_ddist;
  std::uint64_t local_handovers = 0;
  // What the checks found (lockstep, conservation, routing, the progress watchdog); empty when all is well.
  std::vector<std::string> diagnoses;
  std::vector<std::string> faults_injected;  // what the scenario injected, for the report
};

class Div2aMachine : public sc_core::sc_module {
 public:
  // Elaborates the machine for `volume`, which must outlive the loading (load() or render_frame()).
  Div2aMachine(sc_core::sc_module_name name, const MachineParams& params, const Volume& volume);
  ~Div2aMachine() override;

  // Loading (2.3): ends elaboration and broadcasts the volume over the central bus to every
  // image processor (before the frame's time 0). render_frame() does it first if not done.
  void load();
  // Asked during the loading's broadcast (RunOptions::stop): true ends it early, and
  // load_stopped() says so; such a machine is only for throwing away.
  void set_load_stop(std::function<bool()> stop) { load_stop_ = std::move(stop); }
  bool load_stopped() const { return load_stopped_; }
  const std::function<bool()>& load_stop() const { return load_stop_; }
  // Runs one frame to its end (sc_start until no events are left) and returns the image.
  Image render_frame();
  // A frame sequence (sequence.frames): after render_frame(), the next frame of `view` (the same
  // pixels) on the loaded machine; stats() are then this frame's, its time from its own start.
  // Refused after a frame a check stopped, and with a fault injected (it would be injected again).
  Image render_next_frame(const render::ViewParams& view);
  int frames_rendered() const { return frames_; }
  const FrameStats& stats() const { return stats_; }
  const ImageProcessor& image_processor(int i) const { return *ips_[static_cast<std::size_t>(i)]; }
  ImageProcessor& image_processor(int i) { return *ips_[static_cast<std::size_t>(i)]; }  // a reused loading's banks
  const RingLink& link(int i) const { return *links_[static_cast<std::size_t>(i)]; }
  const CentralBus& bus() const { return bus_; }
  const CentralProcessor& central_processor() const { return central_processor_; }
  const Geometry& geometry() const { return geometry_; }
  const MachineParams& params() const { return params_; }
  // Every socket binding made at elaboration: initiator socket -> target socket, by full name.
  const Netlist& netlist() const { return netlist_; }
  // For the equivalence test of the voxel processors' idle skipping.
  void set_idle_skip(bool on) {
    for (auto& ip : ips_) ip->voxel_processor.set_idle_skip(on);
  }
  // For the equivalence test of charging a DSP's empty polls at once (on by default).
  void set_fast_polls(bool on) {
    for (auto& ip : ips_) ip->set_fast_polls(on);
  }

  // Transaction trace of the frame (nullptr: off). Set before render_frame().
  void set_event_trace(TraceRecorder* t);
  TraceRecorder* event_trace() const { return events_; }
  // VCD waveforms of the chosen voxel processors (empty: all) over `cycles` cycles from cycle
  // `from_cycle` of the frame, into PREFIX<i>.vcd; finish_waveforms() closes them and returns the
  // bytes of each. Set before render_frame() (they start with the frame, after loading).
  void enable_waveforms(const std::string& prefix, const std::vector<int>& processors, std::uint64_t from_cycle,
                        std::uint64_t cycles);
  std::vector<std::pair<std::string, std::uint64_t>> finish_waveforms();
  // Called now and then during render_frame() with the pixels done (finished or background) and
  // the pixels in all (for a progress bar; at most every 1024 pixels).
  void set_progress(std::function<void(std::uint64_t, std::uint64_t)> f) { progress_ = std::move(f); }

 private:
  void start_frame();  // what is armed at the frame's start: faults, waveforms, statistics
  void finish_frame();
  void check_conservation(bool stopped_in_flight);
  void progress();
  std::uint64_t done() const;

  MachineParams params_;
  Geometry geometry_;
  const Volume& volume_;
  Checks checks_;
  Netlist netlist_;
  sc_core::sc_event frame_start_, frame_done_;
  std::vector<std::unique_ptr<ImageProcessor>> ips_;
  std::vector<std::unique_ptr<RingLink>> links_;  // link i joins P_i and P_(i+1)
  CentralBus bus_;
  CentralProcessor central_processor_;
  std::unique_ptr<Watchdog> watchdog_;
  FrameStats stats_;
  TraceRecorder* events_ = nullptr;
  struct WaveformRequest {
    std::string prefix;
    std::vector<int> processors;
    std::uint64_t from_cycle = 0, cycles = 0;
  };
  std::vector<WaveformRequest> waveform_requests_;
  std::vector<std::pair<int, std::string>> waveforms_;
  std::vector<std::uint64_t> frame_start_cycle_;  // per voxel processor: its cycle at the frame's start
  bool loaded_ = false, rendered_ = false;
  std::function<bool()> load_stop_;
  bool load_stopped_ = false;
  int frames_ = 0;
  sc_core::sc_time frame_origin_ = sc_core::SC_ZERO_TIME;  // the simulated time the frame started
  std::size_t frame_first_diagnosis_ = 0;                  // checks_.diagnoses from here on are this frame's
  std::function<void(std::uint64_t, std::uint64_t)> progress_;
  std::uint64_t progress_next_ = 0;
};

}  // namespace div2a::machine
