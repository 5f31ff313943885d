#include "machine/div2a_machine.hpp"

#include <algorithm>
#include <cstdio>
#include <string>


namespace div2a::machine {

namespace {
std::string num(double v) {  // a number as a person writes it
  char b[32];
  std::snprintf(b, sizeof b, "%.6g", v);
  return b;
}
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
  started_.assign(static_cast<std::size_t>(stats_.pixels), 0);

  // Checks and faults (docs/faults.md).
  const FaultParams& f = params.faults;
  for (auto& ip : ips_) {
    ip->voxel_processor.set_lockstep_check(params.checks.lockstep);
    ip->voxel_processor.set_stop_on_mismatch(true);
  }
  auto processor = [&](int i, const char* key) -> vp::VoxelProcessor& {
    if (i < 0 || i >= geometry_.p)
      throw ConfigError(key, "must be from 0 to p-1 = " + std::to_string(geometry_.p - 1) + " (got " + std::to_string(i) + ")");
    return ips_[static_cast<std::size_t>(i)]->voxel_processor;
  };
  if (f.sram_bit_flip.on) {
    const auto& b = f.sram_bit_flip;
    int bank = 0;
    std::uint32_t address = 0;
    const Voxel3 v{b.voxel[0], b.voxel[1], b.voxel[2]};
    if (v.x < 0 || v.y < 0 || v.z < 0 || v.x >= geometry_.clen || v.y >= geometry_.clen || v.z >= geometry_.clen ||
        !processor(b.processor, "faults.sram_bit_flip.processor").inject_sram_bit_flip(v, b.bit, bank, address))
      throw ConfigError("faults.sram_bit_flip.voxel", "must be a voxel that processor " + std::to_string(b.processor) +
                                                          " stores (inside the volume, in or next to its subcubes)");
    stats_.faults_injected.push_back("bit " + std::to_string(b.bit) + " of processor " + std::to_string(b.processor) +
                                     "'s bank " + std::to_string(bank) + ", address " + std::to_string(address) +
                                     " (voxel " + std::to_string(v.x) + "," + std::to_string(v.y) + "," +
                                     std::to_string(v.z) + ") flipped after loading");
  }
  if (f.controller_upset.on) {
    const auto& u = f.controller_upset;
    vp::VoxelProcessor& v = processor(u.processor, "faults.controller_upset.processor");
    v.inject_controller_upset(u.chip, v.cycle() + u.cycle, u.bit);
    stats_.faults_injected.push_back(std::string("upset of the ") + (u.chip == 0 ? "AG" : u.chip == 1 ? "VI" : "SI") +
                                     " controller copy of processor " + std::to_string(u.processor) + " at frame cycle " +
                                     std::to_string(u.cycle));
  }
  if (f.stuck_result_fifo.on) {
    const auto& s = f.stuck_result_fifo;
    vp::VoxelProcessor& v = processor(s.processor, "faults.stuck_result_fifo.processor");
    v.inject_stuck_result_fifo(v.cycle() + static_cast<std::uint64_t>(s.at_ns / params.vp_clock_period_ns));
    stats_.faults_injected.push_back("processor " + std::to_string(s.processor) + "'s result FIFO stops accepting at " +
                                     num(s.at_ns / 1e3) + " us");
  }
  auto check_link = [&](int link, const std::string& key) {
    if (link < 0 || link >= geometry_.p || geometry_.p < 2)
      throw ConfigError(key, "must be from 0 to p-1 = " + std::to_string(geometry_.p - 1) + " with p at least 2");
  };
  const std::pair<const char*, const FaultParams::Message*> messages[] = {{"drop", &f.drop_message},
                                                                          {"duplicate", &f.duplicate_message}};
  for (const auto& [what, m] : messages) {
    if (!m->on) continue;
    check_link(m->link, std::string("faults.") + what + "_message.link");
    stats_.faults_injected.push_back(std::string(what) + " ray message " + std::to_string(m->message) + " on link " +
                                     std::to_string(m->link) + (m->direction == 0 ? " up" : " down"));
  }
  if (f.stuck_link.on) {
    check_link(f.stuck_link.link, "faults.stuck_link.link");
    stats_.faults_injected.push_back("link " + std::to_string(f.stuck_link.link) + (f.stuck_link.direction == 0 ? " up" : " down") +
                                     " stops at " + num(f.stuck_link.at_ns / 1e3) + " us");
  }
  SC_THREAD(watchdog);
  // A check that stops the simulation says why itself: SystemC's own note would only add noise.
  sc_core::sc_report_handler::set_actions("/OSCI/SystemC", sc_core::SC_INFO, sc_core::SC_DO_NOTHING);
}

std::uint64_t Div2aMachine::progress_count() const {
  std::uint64_t n = central_processor_.finals() + bus_.transfers() + stats_.background;
  for (const auto& ip : ips_) {
    const ImageProcessorStats& s = ip->stats();
    n += s.records + s.segments + s.messages_sent + s.messages_forwarded + s.messages_received + s.rays_started;
    n += (s.dsp_busy - s.dsp_polling).value();  // the DSPs' work (polling an empty FIFO is not progress)
  }
  return n;
}

// The progress watchdog: while rays are out, something must happen within every period (a DSP
// works, a record is read, a message moves, a final value arrives); if
// nothing does, the machine is stuck (a fault, or a deadlock of bounded buffers): say what waits
// on what, and stop, instead of hanging.
void Div2aMachine::watchdog() {
  if (!(params_.checks.watchdog_us > 0)) return;
  const sc_core::sc_time period(params_.checks.watchdog_us, sc_core::SC_US);
  std::uint64_t last = progress_count();
  for (;;) {
    sc_core::wait(period);
    if (central_processor_.finals() + stats_.background >= stats_.pixels) return;
    const std::uint64_t now = progress_count();
    if (now != last) {
      last = now;
      continue;
    }
    diagnose_stall(period);
    sc_core::sc_stop();
    return;
  }
}

void Div2aMachine::diagnose_stall(const sc_core::sc_time& quiet) {
  const double t_us = sc_core::sc_time_stamp().to_seconds() * 1e6;
  const std::uint64_t out = stats_.rays_started - std::min(stats_.rays_started, central_processor_.finals());
  std::vector<std::string>& d = stats_.diagnoses;
  d.push_back("watchdog: no progress for " + num(quiet.to_seconds() * 1e6) + " us of simulated time at " +
              num(t_us) + " us, " + std::to_string(out) + " rays outstanding");
  bool in_flight = false;
  for (int i = 0; i < geometry_.p; ++i) {
    const RayTracingProcessor& r = ips_[static_cast<std::size_t>(i)]->ray_tracing_processor();
    const vp::VoxelProcessor& v = ips_[static_cast<std::size_t>(i)]->voxel_processor;
    if (r.waiting() == RayTracingProcessor::Waiting::Record) {
      in_flight = true;
      d.push_back("  P" + std::to_string(i) + "'s ray tracing processor has waited " +
                  num((sc_core::sc_time_stamp() - r.waiting_since()).to_seconds() * 1e6) +
                  " us for a result from its voxel processor (result FIFO " + std::to_string(v.result_count()) + " of " +
                  std::to_string(v.params().result_fifo_depth) + ", " + std::to_string(v.instruction_count()) +
                  " instructions waiting" + (v.result_fifo_stuck() ? ", and the result FIFO accepts no record: its pipeline is held" : "") + ")");
    }
  }
  int full_up = 0, full_down = 0;
  for (int i = 0; i < geometry_.p && geometry_.p > 1; ++i)
    for (int dir = 0; dir < 2; ++dir) {
      const RingLink::Direction& l = links_[static_cast<std::size_t>(i)].direction(dir);
      const int from = dir == 0 ? i : (i + 1) % geometry_.p, to = dir == 0 ? (i + 1) % geometry_.p : i;
      const std::string name = "link " + std::to_string(i) + (dir == 0 ? " up" : " down") + " (P" + std::to_string(from) +
                               " -> P" + std::to_string(to) + ")";
      if (l.lost) {
        in_flight = true;
        d.push_back("  " + name + " took " + std::to_string(l.lost) + " messages that never arrived (it stopped carrying them)");
      }
      if (l.credits == 0 && l.waiting > 0) {
        in_flight = true;
        (dir == 0 ? full_up : full_down)++;
        d.push_back("  " + name + ": P" + std::to_string(to) + "'s receive buffer is full (" +
                    std::to_string(links_[static_cast<std::size_t>(i)].buffer_messages()) + " messages) and " +
                    std::to_string(l.waiting) + " sender(s) at P" + std::to_string(from) + " wait for room");
      }
    }
  if (geometry_.p > 1 && (full_up == geometry_.p || full_down == geometry_.p))
    d.push_back("  every link " + std::string(full_up == geometry_.p ? "up" : "down") +
                " waits for the next one's buffer: a cycle of waits around the ring (deadlock of bounded buffers)");
  if (!in_flight)
    d.push_back("  nothing is in flight (no ray tracing processor waits for its voxel processor, no message is on a link "
                "or waits for room): the outstanding rays' messages were lost");
}

// Conservation: every started ray reaches the frame buffer exactly once, and every ray message sent
// is received. Names the first pixels that break it.
void Div2aMachine::check_conservation() {
  const int w = params_.render.view.width;
  int named = 0;
  std::uint64_t missing = 0, twice = 0;
  for (std::size_t px = 0; px < started_.size(); ++px) {
    const std::uint32_t n = central_processor_.writes(px);
    if (started_[px] == n) continue;
    (n < started_[px] ? missing : twice)++;
    if (named++ < 5)
      stats_.diagnoses.push_back("conservation: pixel (" + std::to_string(px % static_cast<std::size_t>(w)) + ", " +
                                 std::to_string(px / static_cast<std::size_t>(w)) + "): " +
                                 std::to_string(started_[px]) + " ray(s) started, " + std::to_string(n) +
                                 " final value(s) in the frame buffer");
  }
  if (missing || twice)
    stats_.diagnoses.push_back("conservation: " + std::to_string(missing) + " pixels never finished, " +
                               std::to_string(twice) + " written more often than started");
  if (stats_.messages != stats_.messages_received)
    stats_.diagnoses.push_back("conservation: " + std::to_string(stats_.messages) + " ray messages sent, " +
                               std::to_string(stats_.messages_received) + " received");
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
  // Injected faults: the n-th message on a link direction dropped or duplicated; a link that stops.
  const FaultParams& f = params_.faults;
  const std::uint64_t nth = l.direction(dir).messages + 1;
  const auto hits = [&](const FaultParams::Message& x) { return x.on && x.link == link && x.direction == dir && x.message == nth; };
  const bool stuck = f.stuck_link.on && f.stuck_link.link == link && f.stuck_link.direction == dir &&
                     now.to_seconds() * 1e9 >= f.stuck_link.at_ns;
  if (hits(f.drop_message) || stuck) {
    l.send(dir, kRayMessageBytes, now);
    ++l.direction(dir).lost;
    if (!stuck) l.release(dir);  // a dropped message frees its room; a stuck link keeps it
    return;
  }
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
  if (hits(f.duplicate_message)) {  // a second copy, which holds no credit
    RayMessage copy = m;
    copy.arrived_on_link = -1;
    ips_[static_cast<std::size_t>(next)]->arrive(copy, arrival - now);
  }
}

void Div2aMachine::release_link(const RayMessage& m) {
  if (m.arrived_on_link >= 0) links_[static_cast<std::size_t>(m.arrived_on_link)].release(m.arrived_direction);
}

void Div2aMachine::final_value(int from, const RayMessage& m) { bus_.request(from, m); }

Image Div2aMachine::render_frame() {
  for (const auto& ip : ips_) {
    ip->voxel_processor.reset_statistics();
    frame_start_cycle_.push_back(ip->voxel_processor.cycle());
  }
  progress_next_ = 0;
  sc_core::sc_start();
  // Each voxel processor's clock runs to the frame's end, so that its statistics cover the frame.
  stats_.vp.clear();
  for (auto& ip : ips_) {
    ip->voxel_processor.finish_at(central_processor_.last_write());
    stats_.vp.push_back(ip->voxel_processor.statistics());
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
  for (int i = 0; i < geometry_.p; ++i)
    if (const auto& mm = ips_[static_cast<std::size_t>(i)]->voxel_processor.lockstep_mismatch())
      stats_.diagnoses.push_back("lockstep: processor " + std::to_string(i) + "'s controller copies disagree at cycle " +
                                 std::to_string(mm->cycle - frame_start_cycle_[static_cast<std::size_t>(i)]) +
                                 " of the frame (" + std::to_string(mm->cycle) + " since reset): " + mm->what);
  check_conservation();
  return central_processor_.frame();
}

}  // namespace div2a::machine
