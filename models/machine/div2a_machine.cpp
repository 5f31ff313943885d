#include "machine/div2a_machine.hpp"

#include <algorithm>
#include <cstdio>
#include <stdexcept>
#include <string>

#include "common/text.hpp"
#include "machine/machine_keys.hpp"
#include "machine/ring.hpp"
#include "machine/watchdog/watchdog.hpp"

namespace div2a::machine {

namespace {
// The parameters' rules, before anything is built: the declarations the scenario reader checks too.
const MachineParams& checked(const MachineParams& p, const Volume& volume) {
  check_ranges(p);  // every key's range, from its declaration (machine_keys.cpp)
  if (!(p.checks.watchdog_us == 0 || p.checks.watchdog_us >= kMinWatchdogUs))
    throw ConfigError("checks.watchdog_us",
                      "must be 0 (off) or at least " + num(kMinWatchdogUs) + " (got " + num(p.checks.watchdog_us) + ")");
  if (volume.clen != p.vp.memory.clen)
    throw ConfigError("clen", "must equal the volume's edge " + std::to_string(volume.clen) + " (got " +
                                  std::to_string(p.vp.memory.clen) + ")");
  return p;
}
}  // namespace

Div2aMachine::Div2aMachine(sc_core::sc_module_name name, const MachineParams& params, const Volume& volume)
    : sc_core::sc_module(name),
      params_(checked(params, volume)),
      geometry_(make_geometry(params.vp.memory)),
      volume_(volume),
      bus_("central_bus", params.bus, make_geometry(params.vp.memory).p),
      central_processor_("central_processor", params.render.view.width, params.render.view.height) {
  const int p = geometry_.p;
  netlist_.check_protocol = params_.checks.protocol;
  for (int i = 0; i < p; ++i)
    ips_.push_back(std::make_unique<ImageProcessor>(("image_processor" + std::to_string(i)).c_str(), i, params_, geometry_,
                                                    frame_start_, checks_, netlist_));
  for (int i = 0; i < p; ++i)
    links_.push_back(std::make_unique<RingLink>(("link" + std::to_string(i)).c_str(), params_.link, i, p));

  // The ring (2.3): P_i's I/O processor -> link i up -> P_(i+1)'s, and P_(i+1)'s -> link i down -> P_i's.
  for (int i = 0; i < p; ++i) {
    IOProcessor& here = ips_[static_cast<std::size_t>(i)]->io_processor();
    IOProcessor& right = ips_[static_cast<std::size_t>((i + 1) % p)]->io_processor();
    RingLink& l = *links_[static_cast<std::size_t>(i)];
    bind(netlist_, here.iSocketUp, l.up.tSocket);
    bind(netlist_, l.up.iSocket, right.tSocketUp);
    bind(netlist_, right.iSocketDown, l.down.tSocket);
    bind(netlist_, l.down.iSocket, here.tSocketDown);
  }
  // The central bus: a master port per image processor and one for the central processor; the
  // frame buffer unit; the broadcast to every image processor.
  for (int i = 0; i < p; ++i) {
    bind(netlist_, ips_[static_cast<std::size_t>(i)]->ray_tracing_processor().iSocketBus,
         *bus_.tSocket[static_cast<std::size_t>(i)]);
    bind(netlist_, *bus_.iSocketLoad[static_cast<std::size_t>(i)], ips_[static_cast<std::size_t>(i)]->tSocketLoad);
  }
  bind(netlist_, central_processor_.iSocketBus, *bus_.tSocket[static_cast<std::size_t>(p)]);
  bind(netlist_, bus_.iSocketFrameBuffer, central_processor_.frame_buffer_unit.tSocket);

  // The loosely-timed voxel processors keep one copy of the broadcast volume between them.
  if (params_.vp.evaluation == vp::Evaluation::LooselyTimed)
    for (int i = 1; i < p; ++i)
      ips_[static_cast<std::size_t>(i)]->voxel_processor.share_loosely_timed_memory(ips_[0]->voxel_processor);

  stats_.pixels = central_processor_.frame_buffer_unit.pixels();
  central_processor_.frame_buffer_unit.on_write = [this] { progress(); };
  for (auto& ip : ips_) ip->ray_tracing_processor().on_initiated = [this] { progress(); };

  // Checks and faults (docs/faults.md).
  const FaultParams& f = params_.faults;
  for (auto& ip : ips_) {
    ip->voxel_processor.set_lockstep_check(params_.checks.lockstep);
    ip->voxel_processor.set_stop_on_mismatch(true);
  }
  auto processor = [&](int i, const char* key) -> ImageProcessor& {
    if (i < 0 || i >= p)
      throw ConfigError(key, "must be from 0 to p-1 = " + std::to_string(p - 1) + " (got " + std::to_string(i) + ")");
    return *ips_[static_cast<std::size_t>(i)];
  };
  if (f.sram_bit_flip.on) {
    const auto& b = f.sram_bit_flip;
    int bank = 0;
    std::uint32_t address = 0;
    const Voxel3 v{b.voxel[0], b.voxel[1], b.voxel[2]};
    // The voxel must be one this processor stores: the flip is asked of it now (its word, not
    // yet loaded, is overwritten by the loading) and made again after loading (start_frame).
    if (v.x < 0 || v.y < 0 || v.z < 0 || v.x >= geometry_.clen || v.y >= geometry_.clen || v.z >= geometry_.clen ||
        !processor(b.processor, "faults.sram_bit_flip.processor").voxel_processor.inject_sram_bit_flip(v, b.bit, bank, address))
      throw ConfigError("faults.sram_bit_flip.voxel", "must be a voxel that processor " + std::to_string(b.processor) +
                                                          " stores (inside the volume, in or next to its subcubes)");
    stats_.faults_injected.push_back("bit " + std::to_string(b.bit) + " of processor " + std::to_string(b.processor) +
                                     "'s bank " + std::to_string(bank) + ", address " + std::to_string(address) + " (voxel " +
                                     std::to_string(v.x) + "," + std::to_string(v.y) + "," + std::to_string(v.z) +
                                     ") flipped after loading");
  }
  if (f.controller_upset.on) {
    const auto& u = f.controller_upset;
    processor(u.processor, "faults.controller_upset.processor");
    stats_.faults_injected.push_back(std::string("upset of the ") +
                                     (u.chip == 0   ? "AG"
                                      : u.chip == 1 ? "VI"
                                                    : "SI") +
                                     " controller copy of processor " + std::to_string(u.processor) + " at frame cycle " +
                                     std::to_string(u.cycle));
  }
  if (f.stuck_result_fifo.on) {
    const auto& s = f.stuck_result_fifo;
    processor(s.processor, "faults.stuck_result_fifo.processor");
    stats_.faults_injected.push_back("processor " + std::to_string(s.processor) + "'s result FIFO stops accepting at " +
                                     num(s.at_ns / 1e3) + " us");
  }
  if (f.misroute.on) {
    processor(f.misroute.processor, "faults.misroute.processor").io_processor().set_misroute(true);
    stats_.faults_injected.push_back("P" + std::to_string(f.misroute.processor) +
                                     "'s I/O processor sends every message the other way round");
  }
  auto check_link = [&](int link, const std::string& key) {
    if (link < 0 || link >= p || p < 2)
      throw ConfigError(key, "must be from 0 to p-1 = " + std::to_string(p - 1) + " with p at least 2");
  };
  std::vector<LinkFaults> lf(2 * static_cast<std::size_t>(p));
  const std::pair<const char*, const FaultParams::Message*> messages[] = {{"drop", &f.drop_message},
                                                                          {"duplicate", &f.duplicate_message}};
  for (const auto& [what, m] : messages) {
    if (!m->on) continue;
    check_link(m->link, std::string("faults.") + what + "_message.link");
    LinkFaults& x = lf[2 * static_cast<std::size_t>(m->link) + static_cast<std::size_t>(m->direction)];
    (m == &f.drop_message ? x.drop : x.duplicate) = m->message;
    stats_.faults_injected.push_back(std::string(what) + " ray message " + std::to_string(m->message) + " on link " +
                                     std::to_string(m->link) + (m->direction == 0 ? " up" : " down"));
  }
  if (f.stuck_link.on) {
    check_link(f.stuck_link.link, "faults.stuck_link.link");
    LinkFaults& x = lf[2 * static_cast<std::size_t>(f.stuck_link.link) + static_cast<std::size_t>(f.stuck_link.direction)];
    x.stuck = true;
    x.stuck_at = sc_core::sc_time(f.stuck_link.at_ns, sc_core::SC_NS);
    stats_.faults_injected.push_back("link " + std::to_string(f.stuck_link.link) +
                                     (f.stuck_link.direction == 0 ? " up" : " down") + " stops at " +
                                     num(f.stuck_link.at_ns / 1e3) + " us");
  }
  for (int i = 0; i < p; ++i)
    for (int d = 0; d < 2; ++d)
      links_[static_cast<std::size_t>(i)]->direction_module(d).set_faults(
          lf[2 * static_cast<std::size_t>(i) + static_cast<std::size_t>(d)]);

  Watchdog::Observed o;
  for (auto& ip : ips_) o.image_processors.push_back(ip.get());
  for (auto& l : links_) o.links.push_back(l.get());
  o.bus = &bus_;
  o.frame_buffer_unit = &central_processor_.frame_buffer_unit;
  o.frame_start_cycle = &frame_start_cycle_;
  o.frame_origin = &frame_origin_;
  o.vp_clock_period_ns = params_.vp.clock_period_ns;
  o.pixels = stats_.pixels;
  // A DSP polling its result FIFO shows progress only when a poll finds a record, at most one
  // port access after the record came: a shorter period is taken as one port access (docs/faults.md).
  sc_core::sc_time period(params_.checks.watchdog_us, sc_core::SC_US);
  const sc_core::sc_time poll(params_.dsp.effective_cycle_ns() * params_.dsp.port_access_cycles, sc_core::SC_NS);
  if (period != sc_core::SC_ZERO_TIME && period < poll) period = poll;
  watchdog_ = std::make_unique<Watchdog>("watchdog", period, std::move(o), checks_, frame_start_, frame_done_);
  // A check that stops the simulation says why itself: SystemC's own note would only add noise.
  sc_core::sc_report_handler::set_actions("/OSCI/SystemC", sc_core::SC_INFO, sc_core::SC_DO_NOTHING);
}

Div2aMachine::~Div2aMachine() = default;

void Div2aMachine::load() {
  if (loaded_) return;
  loaded_ = true;
  // Ends elaboration (the sockets' bindings complete); every process waits for the frame's start.
  sc_core::sc_start(sc_core::SC_ZERO_TIME);
  stats_.broadcast_time = central_processor_.broadcast(volume_, load_stop_, &load_stopped_);
  if (load_stopped_) return;
  stats_.broadcast_bursts = bus_.bursts();
  stats_.load_cycles = ips_[0]->load_cycles();
  // The voxel processors store one voxel per cycle while the bus broadcasts one per bus word:
  // the slower sets the loading time (docs/machine.md).
  const sc_core::sc_time stores(static_cast<double>(stats_.load_cycles) * params_.vp.clock_period_ns, sc_core::SC_NS);
  stats_.load_time = stats_.broadcast_time > stores ? stats_.broadcast_time : stores;
}

void Div2aMachine::start_frame() {
  const FaultParams& f = params_.faults;
  if (f.sram_bit_flip.on) {  // the word the loading wrote
    const auto& b = f.sram_bit_flip;
    int bank = 0;
    std::uint32_t address = 0;
    ips_[static_cast<std::size_t>(b.processor)]->voxel_processor.inject_sram_bit_flip({b.voxel[0], b.voxel[1], b.voxel[2]}, b.bit,
                                                                                      bank, address);
  }
  if (f.controller_upset.on) {
    vp::VoxelProcessor& v = ips_[static_cast<std::size_t>(f.controller_upset.processor)]->voxel_processor;
    v.inject_controller_upset(f.controller_upset.chip, v.cycle() + f.controller_upset.cycle, f.controller_upset.bit);
  }
  if (f.stuck_result_fifo.on) {
    vp::VoxelProcessor& v = ips_[static_cast<std::size_t>(f.stuck_result_fifo.processor)]->voxel_processor;
    v.inject_stuck_result_fifo(v.cycle() + static_cast<std::uint64_t>(f.stuck_result_fifo.at_ns / params_.vp.clock_period_ns));
  }
  for (const WaveformRequest& w : waveform_requests_)
    for (int i = 0; i < geometry_.p; ++i) {
      if (!w.processors.empty() && std::find(w.processors.begin(), w.processors.end(), i) == w.processors.end()) continue;
      vp::VoxelProcessor& v = ips_[static_cast<std::size_t>(i)]->voxel_processor;
      const std::string path = w.prefix + std::to_string(i) + ".vcd";
      // The frame starts at the cycle the voxel processor reached by loading (its clock origin).
      v.enable_tracing(path, v.cycle() + w.from_cycle, v.cycle() + w.from_cycle + w.cycles - 1,
                       vp::VoxelProcessor::kFrameTimeOrigin);
      waveforms_.emplace_back(i, path);
    }
  waveform_requests_.clear();
  frame_first_diagnosis_ = checks_.diagnoses.size();
  frame_start_cycle_.clear();
  for (const auto& ip : ips_) {
    ip->voxel_processor.reset_statistics();
    frame_start_cycle_.push_back(ip->voxel_processor.cycle());
  }
  progress_next_ = 0;
}

std::uint64_t Div2aMachine::done() const {
  return central_processor_.frame_buffer_unit.finals() + ips_[0]->ray_tracing_processor().background();
}

void Div2aMachine::progress() {
  const std::uint64_t n = done();
  if (n >= stats_.pixels) frame_done_.notify(sc_core::SC_ZERO_TIME);
  if (progress_ && n >= progress_next_) {
    progress_next_ = n + 1024;
    progress_(n, stats_.pixels);
  }
}

Image Div2aMachine::render_frame() {
  if (rendered_) throw std::logic_error("Div2aMachine::render_frame: one frame per machine (elaborate another)");
  rendered_ = true;
  load();
  start_frame();
  frame_start_.notify(sc_core::SC_ZERO_TIME);
  sc_core::sc_start();
  finish_frame();
  frames_ = 1;
  return central_processor_.frame_buffer_unit.frame();
}

Image Div2aMachine::render_next_frame(const render::ViewParams& view) {
  if (!rendered_) throw std::logic_error("Div2aMachine::render_next_frame: render_frame() first");
  if (checks_.stopped) throw std::logic_error("Div2aMachine::render_next_frame: a check stopped the last frame");
  if (!stats_.faults_injected.empty())
    throw ConfigError("sequence.frames", "must be 1 with a fault injected (each frame would inject it again)");
  if (view.width != params_.render.view.width || view.height != params_.render.view.height)
    throw ConfigError("view.pixels", "must stay the same over a frame sequence");
  // Nothing is in flight between frames: every unit's counters start again, their state stays.
  params_.render.view = view;
  frame_origin_ = sc_core::sc_time_stamp();
  for (auto& ip : ips_) {
    ip->ray_tracing_processor().begin_frame(view);
    ip->io_processor().reset_statistics();
  }
  for (auto& l : links_)
    for (int d = 0; d < 2; ++d) l->direction_module(d).reset_statistics();
  bus_.reset_statistics();
  central_processor_.frame_buffer_unit.begin_frame(frame_origin_);
  start_frame();
  frame_start_.notify(sc_core::SC_ZERO_TIME);
  sc_core::sc_start();
  finish_frame();
  ++frames_;
  return central_processor_.frame_buffer_unit.frame();
}

void Div2aMachine::finish_frame() {
  const FrameBufferUnit& fbu = central_processor_.frame_buffer_unit;
  stats_.out_of_time = false;
  for (const auto& ip : ips_) stats_.out_of_time = stats_.out_of_time || ip->ray_tracing_processor().out_of_time();
  stats_.complete = done() >= stats_.pixels && !checks_.stopped && !stats_.out_of_time;
  stats_.frame_time = (stats_.complete ? fbu.last_write() : sc_core::sc_time_stamp()) - frame_origin_;
  const sc_core::sc_time end = frame_origin_ + stats_.frame_time;
  // Each unit's statistics closed at the frame's end; each voxel processor's clock runs to it.
  stats_.vp.clear();
  for (auto& ip : ips_) {
    // A complete frame's voxel processors cannot be past its end (every record was read by then);
    // a stopped frame's may be, by a lookahead (their statistics then run to the cycle reached).
    const std::uint64_t ahead = ip->voxel_processor.finish_at(end);
    if (ahead && stats_.complete)
      throw std::logic_error(std::string(ip->voxel_processor.name()) + ": " + std::to_string(ahead) +
                             " cycles past the frame's end, which it cannot be run back to");
    stats_.vp.push_back(ip->voxel_processor.statistics());
    ip->ray_tracing_processor().finish_at(end);
    ip->io_processor().finish_at(end);
  }
  for (auto& l : links_)
    for (int d = 0; d < 2; ++d) l->direction_module(d).finish_at(end);
  stats_.messages = stats_.messages_received = stats_.hops = 0;
  stats_.rays_started = stats_.background = stats_.local_handovers = 0;
  stats_.handovers_by_ddist.assign(static_cast<std::size_t>(geometry_.p) + 1, 0);
  for (const auto& ip : ips_) {
    const RayTracingProcessor& r = ip->ray_tracing_processor();
    stats_.messages += ip->stats().messages_sent;
    stats_.messages_received += ip->io_processor().stats().delivered;
    stats_.rays_started += ip->stats().rays_started;
    stats_.background += r.background();
    for (std::size_t k = 0; k < r.handovers_by_ddist().size(); ++k) stats_.handovers_by_ddist[k] += r.handovers_by_ddist()[k];
  }
  stats_.local_handovers = stats_.handovers_by_ddist[static_cast<std::size_t>(geometry_.p / 2)];
  for (const auto& l : links_)
    for (int d = 0; d < 2; ++d) stats_.hops += l->direction(d).delivered;
  stats_.rays_finished = fbu.finals();
  stats_.pixels_written_twice = fbu.written_twice();
  // This frame's diagnoses only: the checks keep every frame's of a sequence.
  stats_.diagnoses.assign(checks_.diagnoses.begin() + static_cast<std::ptrdiff_t>(frame_first_diagnosis_),
                          checks_.diagnoses.end());
  stats_.stopped_by_check = checks_.stopped;
  bool in_flight = checks_.stopped_in_flight;
  for (int i = 0; i < geometry_.p; ++i)
    if (const auto& mm = ips_[static_cast<std::size_t>(i)]->voxel_processor.lockstep_mismatch()) {
      stats_.diagnoses.push_back("lockstep: processor " + std::to_string(i) + "'s controller copies disagree at cycle " +
                                 std::to_string(mm->cycle - frame_start_cycle_[static_cast<std::size_t>(i)]) + " of the frame (" +
                                 std::to_string(mm->cycle) + " since reset): " + mm->what);
      stats_.stopped_by_check = in_flight = true;  // it stops the frame at once
    }
  check_conservation(in_flight);
}

// Conservation: every started ray reaches the frame buffer exactly once, and every ray message sent
// is received. Names the first pixels that break it. A moving frame a check stopped at once (the
// lockstep or routing check) has rays and messages on their way, not lost: only a pixel written
// more often than started is a fault then. After the watchdog's stop nothing moved: what is
// missing is lost, and named.
void Div2aMachine::check_conservation(bool stopped) {
  const int w = params_.render.view.width;
  std::vector<std::uint8_t> started(static_cast<std::size_t>(stats_.pixels), 0);
  for (const auto& ip : ips_)
    for (std::uint32_t px : ip->ray_tracing_processor().started_pixels()) ++started[px];
  const FrameBufferUnit& fbu = central_processor_.frame_buffer_unit;
  int named = 0;
  std::uint64_t missing = 0, twice = 0;
  for (std::size_t px = 0; px < started.size(); ++px) {
    const std::uint32_t n = fbu.writes(px);
    if (started[px] == n || (stopped && n < started[px])) continue;
    (n < started[px] ? missing : twice)++;
    if (named++ < 5)
      stats_.diagnoses.push_back("conservation: pixel (" + std::to_string(px % static_cast<std::size_t>(w)) + ", " +
                                 std::to_string(px / static_cast<std::size_t>(w)) + "): " + std::to_string(started[px]) +
                                 " ray(s) started, " + std::to_string(n) + " final value(s) in the frame buffer");
  }
  if (missing || twice)
    stats_.diagnoses.push_back("conservation: " + std::to_string(missing) + " pixels never finished, " + std::to_string(twice) +
                               " written more often than started");
  if (stats_.messages != stats_.messages_received && !stopped)
    stats_.diagnoses.push_back("conservation: " + std::to_string(stats_.messages) + " ray messages sent, " +
                               std::to_string(stats_.messages_received) + " received");
}

void Div2aMachine::set_event_trace(TraceRecorder* t) {
  events_ = t;
  for (auto& ip : ips_) {
    ip->voxel_processor.set_event_trace(t);
    ip->ray_tracing_processor().set_event_trace(t);
  }
  for (auto& l : links_)
    for (int d = 0; d < 2; ++d) l->direction_module(d).set_event_trace(t);
  bus_.set_event_trace(t);
}

void Div2aMachine::enable_waveforms(const std::string& prefix, const std::vector<int>& processors, std::uint64_t from_cycle,
                                    std::uint64_t cycles) {
  waveform_requests_.push_back(WaveformRequest{prefix, processors, from_cycle, cycles});
}

std::vector<std::pair<std::string, std::uint64_t>> Div2aMachine::finish_waveforms() {
  std::vector<std::pair<std::string, std::uint64_t>> out;
  for (const auto& w : waveforms_)
    out.emplace_back(w.second, ips_[static_cast<std::size_t>(w.first)]->voxel_processor.finish_tracing());
  waveforms_.clear();
  return out;
}

}  // namespace div2a::machine
