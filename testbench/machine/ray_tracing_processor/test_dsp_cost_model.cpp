// What the ray tracing processor is charged for its software (dsp.cost_model,
// machine/ray_tracing_processor/dsp_routines.hpp): its busy time is the sum of its routines'
// paths, each path is charged the cycles its C40 listing counts, a transparent point costs less
// than a shaded one, and the shading points of a frame, replayed on the listings in the
// instruction-set simulator, take the paths the machine charged and count the cycles it charged.
#include <catch2/catch.hpp>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <vector>

#include "simulation/simulation.hpp"
#include "testbench/c40/shading_harness.hpp"
#include "testbench/machine/ray_tracing_processor/rtp_harness.hpp"
#include "volume/generators.hpp"

using namespace div2a;
using machine::DspPath;

namespace {

machine::MachineParams one_processor(int clen, int pixels, bool perspective, machine::DspCostModelKind model) {
  machine::MachineParams mp;
  mp.vp.memory.clen = clen;
  mp.vp.memory.p = 1;
  mp.vp.memory.ilv = 1;
  mp.render.view.width = mp.render.view.height = pixels;
  mp.render.view.perspective = perspective;
  mp.render.lut = render::default_lut();
  mp.dsp.cost_model = model;
  return mp;
}

const machine::ImageProcessorStats::PathCount& of(const machine::ImageProcessorStats& s, DspPath p) {
  return s.paths[static_cast<std::size_t>(p)];
}

// The busy time is the paths' times (less what ran past the frame's end); each path's time is its
// calls times its cycles.
void check_sum(const machine::ImageProcessorStats& s, const machine::MachineParams& mp) {
  sc_core::sc_time sum = sc_core::SC_ZERO_TIME;
  for (const auto& c : s.paths) sum += c.time;
  CHECK(s.dsp_busy == sum - s.dsp_beyond_end);
  CHECK(s.dsp_busy > sc_core::SC_ZERO_TIME);
  for (int i = 0; i < machine::kDspPathCount; ++i) {
    const auto& c = s.paths[static_cast<std::size_t>(i)];
    INFO(machine::kDspPaths[static_cast<std::size_t>(i)].routine << " " << machine::kDspPaths[static_cast<std::size_t>(i)].path);
    const double cycles_per_call = c.calls ? static_cast<double>(c.cycles) / static_cast<double>(c.calls) : 0;
    if (i == static_cast<int>(DspPath::PortAccess) && mp.dsp.cost_model == machine::DspCostModelKind::Counted) {
      // The interface's bus time, at least a DSP cycle.
      const double ns = std::max(mp.dsp.port_access_ns, mp.dsp.effective_cycle_ns());
      CHECK(c.time == sc_core::sc_time(ns, sc_core::SC_NS) * static_cast<double>(c.calls));
      continue;
    }
    CHECK(c.time ==
          sc_core::sc_time(mp.dsp.effective_cycle_ns() * cycles_per_call, sc_core::SC_NS) * static_cast<double>(c.calls));
  }
}

std::uint64_t per_call(const machine::ImageProcessorStats& s, DspPath p) {
  const auto& c = of(s, p);
  REQUIRE(c.calls > 0);
  CHECK(c.cycles % c.calls == 0);
  return c.cycles / c.calls;
}

}  // namespace

TEST_CASE("DSP cost: counted, each path charged its listing's cycles and the CALL, busy the paths' sum",
          "[machine][ray_tracing_processor][dsp_cost]") {
  const Volume head = make_head_phantom(32);
  for (bool perspective : {false, true}) {
    INFO((perspective ? "perspective" : "parallel"));
    const auto mp = one_processor(32, 16, perspective, machine::DspCostModelKind::Counted);
    const rtptest::AloneRun r = rtptest::run_alone(head, mp);
    check_sum(r.stats, mp);
    const auto charged = [](DspPath p) {
      const machine::DspPathInfo& in = machine::info(p);
      return static_cast<std::uint64_t>(in.counted + (in.called ? machine::kCallCycles : 0));
    };
    // The listings' counts (docs/c40.md): ray set-up 142 / 229, shade 10 / 51 / 56 / 65, composite 21,
    // read record 20 / 21 / 62 beside its accesses, the leaving message 28, own subcube 62, each +4 for the CALL.
    CHECK(per_call(r.stats, perspective ? DspPath::RaySetupPerspectiveHit : DspPath::RaySetupParallelHit) ==
          (perspective ? 233u : 146u));
    CHECK(per_call(r.stats, DspPath::ShadeTransparent) == 14);
    CHECK(per_call(r.stats, DspPath::ShadeUnlit) == 55);
    CHECK(per_call(r.stats, DspPath::ShadeSpecular) == 69);
    CHECK(per_call(r.stats, DspPath::Composite) == 25);
    CHECK(per_call(r.stats, DspPath::ReadRecordPoint) == 66);
    CHECK(per_call(r.stats, DspPath::ReadRecordEndOfSegment) == 25);
    CHECK(per_call(r.stats, DspPath::MessageLeaves) == 32);
    CHECK(per_call(r.stats, DspPath::Poll) == 4);
    CHECK(per_call(r.stats, DspPath::PollCallReturn) == 8);
    for (DspPath p : {DspPath::ShadeTransparent, DspPath::ShadeUnlit, DspPath::ShadeSpecular, DspPath::Composite,
                      DspPath::ReadRecordPoint, DspPath::MessageLeaves, DspPath::PollCallReturn})
      CHECK(per_call(r.stats, p) == charged(p));
    // A transparent point is not composited: the composite steps are the shaded points.
    const std::uint64_t shaded = of(r.stats, DspPath::ShadeUnlit).calls + of(r.stats, DspPath::ShadeDiffuse).calls +
                                 of(r.stats, DspPath::ShadeSpecular).calls;
    CHECK(of(r.stats, DspPath::Composite).calls == shaded);
    CHECK(of(r.stats, DspPath::ShadeTransparent).calls + shaded == of(r.stats, DspPath::ReadRecordPoint).calls);
    // One processor: a segment ends where its ray leaves the volume; no message from the ring or to it.
    CHECK(of(r.stats, DspPath::MessageOwnSubcube).calls == 0);
    CHECK(of(r.stats, DspPath::MessageToRing).calls == 0);
    CHECK(of(r.stats, DspPath::Unpack).calls == 0);
    CHECK(r.stats.rays_started ==
          of(r.stats, perspective ? DspPath::RaySetupPerspectiveHit : DspPath::RaySetupParallelHit).calls);
    // The loop's listings (dispatch.asm, issue.asm, final.asm): dispatch's wait 27, record's point
    // 21 and end of segment 23, issuing 16 beside its writes, a final value 11, each +4 for the CALL.
    CHECK(per_call(r.stats, DspPath::DispatchWait) == 31);
    CHECK(per_call(r.stats, DspPath::DispatchTakeMessage) == 52);
    CHECK(per_call(r.stats, DspPath::RecordPoint) == 25);
    CHECK(per_call(r.stats, DspPath::RecordEndForward) == 27);
    CHECK(per_call(r.stats, DspPath::IssueInstruction) == 20);
    CHECK(per_call(r.stats, DspPath::FinalValue) == 15);
    // Each record read goes through record's tree once, each read follows a choice to wait, each
    // instruction issued is issue.asm's, each ray's final value final.asm's.
    std::uint64_t decided = 0;
    for (DspPath p : {DspPath::RecordDropped, DspPath::RecordPoint, DspPath::RecordEndForward, DspPath::RecordEndFinal,
                      DspPath::RecordSearchEnd, DspPath::RecordThresholdIssued, DspPath::RecordThresholdQueued})
      decided += of(r.stats, p).calls;
    CHECK(decided == r.stats.records);
    CHECK(of(r.stats, DspPath::RecordPoint).calls == of(r.stats, DspPath::ReadRecordPoint).calls);  // no ray terminated here
    CHECK(of(r.stats, DspPath::DispatchWait).calls + of(r.stats, DspPath::DispatchWaitFullReady).calls +
              of(r.stats, DspPath::DispatchWaitFullTake).calls >=
          r.stats.records);
    CHECK(of(r.stats, DspPath::IssueInstruction).calls == r.stats.searches + r.stats.traces);
    CHECK(of(r.stats, DspPath::IssueLoadThreshold).calls == 1);
    CHECK(of(r.stats, DspPath::FinalValue).calls == r.stats.finals);
  }
}

TEST_CASE("DSP cost: estimated, today's table, a transparent point charged the full shading",
          "[machine][ray_tracing_processor][dsp_cost]") {
  const Volume head = make_head_phantom(32);
  const auto mp = one_processor(32, 16, false, machine::DspCostModelKind::Estimated);
  const rtptest::AloneRun r = rtptest::run_alone(head, mp);
  check_sum(r.stats, mp);
  CHECK(per_call(r.stats, DspPath::RaySetupParallelHit) == 150);
  CHECK(per_call(r.stats, DspPath::ShadeTransparent) == 90);
  CHECK(per_call(r.stats, DspPath::ShadeSpecular) == 90);
  CHECK(per_call(r.stats, DspPath::Composite) == 20);
  CHECK(of(r.stats, DspPath::Composite).calls == of(r.stats, DspPath::ReadRecordPoint).calls);  // every point composited
  CHECK(of(r.stats, DspPath::ReadRecordPoint).cycles == 0);  // the table charges its accesses only
  CHECK(of(r.stats, DspPath::Poll).cycles == 0);
  CHECK(of(r.stats, DspPath::MessageLeaves).cycles == 0);
  CHECK(per_call(r.stats, DspPath::PortAccess) == 1);
}

TEST_CASE("DSP cost: counted, an access to the voxel processor takes its interface's time, whatever the DSP's speed",
          "[machine][ray_tracing_processor][dsp_cost]") {
  const Volume head = make_head_phantom(32);
  for (double speed : {1.0, 10.0}) {
    INFO("speed factor " << speed);
    auto counted = one_processor(32, 12, false, machine::DspCostModelKind::Counted);
    counted.dsp.speed_factor = speed;
    const rtptest::AloneRun c = rtptest::run_alone(head, counted);
    check_sum(c.stats, counted);
    const auto& a = of(c.stats, DspPath::PortAccess);
    REQUIRE(a.calls > 0);
    CHECK(a.time == sc_core::sc_time(50, sc_core::SC_NS) * static_cast<double>(a.calls));  // dsp.port_access_ns
    // The estimated table's access is a DSP cycle: 10 times faster with the DSP.
    auto estimated = one_processor(32, 12, false, machine::DspCostModelKind::Estimated);
    estimated.dsp.speed_factor = speed;
    const rtptest::AloneRun e = rtptest::run_alone(head, estimated);
    const auto& b = of(e.stats, DspPath::PortAccess);
    CHECK(b.time == sc_core::sc_time(50 / speed, sc_core::SC_NS) * static_cast<double>(b.calls));
  }
  // A slower DSP than the interface: the access is one of its cycles.
  auto slow = one_processor(32, 12, false, machine::DspCostModelKind::Counted);
  slow.dsp.speed_factor = 0.5;
  const rtptest::AloneRun s = rtptest::run_alone(head, slow);
  const auto& a = of(s.stats, DspPath::PortAccess);
  CHECK(a.time == sc_core::sc_time(100, sc_core::SC_NS) * static_cast<double>(a.calls));
}

TEST_CASE("DSP cost: a frame's shading points replayed on the listings count the cycles the machine charged",
          "[machine][ray_tracing_processor][dsp_cost][c40]") {
  const Volume head = make_head_phantom(32);
  for (bool perspective : {false, true}) {
    INFO((perspective ? "perspective" : "parallel"));
    const auto mp = one_processor(32, 24, perspective, machine::DspCostModelKind::Counted);
    struct Point {
      ResultRecord rec;
      render::RayState ray;
    };
    std::vector<Point> points;
    const rtptest::AloneRun r = rtptest::run_alone(head, mp, [&](machine::RayTracingProcessor& rtp) {
      rtp.on_shade = [&](const ResultRecord& rec, const render::RayState& ray) { points.push_back({rec, ray}); };
    });
    REQUIRE(points.size() > 1000);
    c40::Simulator sim = c40::test::make_simulator();
    const c40::test::Listings l;
    l.load(sim);
    c40::test::write_table(sim, mp.render);
    std::uint64_t count[4] = {0, 0, 0, 0}, shade_cycles[4] = {0, 0, 0, 0}, composites = 0, composite_cycles = 0;
    for (const Point& p : points) {
      const c40::test::PointRun o = c40::test::run_point(sim, l, p.rec, p.ray);
      const int k = static_cast<int>(o.path);
      ++count[k];
      shade_cycles[k] += o.shade_cycles + machine::kCallCycles;
      if (o.path != render::ShadePath::Transparent) {
        ++composites;
        composite_cycles += o.composite_cycles + machine::kCallCycles;
      }
    }
    const DspPath shade[4] = {DspPath::ShadeTransparent, DspPath::ShadeUnlit, DspPath::ShadeDiffuse, DspPath::ShadeSpecular};
    for (int k = 0; k < 4; ++k) {
      INFO("shade path " << k);
      CHECK(of(r.stats, shade[k]).calls == count[k]);
      CHECK(of(r.stats, shade[k]).cycles == shade_cycles[k]);
    }
    CHECK(count[0] > 0);
    CHECK(count[1] > 0);
    CHECK(count[3] > 0);
    CHECK(of(r.stats, DspPath::Composite).calls == composites);
    CHECK(of(r.stats, DspPath::Composite).cycles == composite_cycles);
  }
}

TEST_CASE("DSP cost: stats.json's routines, four processors: messages to the ring and from it, busy their sum",
          "[machine][ray_tracing_processor][dsp_cost]") {
  const simulation::RunResult r = simulation::run(
      scenario::load(std::string(DIV2A_SOURCE_DIR) + "/scenarios/small_test.json", {"volume.clen=32", "view.pixels=24"}));
  REQUIRE(r.ok());
  CHECK(r.stats["dsp_cost_model"] == "counted");
  std::uint64_t to_ring = 0;
  for (const auto& d : r.stats["dsps"]) {
    const auto& routines = d["routines"];
    double sum = 0;
    int terms = 0;
    for (const auto& [name, routine] : routines.items()) {
      sum += routine["ms"].get<double>();
      ++terms;
    }
    // Each figure is rounded to 6 significant digits: the sum within half a unit of each term's last.
    CHECK(std::abs(sum - d["beyond_end_ms"].get<double>() - d["busy_ms"].get<double>()) <= 0.5e-5 * (terms + 2) * sum);
    CHECK(routines["message"]["paths"]["to_ring"]["calls"] == d["messages_sent"]);
    CHECK(routines["unpack"]["calls"] == d["messages_received"]);
    CHECK(routines["message"]["paths"]["to_ring"]["cycles"].get<std::uint64_t>() == 66 * d["messages_sent"].get<std::uint64_t>());
    CHECK(routines["unpack"]["cycles"].get<std::uint64_t>() == 25 * d["messages_received"].get<std::uint64_t>());
    to_ring += d["messages_sent"].get<std::uint64_t>();
    // The next subcube along a ray is a neighbour's: owner() differs by one (mod p).
    CHECK_FALSE(routines["message"]["paths"].contains("own_subcube"));
  }
  CHECK(to_ring > 0);
}

TEST_CASE("DSP cost: dsp.grade sets the data sheet's cycle and port rate, a cycle given beside it must be the grade's",
          "[machine][ray_tracing_processor][dsp_cost][keys]") {
  const std::string small = std::string(DIV2A_SOURCE_DIR) + "/scenarios/small_test.json";
  // SPRS038: 'C40-40 / -50 / -60 at 50 / 40 / 33 ns; their ports 16 / 20 / 24 Mbyte/s (machine_params.hpp).
  const std::pair<const char*, std::pair<double, double>> grades[] = {{"40", {50, 16e6}}, {"50", {40, 20e6}}, {"60", {33, 24e6}}};
  for (const auto& [g, want] : grades) {
    INFO("grade " << g);
    const scenario::Scenario sc = scenario::load(small, {std::string("dsp.grade=\"") + g + "\""});
    CHECK(sc.machine.dsp.cycle_ns == want.first);
    CHECK(sc.machine.link.bytes_per_second == want.second);
    // A link rate given stands (a what-if beyond the part), and the grade's own cycle may be given too.
    const scenario::Scenario given = scenario::load(small, {std::string("dsp.grade=\"") + g + "\"", "link.bytes_per_second=5e7",
                                                            "dsp.cycle_ns=" + std::to_string(want.first)});
    CHECK(given.machine.link.bytes_per_second == 5e7);
    CHECK(given.machine.dsp.cycle_ns == want.first);
  }
  // None: the cycle and the link as they were.
  const scenario::Scenario none = scenario::load(small, {});
  CHECK(none.machine.dsp.grade == 0);
  CHECK(none.machine.dsp.cycle_ns == 50);
  CHECK(none.machine.link.bytes_per_second == 20e6);
  CHECK_THROWS_WITH(scenario::load(small, {"dsp.grade=\"60\"", "dsp.cycle_ns=50"}),
                    Catch::Contains("dsp.cycle_ns: must be 33 with dsp.grade 60"));
  CHECK_THROWS_WITH(scenario::load(small, {"dsp.grade=\"70\""}), Catch::Contains("dsp.grade"));
}
