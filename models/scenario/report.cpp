#include "scenario/report.hpp"

#include "common/text.hpp"

#include <algorithm>
#include <array>
#include <cstdio>

namespace div2a::scenario {

using nlohmann::ordered_json;

namespace {
const char* opcode_key(int op) {
  static const char* const names[kOpcodeCount] = {"store_value",       "store_segment",  "store",  "read_voxel", "resample",
                                                  "resample_gradient", "search",         "trace1", "trace2",     "lut_read",
                                                  "lut_write",         "load_threshold", "reset",  "fifo_clock"};
  return names[op];
}
double ms(const sc_core::sc_time& t) { return t.to_seconds() * 1e3; }
double ratio(double a, double b) { return b > 0 ? a / b : 0.0; }
template <typename T>
ordered_json min_mean_max(const std::vector<T>& v) {
  if (v.empty()) return ordered_json::object();
  double sum = 0;
  for (const T& x : v) sum += static_cast<double>(x);
  const auto [lo, hi] = std::minmax_element(v.begin(), v.end());
  const double mean = sum / static_cast<double>(v.size());
  return ordered_json{{"min", r6(static_cast<double>(*lo))},
                      {"mean", r6(mean)},
                      {"max", r6(static_cast<double>(*hi))},
                      {"max_over_mean", r6(ratio(static_cast<double>(*hi), mean))}};
}
}  // namespace

namespace {
// What a DSP's busy time is made of: each routine of its software with its calls, cycles and
// time, and each path of it (machine/ray_tracing_processor/dsp_routines.hpp).
ordered_json dsp_routines(const machine::ImageProcessorStats& d) {
  ordered_json out = ordered_json::object();
  for (int i = 0; i < machine::kDspPathCount; ++i) {
    const std::string routine = machine::kDspPaths[static_cast<std::size_t>(i)].routine;
    if (out.contains(routine)) continue;
    std::uint64_t calls = 0, cycles = 0;
    sc_core::sc_time time = sc_core::SC_ZERO_TIME;
    ordered_json paths = ordered_json::object();
    for (int j = i; j < machine::kDspPathCount; ++j) {
      const machine::DspPathInfo& in = machine::kDspPaths[static_cast<std::size_t>(j)];
      const machine::ImageProcessorStats::PathCount& c = d.paths[static_cast<std::size_t>(j)];
      if (routine != in.routine || !c.calls) continue;
      calls += c.calls;
      cycles += c.cycles;
      time += c.time;
      paths[in.path] = ordered_json{{"calls", c.calls}, {"cycles", c.cycles}, {"ms", r6(ms(c.time))}};
    }
    if (calls) out[routine] = ordered_json{{"calls", calls}, {"cycles", cycles}, {"ms", r6(ms(time))}, {"paths", paths}};
  }
  return out;
}

// Per processor: the voxel processor's and the DSP's statistics, and the busiest of each.
struct PerProcessor {
  ordered_json vps = ordered_json::array(), dsps = ordered_json::array();
  double dsp_work = 0, dsp_wait = 0, vp_busy = 0;  // ms: the busiest DSP's work and its polling, the busiest VP
  std::vector<std::uint64_t> rays, segments, vp_issuing;
  std::vector<double> dsp_busy_fraction;
};
PerProcessor per_processor(machine::Div2aMachine& m, double period, double frame_ms) {
  PerProcessor out;
  const machine::FrameStats& s = m.stats();
  for (int i = 0; i < m.geometry().p; ++i) {
    const vp::VoxelProcessorStats& v = s.vp[static_cast<std::size_t>(i)];
    const double cycles = static_cast<double>(v.cycles());
    ordered_json by_op = ordered_json::object();
    for (int op = 0; op < kOpcodeCount; ++op)
      if (v.instructions[static_cast<std::size_t>(op)]) by_op[opcode_key(op)] = v.instructions[static_cast<std::size_t>(op)];
    out.vps.push_back(ordered_json{{"processor", i},
                                   {"cycles", v.cycles()},
                                   {"utilisation", r6(ratio(static_cast<double>(v.issuing), cycles))},
                                   {"cycles_by_cause",
                                    {{"issuing", v.issuing},
                                     {"within_instruction", v.within_instruction},
                                     {"structural_hazard", v.structural_hazard},
                                     {"result_fifo_full", v.result_fifo_full},
                                     {"instruction_fifo_empty", v.instruction_fifo_empty}}},
                                   {"instruction_fifo_occupancy", v.instruction_fifo_fill},
                                   {"result_fifo_occupancy", v.result_fifo_fill},
                                   {"instructions", by_op},
                                   {"records", v.records}});
    out.vp_busy = std::max(out.vp_busy, static_cast<double>(v.issuing) * period * 1e-6);
    out.vp_issuing.push_back(v.issuing);

    const machine::ImageProcessorStats& d = m.image_processor(i).stats();
    const double work = ms(d.dsp_busy) - ms(d.dsp_polling);
    if (work > out.dsp_work) {
      out.dsp_work = work;
      out.dsp_wait = ms(d.dsp_polling);
    }
    out.dsp_busy_fraction.push_back(ratio(work, frame_ms));
    out.rays.push_back(d.rays_started);
    out.segments.push_back(d.segments);
    out.dsps.push_back(ordered_json{{"processor", i},
                                    {"busy_ms", r6(ms(d.dsp_busy))},
                                    {"polling_ms", r6(ms(d.dsp_polling))},
                                    {"busy_fraction", r6(ratio(work, frame_ms))},
                                    {"rays_started", d.rays_started},
                                    {"segments", d.segments},
                                    {"searches", d.searches},
                                    {"traces", d.traces},
                                    {"records_read", d.records},
                                    {"messages_sent", d.messages_sent},
                                    {"messages_forwarded", d.messages_forwarded},
                                    {"messages_received", d.messages_received},
                                    {"inbox_peak", d.inbox_peak},
                                    {"inbox_peak_words", d.inbox_peak_words},
                                    {"inbox_external", d.inbox_external},
                                    {"final_values", d.finals},
                                    {"in_flight_peak", d.in_flight_peak},
                                    {"interrupts", d.interrupts},
                                    {"dma_ms", r6(ms(d.dma_time))},
                                    {"routines", dsp_routines(d)},
                                    {"beyond_end_ms", r6(ms(d.dsp_beyond_end))}});
  }
  return out;
}

// Links: link i joins P_i and P_(i+1); direction "up" goes towards higher numbers. `busiest`: the
// busiest direction's ms.
ordered_json link_statistics(machine::Div2aMachine& m, double frame_ms, double& busiest) {
  ordered_json links = ordered_json::array();
  const int p = m.geometry().p;
  busiest = 0;
  if (p > 1)
    for (int i = 0; i < p; ++i) {
      ordered_json dirs = ordered_json::array();
      for (int dir = 0; dir < 2; ++dir) {
        const machine::LinkDirectionStats& l = m.link(i).direction(dir);
        busiest = std::max(busiest, ms(l.busy_time));
        dirs.push_back(
            ordered_json{{"direction", dir == 0 ? "up" : "down"},
                         {"from", dir == 0 ? i : (i + 1) % p},
                         {"to", dir == 0 ? (i + 1) % p : i},
                         {"messages", l.messages},
                         {"busy_ms", r6(ms(l.busy_time))},
                         {"utilisation", r6(ratio(ms(l.busy_time), frame_ms))},
                         {"queued_ms", r6(ms(l.queued_time))},
                         {"mean_queueing_ns", r6(ratio(ms(l.queued_time) * 1e6, static_cast<double>(l.messages)))},
                         {"stalls_for_buffer_room", l.stalls},
                         {"parked_for_receiver_room",
                          l.parked + m.image_processor(dir == 0 ? (i + 1) % p : i).io_processor().waits_for_place(dir)},
                         {"token_transfers", l.token_transfers}});
      }
      links.push_back(ordered_json{{"link", i}, {"directions", dirs}});
    }
  return links;
}

// The I/O processors' engines (io.kind router or c40): each one's work, its decisions and the
// words it moved; `busiest`: the busiest one's ms.
ordered_json io_statistics(machine::Div2aMachine& m, double frame_ms, double& busiest) {
  ordered_json out = ordered_json::array();
  busiest = 0;
  for (int i = 0; i < m.geometry().p; ++i) {
    const machine::IOProcessorStats& s = m.image_processor(i).io_processor().stats();
    busiest = std::max(busiest, ms(s.busy_time));
    out.push_back(ordered_json{{"processor", i},
                               {"busy_ms", r6(ms(s.busy_time))},
                               {"utilisation", r6(ratio(ms(s.busy_time), frame_ms))},
                               {"routing_decisions", s.decisions},
                               {"words_moved", s.words_moved},
                               {"delivered", s.delivered},
                               {"forwarded", s.forwarded},
                               {"from_dsp_peak", s.from_dsp_peak},
                               {"buffer_peak", {{"up", s.buffer_peak[0]}, {"down", s.buffer_peak[1]}}}});
  }
  return out;
}

// Hand-overs by ddist, with the paper's Table 2.1 for p = 16 (neighbours by type at each distance).
ordered_json handovers_by_ddist(const machine::FrameStats& s, int p) {
  ordered_json ddist = ordered_json::object();
  ordered_json values = ordered_json::array(), counts = ordered_json::array();
  for (int d = -p / 2; d <= p / 2; ++d) {
    const std::uint64_t c = s.handovers_by_ddist[static_cast<std::size_t>(d + p / 2)];
    if (c == 0 && (d < -3 || d > 3)) continue;
    values.push_back(d);
    counts.push_back(c);
  }
  ddist["ddist"] = values;
  ddist["handovers"] = counts;
  ddist["local_handovers"] = s.local_handovers;
  if (p == 16)
    ddist["paper_table_2_1"] = ordered_json{{"ddist", {-3, -2, -1, 0, 1, 2, 3}},
                                            {"face", {0, 0, 3, 0, 3, 0, 0}},
                                            {"edge", {0, 3, 0, 6, 0, 3, 0}},
                                            {"vertex", {1, 0, 3, 0, 3, 0, 1}}};
  return ddist;
}
}  // namespace

ordered_json frame_statistics(const Scenario& sc, const std::string& source, machine::Div2aMachine& m, const RunCheck& check) {
  const machine::MachineParams& mp = sc.machine;
  const Geometry& g = m.geometry();
  const machine::FrameStats& s = m.stats();
  const double frame_ms = ms(s.frame_time);
  const double period = mp.vp.clock_period_ns;
  const PerProcessor pp = per_processor(m, period, frame_ms);
  const double dsp_work = pp.dsp_work, vp_busy = pp.vp_busy;
  double link_busy = 0;
  const ordered_json links = link_statistics(m, frame_ms, link_busy);

  double io_busy = 0;
  const bool engine = mp.io.kind != machine::IoKind::Free;
  const ordered_json ios = engine ? io_statistics(m, frame_ms, io_busy) : ordered_json::array();

  const double bus_ms = ms(m.bus().busy_time());
  // The first of the largest, in this order (a tie keeps the earlier).
  const std::array<std::pair<double, const char*>, 5> candidates{{{dsp_work, "the ray tracing processors (DSPs)"},
                                                                  {vp_busy, "the voxel processors"},
                                                                  {link_busy, "the ring links"},
                                                                  {io_busy, "the I/O processors"},
                                                                  {bus_ms, "the central bus"}}};
  const char* bound = candidates[0].second;
  double most = candidates[0].first;
  for (const auto& [v, name] : candidates)
    if (v > most) {
      most = v;
      bound = name;
    }
  const ordered_json ddist = handovers_by_ddist(s, g.p);

  ordered_json j;
  j["scenario"] = sc.name;
  j["volume"] = source;
  j["clen"] = g.clen;
  j["p"] = g.p;
  j["ilv"] = g.ilv;
  j["sclen"] = g.sclen;
  j["pixels"] = mp.render.view.width;
  j["vp_clock_period_ns"] = r6(period);
  j["sram_access_ns"] = r6(mp.vp.sram_access_ns);
  j["r3"] = name_of(mp.vp.r3);
  j["instruction_fifo_depth"] = mp.vp.instruction_fifo_depth;
  j["result_fifo_depth"] = mp.vp.result_fifo_depth;
  j["link_ports_per_neighbour"] = mp.link.ports_per_neighbour;
  j["link_buffer_messages"] = mp.link.buffer_messages;
  // Stated in the file, so that a figure read alone cannot be put on another axis (docs/traces.md).
  j["time_origin"] = "the frame's start: frame_ms and every busy time count from it; load_ms is the loading before it";
  j["frame_ms"] = r6(frame_ms);
  j["frame_complete"] = s.complete;  // false: a check stopped it, frame_ms is the time it ran
  // No rate for a frame that did not complete: its time is how long it ran, not a frame's.
  j["frames_per_second"] = s.complete ? ordered_json(r6(ratio(1e3, frame_ms))) : ordered_json(nullptr);
  j["bound_by"] = bound;
  j["busiest_dsp_work_ms"] = r6(dsp_work);
  j["its_polling_ms"] = r6(pp.dsp_wait);
  j["busiest_voxel_processor_ms"] = r6(vp_busy);
  j["busiest_link_ms"] = r6(link_busy);
  if (engine) j["busiest_io_processor_ms"] = r6(io_busy);
  j["bus_ms"] = r6(bus_ms);
  // What bounds the frame: each component's busiest instance's busy time, which the frame cannot
  // be shorter than, and its share of the frame (docs/statistics.md "bounds").
  {
    const double fb_ms = 0.0;  // the frame buffer unit takes each final value in the bus's transfer (docs/machine.md)
    ordered_json b = ordered_json::object();
    auto put = [&](const char* k, double v) {
      b[std::string(k) + "_ms"] = r6(v);
      b[std::string(k) + "_fraction"] = r6(ratio(v, frame_ms));
    };
    put("dsp", dsp_work);
    put("voxel_processor", vp_busy);
    put("link_direction", link_busy);
    if (engine) put("io_processor", io_busy);
    put("bus", bus_ms);
    put("frame_buffer", fb_ms);
    j["dsp_cost_model"] = name_of(mp.dsp.cost_model);
    if (engine) j["io_kind"] = name_of(mp.io.kind);  // none: free, the I/O processor takes no time
    j["dsp_grade"] = mp.dsp.grade > 0 ? machine::kDspGrades[static_cast<std::size_t>(mp.dsp.grade - 1)].name : "none";
    j["dsp_speed_factor"] = r6(mp.dsp.speed_factor);
    j["dsp_effective_cycle_ns"] = r6(mp.dsp.effective_cycle_ns());
    j["rays_in_flight"] = mp.dsp.rays_in_flight;
    j["result_reading"] = name_of(mp.dsp.result_reading);
    j["frame_buffer_ms"] = r6(fb_ms);
    j["bound_fraction"] = r6(ratio(std::max({dsp_work, vp_busy, link_busy, io_busy, bus_ms}), frame_ms));
    j["bounds"] = b;
  }
  j["rays_started"] = s.rays_started;
  j["rays_finished"] = s.rays_finished;
  j["background"] = s.background;
  j["messages"] = s.messages;
  j["hops"] = s.hops;
  j["load_ms"] = r6(ms(s.load_time));
  j["broadcast_ms"] = r6(ms(s.broadcast_time));
  j["broadcast_bursts"] = s.broadcast_bursts;
  j["bit_identical_to_golden"] = check.bit_identical;
  j["values_differing"] = check.values_differing;
  j["each_pixel_once"] = check.each_pixel_once;
  j["golden_points_previewed"] = check.points_previewed;
  j["golden_points_shaded"] = check.points_shaded;
  j["faults_injected"] = s.faults_injected;
  j["diagnoses"] = check.diagnoses;
  if (check.memory_checked)
    j["memory_check"] = ordered_json{{"words_checked", check.memory_words_checked}, {"wrong", check.memory_words_wrong}};
  j["bus"] = ordered_json{{"transfers", m.bus().transfers()},
                          {"busy_ms", r6(bus_ms)},
                          {"utilisation", r6(ratio(bus_ms, frame_ms))},
                          {"waiting_ms", r6(ms(m.bus().waiting_time()))},
                          {"mean_wait_ns", r6(ratio(ms(m.bus().waiting_time()) * 1e6, static_cast<double>(m.bus().transfers())))},
                          {"max_waiting", m.bus().max_waiting()}};
  j["load_balance"] = ordered_json{{"rays_started", min_mean_max(pp.rays)},
                                   {"segments", min_mean_max(pp.segments)},
                                   {"voxel_processor_issuing_cycles", min_mean_max(pp.vp_issuing)},
                                   {"dsp_busy_fraction", min_mean_max(pp.dsp_busy_fraction)}};
  j["handovers_by_ddist"] = ddist;
  j["voxel_processors"] = pp.vps;
  j["dsps"] = pp.dsps;
  j["links"] = links;
  if (engine) j["io_processors"] = ios;
  return j;
}

std::string summary(const ordered_json& j) {
  char b[2048];
  std::string out;
  auto mm = [&](const char* a, const char* k) { return j["load_balance"][a][k].get<double>(); };
  double vp_util_max = 0, vp_util_sum = 0, link_util = 0, hazard = 0, full = 0, cycles = 0;
  for (const auto& v : j["voxel_processors"]) {
    const double u = v["utilisation"].get<double>();
    vp_util_max = std::max(vp_util_max, u);
    vp_util_sum += u;
    hazard += v["cycles_by_cause"]["structural_hazard"].get<double>() + v["cycles_by_cause"]["within_instruction"].get<double>();
    full += v["cycles_by_cause"]["result_fifo_full"].get<double>();
    cycles += v["cycles"].get<double>();
  }
  for (const auto& l : j["links"])
    for (const auto& d : l["directions"]) link_util = std::max(link_util, d["utilisation"].get<double>());
  const double n = static_cast<double>(j["voxel_processors"].size());
  std::snprintf(b, sizeof b,
                "  utilisation: voxel processors %.1f%% mean, %.1f%% busiest (of their cycles %.2f%% waiting inside "
                "or between instructions, %.2f%% held by a full result FIFO); DSPs %.1f%% mean, %.1f%% busiest; "
                "busiest link direction %.1f%%; bus %.1f%%\n"
                "  load balance: rays started per processor %g to %g (max/mean %.2f), segments %g to %g (max/mean %.2f)\n",
                100 * vp_util_sum / n, 100 * vp_util_max, 100 * ratio(hazard, cycles), 100 * ratio(full, cycles),
                100 * mm("dsp_busy_fraction", "mean"), 100 * mm("dsp_busy_fraction", "max"), 100 * link_util,
                100 * j["bus"]["utilisation"].get<double>(), mm("rays_started", "min"), mm("rays_started", "max"),
                mm("rays_started", "max_over_mean"), mm("segments", "min"), mm("segments", "max"),
                mm("segments", "max_over_mean"));
  out += b;
  return out;
}

}  // namespace div2a::scenario
