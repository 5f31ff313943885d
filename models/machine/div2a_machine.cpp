#include "machine/div2a_machine.hpp"

#include <algorithm>
#include <string>


namespace div2a::machine {

namespace {
int ring_distance(int i, int j, int p) {  // ddist of paper 2.4
  const int d = j - i;
  if (2 * (d < 0 ? -d : d) <= p) return d;
  return d < 0 ? d + p : d - p;
}
}  // namespace

Div2aMachine::Div2aMachine(sc_core::sc_module_name name, const MachineParams& params, const Volume& volume)
    : sc_core::sc_module(name),
      params_(params),
      geometry_(make_geometry(params.memory)),
      bus_("central_bus", params.bus, make_geometry(params.memory).p,
           [this](const RayMessage& m, const sc_core::sc_time& when) {
             central_processor_.frame_buffer_write(m, when);
             report_progress();
           }),
      central_processor_("central_processor", params.render.view.width, params.render.view.height) {
  if (params.link.buffer_messages < 1 || params.link.buffer_messages > 1 << 20)
    throw ConfigError("link.buffer_messages", "must be from 1 to 1048576 (got " + std::to_string(params.link.buffer_messages) + ")");
  if (!(params.link.bytes_per_second > 0) || !(params.link.latency_ns >= 0))
    throw ConfigError("link.bytes_per_second", "must be above 0, and the latency at least 0");
  if (params.bus.width_bytes < 1 || params.bus.width_bytes > 64 || !(params.bus.clock_mhz > 0))
    throw ConfigError("bus.width_bytes", "must be from 1 to 64 bytes, with a clock above 0 MHz");
  if (!(params.dsp.cycle_ns > 0))
    throw ConfigError("dsp.cycle_ns", "must be above 0");
  if (volume.clen != params.memory.clen)
    throw ConfigError("clen", "must equal the volume's edge " + std::to_string(volume.clen) + " (got " +
                                  std::to_string(params.memory.clen) + ")");
  for (int i = 0; i < geometry_.p; ++i)
    ips_.push_back(std::make_unique<ImageProcessor>(("image_processor" + std::to_string(i)).c_str(), i, params, *this));
  links_.assign(static_cast<std::size_t>(geometry_.p), RingLink(params.link));
  // Loading (2.3): the central processor broadcasts the volume on the bus and every voxel
  // processor stores what it needs, one store instruction per voxel, before the frame.
  for (auto& ip : ips_) stats_.load_cycles = ip->voxel_processor.store_volume(volume);
  // The broadcast: one voxel (12-bit value and 8-bit segment, in scan order) per bus word beat of
  // 4 bytes; the voxel processors store at one voxel per cycle meanwhile, so the slower sets the
  // loading time (docs/machine.md).
  const double words = static_cast<double>(volume.value.size()) * ((kValueBits + kSegmentBits + 31) / 32) * 4.0 /
                       params.bus.width_bytes;
  stats_.broadcast_time = sc_core::sc_time(words / params.bus.clock_mhz, sc_core::SC_US);
  const sc_core::sc_time stores(static_cast<double>(stats_.load_cycles) * params.vp_clock_period_ns, sc_core::SC_NS);
  stats_.load_time = stats_.broadcast_time > stores ? stats_.broadcast_time : stores;
  stats_.pixels = central_processor_.pixels();
  stats_.handovers_by_ddist.assign(static_cast<std::size_t>(geometry_.p) + 1, 0);
}

void Div2aMachine::set_event_trace(TraceRecorder* t) {
  events_ = t;
  for (auto& ip : ips_) ip->voxel_processor.set_event_trace(t);
  bus_.set_event_trace(t);
}

void Div2aMachine::enable_waveforms(const std::string& prefix, const std::vector<int>& processors,
                                    std::uint64_t from_cycle, std::uint64_t cycles) {
  for (int i = 0; i < geometry_.p; ++i) {
    if (!processors.empty() && std::find(processors.begin(), processors.end(), i) == processors.end()) continue;
    vp::VoxelProcessor& v = ips_[static_cast<std::size_t>(i)]->voxel_processor;
    const std::string path = prefix + std::to_string(i) + ".vcd";
    // The frame starts at the cycle the voxel processor reached by loading (its clock origin).
    v.enable_tracing(path, v.cycle() + from_cycle, v.cycle() + from_cycle + cycles - 1);
    waveforms_.emplace_back(i, path);
  }
}

std::vector<std::pair<std::string, std::uint64_t>> Div2aMachine::finish_waveforms() {
  std::vector<std::pair<std::string, std::uint64_t>> out;
  for (const auto& w : waveforms_)
    out.emplace_back(w.second, ips_[static_cast<std::size_t>(w.first)]->voxel_processor.finish_tracing());
  waveforms_.clear();
  return out;
}

void Div2aMachine::handover(int from, int to) {
  const int d = ring_distance(from, to, geometry_.p);
  ++stats_.handovers_by_ddist[static_cast<std::size_t>(d + geometry_.p / 2)];
  if (d == 0) ++stats_.local_handovers;
}

void Div2aMachine::route(int from, RayMessage m) {
  const int p = geometry_.p;
  const int d = ring_distance(from, m.destination, p);
  const int dir = d > 0 ? 0 : 1;
  const int next = dir == 0 ? (from + 1) % p : (from + p - 1) % p;
  const int link = dir == 0 ? from : next;  // link i joins P_i and P_(i+1)
  RingLink& l = links_[static_cast<std::size_t>(link)];
  l.acquire(dir);  // room at the next I/O processor (may wait)
  const sc_core::sc_time now = sc_core::sc_time_stamp();
  sc_core::sc_time started;
  const sc_core::sc_time arrival = l.send(dir, kRayMessageBytes, now, &started);
  if (events_) {
    const sc_core::sc_time crossing(kRayMessageBytes / params_.link.bytes_per_second, sc_core::SC_SEC);
    events_->complete(from, dir == 0 ? TraceRecorder::kLinkUp : TraceRecorder::kLinkDown, "ray message",
                      started.to_seconds() * 1e9, crossing.to_seconds() * 1e9, "pixel", m.pixel, "destination",
                      static_cast<std::uint64_t>(m.destination));
  }
  ++m.hops;
  ++stats_.hops;
  m.arrived_on_link = link;
  m.arrived_direction = dir;
  ips_[static_cast<std::size_t>(next)]->arrive(m, arrival - now);
}

void Div2aMachine::release_link(const RayMessage& m) {
  if (m.arrived_on_link >= 0) links_[static_cast<std::size_t>(m.arrived_on_link)].release(m.arrived_direction);
}

void Div2aMachine::final_value(int from, const RayMessage& m) { bus_.request(from, m); }

Image Div2aMachine::render_frame() {
  std::vector<std::uint64_t> busy0, hold0;
  for (const auto& ip : ips_) {
    busy0.push_back(ip->voxel_processor.issue_cycles());
    hold0.push_back(ip->voxel_processor.hold_cycles());
    ip->voxel_processor.reset_statistics();
  }
  progress_next_ = 0;
  sc_core::sc_start();
  // Each voxel processor's clock runs to the frame's end, so that its statistics cover the frame.
  stats_.vp.clear();
  for (auto& ip : ips_) {
    ip->voxel_processor.finish_at(central_processor_.last_write());
    stats_.vp.push_back(ip->voxel_processor.statistics());
  }
  stats_.vp_busy_cycles.clear();
  stats_.vp_hold_cycles.clear();
  for (std::size_t i = 0; i < ips_.size(); ++i) {
    stats_.vp_busy_cycles.push_back(ips_[i]->voxel_processor.issue_cycles() - busy0[i]);
    stats_.vp_hold_cycles.push_back(ips_[i]->voxel_processor.hold_cycles() - hold0[i]);
  }
  stats_.messages = 0;
  stats_.messages_received = 0;
  for (const auto& ip : ips_) {
    stats_.messages += ip->stats().messages_sent;
    stats_.messages_received += ip->stats().messages_received;
  }
  stats_.rays_finished = central_processor_.finals();
  stats_.pixels_written_twice = central_processor_.written_twice();
  stats_.frame_time = central_processor_.last_write();
  return central_processor_.frame();
}

}  // namespace div2a::machine
