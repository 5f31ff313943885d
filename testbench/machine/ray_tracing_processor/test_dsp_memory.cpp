// Where the DSP's code, data and messages live (docs/c40.md, "Where code, data and messages
// live"): each path is charged its listing's count plus its fetches and data accesses (the CALL's
// fetch and push included) times the wait states of the memory they go to, and the ray messages
// beyond what on-chip RAM holds wait in external memory, where the software pays the wait states
// of each word it writes there or reads from there. The figures are worked out by hand from
// dsp_routines.hpp's counts.
#include <catch2/catch.hpp>

#include <cstdint>
#include <string>

#include "scenario/scenario.hpp"
#include "simulation/simulation.hpp"
#include "testbench/machine/ray_tracing_processor/rtp_harness.hpp"
#include "volume/generators.hpp"

using namespace div2a;
using machine::DspPath;

namespace {

machine::MachineParams one_processor(int clen, int pixels) {
  machine::MachineParams mp;
  mp.vp.memory.clen = clen;
  mp.vp.memory.p = 1;
  mp.vp.memory.ilv = 1;
  mp.render.view.width = mp.render.view.height = pixels;
  mp.render.lut = render::default_lut();
  mp.dsp.cost_model = machine::DspCostModelKind::Counted;
  return mp;
}

const machine::ImageProcessorStats::PathCount& of(const machine::ImageProcessorStats& s, DspPath p) {
  return s.paths[static_cast<std::size_t>(p)];
}

std::uint64_t per_call(const machine::ImageProcessorStats& s, DspPath p) {
  const auto& c = of(s, p);
  REQUIRE(c.calls > 0);
  CHECK(c.cycles % c.calls == 0);
  return c.cycles / c.calls;
}

}  // namespace

TEST_CASE("DSP memory: the messages on-chip RAM holds, derived from what code and data leave of it",
          "[machine][ray_tracing_processor][dsp_memory]") {
  machine::DspCostModel d;
  // 2048 words less the code (797), the data (115), one segment's slot (12) and the stack (32):
  // 1092 words, 84 messages of 13 (12 words and a place in the inbox's ring).
  CHECK(d.on_chip_words_used() == 797 + 115 + 12 + 32);
  CHECK(d.inbox_on_chip_messages() == 84);
  d.rays_in_flight = 8;  // 2048 - 797 - 115 - 96 - 32 = 1008: 77
  CHECK(d.inbox_on_chip_messages() == 77);
  d.code_memory = machine::DspMemory::Local;  // 2048 - 115 - 96 - 32 = 1805: 138
  CHECK(d.inbox_on_chip_messages() == 138);
  d.data_memory = machine::DspMemory::Global;  // all of it: 2048 / 13 = 157
  CHECK(d.inbox_on_chip_messages() == 157);
  d.inbox_on_chip_limit = 3;  // a test's smaller figure
  CHECK(d.inbox_on_chip_messages() == 3);
  // Reading results by DMA adds dma.asm's 73 words of code and 22 of data (its buffer 6, table 2,
  // two 7-word blocks): 2048 - 870 - 137 - 12 - 32 = 997, 76 messages of 13.
  machine::DspCostModel m;
  m.result_reading = machine::ResultReading::Dma;
  CHECK(m.on_chip_words_used() == 870 + 137 + 12 + 32);
  CHECK(m.inbox_on_chip_messages() == 76);
}

TEST_CASE("DSP memory: code on the local bus and data on the global, each path pays its fetches and data accesses",
          "[machine][ray_tracing_processor][dsp_memory]") {
  const Volume head = make_head_phantom(32);
  auto mp = one_processor(32, 16);
  mp.dsp.code_memory = machine::DspMemory::Local;
  mp.dsp.data_memory = machine::DspMemory::Global;
  mp.dsp.local_wait_states = 2;
  mp.dsp.global_wait_states = 3;
  const rtptest::AloneRun r = rtptest::run_alone(head, mp);
  // counted + CALL 4 + (fetches + the CALL's 1) * 2 + (data accesses + the CALL's push 1) * 3:
  CHECK(per_call(r.stats, DspPath::ShadeSpecular) == 65 + 4 + 57 * 2 + 28 * 3);          // 267
  CHECK(per_call(r.stats, DspPath::ShadeTransparent) == 10 + 4 + 8 * 2 + 7 * 3);         // 51
  CHECK(per_call(r.stats, DspPath::Composite) == 21 + 4 + 19 * 2 + 19 * 3);              // 120
  CHECK(per_call(r.stats, DspPath::ReadRecordPoint) == 62 + 4 + 63 * 2 + 15 * 3);        // 237
  CHECK(per_call(r.stats, DspPath::RaySetupParallelHit) == 142 + 4 + 140 * 2 + 48 * 3);  // 570
  CHECK(per_call(r.stats, DspPath::MessageLeaves) == 28 + 4 + 26 * 2 + 10 * 3);          // 114
  CHECK(per_call(r.stats, DspPath::PollCallReturn) == 4 + 4 + 2 * 2 + 2 * 3);            // 18
  CHECK(per_call(r.stats, DspPath::Poll) == 4 + 2 * 2);                                  // not called: its two fetches, no data
  // The port's accesses stay their interface's time.
  const auto& a = of(r.stats, DspPath::PortAccess);
  CHECK(a.time == sc_core::sc_time(50, sc_core::SC_NS) * static_cast<double>(a.calls));
}

TEST_CASE("DSP memory: a tiny frame with room on-chip for 10 messages, the rest in local memory at 3 wait states",
          "[machine][ray_tracing_processor][dsp_memory]") {
  const Volume head = make_head_phantom(32);
  auto mp = one_processor(32, 16);
  mp.dsp.local_wait_states = 3;
  mp.dsp.inbox_on_chip_limit = 10;
  const rtptest::AloneRun r = rtptest::run_alone(head, mp);
  const std::uint64_t rays = r.stats.rays_started;
  REQUIRE(rays > 10);
  // One processor: every message is a ray it initiated (no ring, no neighbour's subcube), all set
  // up before the first segment starts, so the first 10 take the on-chip slots and the rest go
  // external. Each external one: ray set-up's 7 words written (3 wait states each beyond the
  // on-chip store its listing counts), its 12 words read when its segment starts (3 each).
  const std::uint64_t external = rays - 10;
  CHECK(r.stats.inbox_external == external);
  CHECK(r.stats.inbox_peak == rays);
  CHECK(r.stats.inbox_peak_words == 12 * rays);
  CHECK(of(r.stats, DspPath::InboxExternalWrite).calls == 7 * external);
  CHECK(of(r.stats, DspPath::InboxExternalWrite).cycles == 7 * 3 * external);
  CHECK(of(r.stats, DspPath::InboxExternalRead).calls == 12 * external);
  CHECK(of(r.stats, DspPath::InboxExternalRead).cycles == 12 * 3 * external);
  CHECK(of(r.stats, DspPath::InboxExternalRead).time ==
        sc_core::sc_time(50.0 * 36, sc_core::SC_NS) * static_cast<double>(external));
  // With the derived 84 on-chip slots: only the rays beyond 84 go external.
  auto derived = one_processor(32, 16);
  derived.dsp.local_wait_states = 3;
  const rtptest::AloneRun d = rtptest::run_alone(head, derived);
  CHECK(d.stats.rays_started == rays);
  CHECK(d.stats.inbox_external == (rays > 84 ? rays - 84 : 0));
  CHECK(of(d.stats, DspPath::InboxExternalRead).cycles == 36 * d.stats.inbox_external);
}

TEST_CASE("DSP memory: the keys, stats.json's inbox figures", "[machine][ray_tracing_processor][dsp_memory][keys]") {
  const std::string small = std::string(DIV2A_SOURCE_DIR) + "/scenarios/small_test.json";
  const scenario::Scenario sc =
      scenario::load(small, {"dsp.code_memory=\"local\"", "dsp.data_memory=\"global\"", "dsp.inbox_memory=\"global\"",
                             "dsp.local_wait_states=0", "dsp.global_wait_states=4"});
  CHECK(sc.machine.dsp.code_memory == machine::DspMemory::Local);
  CHECK(sc.machine.dsp.data_memory == machine::DspMemory::Global);
  CHECK(sc.machine.dsp.inbox_wait_states() == 4);
  const scenario::Scenario defaults = scenario::load(small, {});
  CHECK(defaults.machine.dsp.code_memory == machine::DspMemory::OnChip);
  CHECK(defaults.machine.dsp.inbox_memory == machine::DspExternalMemory::Local);
  CHECK_THROWS_WITH(scenario::load(small, {"dsp.code_memory=\"rom\""}), Catch::Contains("dsp.code_memory"));
  CHECK_THROWS_WITH(scenario::load(small, {"dsp.inbox_memory=\"on_chip\""}), Catch::Contains("dsp.inbox_memory"));
  CHECK_THROWS_WITH(scenario::load(small, {"dsp.local_wait_states=8"}), Catch::Contains("dsp.local_wait_states"));
  const simulation::RunResult r = simulation::run(scenario::load(small, {"volume.clen=32", "view.pixels=24"}));
  REQUIRE(r.ok());
  for (const auto& d : r.stats["dsps"]) {
    CHECK(d["inbox_peak_words"].get<std::uint64_t>() <= 12 * d["inbox_peak"].get<std::uint64_t>());
    CHECK(d.contains("inbox_external"));
  }
}
