// The DIV2A machine (paper figure 2.2): p image processors in a ring of bidirectional links,
// the central bus, and the central processor whose frame buffer unit assembles the image.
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
#include "machine/image_processor.hpp"
#include "machine/machine_params.hpp"
#include "machine/ring_link.hpp"

namespace div2a::machine {

struct FrameStats {
  std::uint64_t pixels = 0, rays_started = 0, rays_finished = 0, background = 0;
  std::uint64_t messages = 0, messages_received = 0, hops = 0, pixels_written_twice = 0;
  sc_core::sc_time frame_time = sc_core::SC_ZERO_TIME;  // last final value in the frame buffer
  std::uint64_t load_cycles = 0;                        // store cycles of each voxel processor
  sc_core::sc_time broadcast_time = sc_core::SC_ZERO_TIME;  // the volume on the central bus
  sc_core::sc_time load_time = sc_core::SC_ZERO_TIME;       // the slower of the bus and the stores
  std::vector<vp::VoxelProcessorStats> vp;              // per processor, over the frame (docs/statistics.md)
  // Segment hand-overs by the directed ring distance ddist (paper 2.4, Table 2.1) from the
  // processor that finished a segment to the owner of the next one: index ddist + p/2. ddist 0
  // (the next subcube is the processor's own) stays in the DSP's memory, off the ring.
  std::vector<std::uint64_t> handovers_by_ddist;
  std::uint64_t local_handovers = 0;
  // What the checks found (lockstep, conservation, the progress watchdog); empty when all is well.
  std::vector<std::string> diagnoses;
  std::vector<std::string> faults_injected;  // what the scenario injected, for the report
};

// The central processor (2.3): its frame buffer unit assembles the final values of the rays,
// which arrive over the central bus, into the image.
class CentralProcessor : public sc_core::sc_module {
 public:
  CentralProcessor(sc_core::sc_module_name name, int width, int height)
      : sc_core::sc_module(name), frame_(width, height), written_(static_cast<std::size_t>(width) * height, 0) {}
  // A final value that arrived at `when`; a pixel written twice is counted, not hidden.
  void frame_buffer_write(const RayMessage& m, const sc_core::sc_time& when) {
    if (when > last_write_) last_write_ = when;
    if (written_[m.pixel]++) ++written_twice_;
    float* px = frame_.pixel(static_cast<int>(m.pixel % static_cast<std::uint32_t>(frame_.width)),
                             static_cast<int>(m.pixel / static_cast<std::uint32_t>(frame_.width)));
    px[0] = m.state.r;
    px[1] = m.state.g;
    px[2] = m.state.b;
    px[3] = m.state.a;
    ++finals_;
  }
  const Image& frame() const { return frame_; }
  std::uint64_t pixels() const { return written_.size(); }
  std::uint64_t finals() const { return finals_; }
  std::uint64_t written_twice() const { return written_twice_; }
  std::uint32_t writes(std::size_t pixel) const { return written_[pixel]; }
  sc_core::sc_time last_write() const { return last_write_; }

 private:
  Image frame_;
  std::vector<std::uint8_t> written_;
  std::uint64_t finals_ = 0, written_twice_ = 0;
  sc_core::sc_time last_write_ = sc_core::SC_ZERO_TIME;
};

class Div2aMachine : public sc_core::sc_module {
 public:
  SC_HAS_PROCESS(Div2aMachine);
  Div2aMachine(sc_core::sc_module_name name, const MachineParams& params, const Volume& volume);

  // Runs one frame to its end (sc_start until no events are left) and returns the image.
  Image render_frame();
  const FrameStats& stats() const { return stats_; }
  const ImageProcessor& image_processor(int i) const { return *ips_[static_cast<std::size_t>(i)]; }
  const RingLink& link(int i) const { return links_[static_cast<std::size_t>(i)]; }
  const CentralBus& bus() const { return bus_; }
  const Geometry& geometry() const { return geometry_; }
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
  // bytes of each. Set before render_frame().
  void enable_waveforms(const std::string& prefix, const std::vector<int>& processors, std::uint64_t from_cycle,
                        std::uint64_t cycles);
  std::vector<std::pair<std::string, std::uint64_t>> finish_waveforms();
  // Called now and then during render_frame() with the pixels done (finished or background) and
  // the pixels in all (for a progress bar; at most every 1024 pixels).
  void set_progress(std::function<void(std::uint64_t, std::uint64_t)> f) { progress_ = std::move(f); }

  // Used by the image processors.
  void handover(int from, int to);                   // a segment's end: count its ddist
  void route(int from, RayMessage m);                 // hand a message to the ring at `from`
  void final_value(int from, const RayMessage& m);   // over the central bus to the frame buffer
  void release_link(const RayMessage& m);            // the message left the receiver's buffer
  void ray_started(std::uint32_t pixel) {
    ++stats_.rays_started;
    ++started_[pixel];
  }
  void count_background() {
    ++stats_.background;
    report_progress();
  }

 private:
  MachineParams params_;
  Geometry geometry_;
  std::vector<std::unique_ptr<ImageProcessor>> ips_;
  std::vector<RingLink> links_;  // link i joins P_i and P_(i+1)
  CentralBus bus_;
  CentralProcessor central_processor_;
  FrameStats stats_;
  TraceRecorder* events_ = nullptr;
  std::vector<std::pair<int, std::string>> waveforms_;
  std::vector<std::uint8_t> started_;  // per pixel: rays started for it
  std::vector<std::uint64_t> frame_start_cycle_;  // per voxel processor: its cycle at the frame's start
  std::uint64_t faulted_messages_ = 0;
  void watchdog();
  std::uint64_t progress_count() const;
  void diagnose_stall(const sc_core::sc_time& quiet);
  void check_conservation();
  std::function<void(std::uint64_t, std::uint64_t)> progress_;
  std::uint64_t progress_next_ = 0;
  void report_progress() {
    const std::uint64_t done = central_processor_.finals() + stats_.background;
    if (progress_ && done >= progress_next_) {
      progress_next_ = done + 1024;
      progress_(done, stats_.pixels);
    }
  }
};

}  // namespace div2a::machine
