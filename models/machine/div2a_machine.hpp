// The DIV2A machine (paper figure 2.2): p image processors in a ring of bidirectional links,
// the central bus, and the central processor whose frame buffer unit assembles the image.
#pragma once

#include <cstdint>
#include <memory>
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
  std::vector<std::uint64_t> vp_busy_cycles;            // per processor: cycles stage 1 was busy in the frame
  std::vector<std::uint64_t> vp_hold_cycles;            // per processor: cycles held by a full result FIFO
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
  sc_core::sc_time last_write() const { return last_write_; }

 private:
  Image frame_;
  std::vector<std::uint8_t> written_;
  std::uint64_t finals_ = 0, written_twice_ = 0;
  sc_core::sc_time last_write_ = sc_core::SC_ZERO_TIME;
};

class Div2aMachine : public sc_core::sc_module {
 public:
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

  // Used by the image processors.
  void route(int from, RayMessage m);                 // hand a message to the ring at `from`
  void final_value(int from, const RayMessage& m);   // over the central bus to the frame buffer
  void release_link(const RayMessage& m);            // the message left the receiver's buffer
  void ray_started() { ++stats_.rays_started; }
  void count_background() { ++stats_.background; }

 private:
  MachineParams params_;
  Geometry geometry_;
  std::vector<std::unique_ptr<ImageProcessor>> ips_;
  std::vector<RingLink> links_;  // link i joins P_i and P_(i+1)
  CentralBus bus_;
  CentralProcessor central_processor_;
  FrameStats stats_;
};

}  // namespace div2a::machine
