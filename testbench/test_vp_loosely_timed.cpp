// The loosely-timed voxel processor (evaluation level 3, docs/scheduler.md "Evaluation levels")
// against the fast cycle-exact one (level 2): the records must be the same; the time, which
// level 3 takes from the paper's blocking formulas and the documented latencies instead of the
// stages, is measured against level 2 and held within its bound, on random instruction streams
// with reader holds (every record's cycle) and on small frames (the frame time, the components'
// busy times, the image). Level 3 shares the golden's arithmetic, so its records are evidence of
// the golden's, not of the hardware's; its time is what these tests hold.
#include <catch2/catch.hpp>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <random>
#include <stdexcept>
#include <string>
#include <vector>

#include "scenario/scenario.hpp"
#include "simulation/simulation.hpp"
#include "testbench/temp_files.hpp"
#include "testbench/vp_harness.hpp"
#include "volume/generators.hpp"

using namespace div2a;

namespace {

vp::VoxelProcessorParams params(int clen, int p, int ilv, vp::Evaluation e, int result_fifo, int instruction_fifo) {
  vp::VoxelProcessorParams q = vptest::params(clen, p, ilv, 0);
  q.evaluation = e;
  q.result_fifo_depth = result_fifo;
  q.instruction_fifo_depth = instruction_fifo;
  return q;
}

struct Stream {
  std::vector<ResultRecord> records;
  std::vector<std::uint64_t> read_at;  // the cycle each record was read (from the stream's start)
  std::vector<vp::IssueEvent> issues;
  std::uint64_t cycles = 0;
  vp::VoxelProcessorStats stats;
};

// One evaluation on its own: push what the FIFO takes, read with a reader whose willingness is a
// function of the cycle alone (so both levels meet the same reader at the same cycle), until the
// program is done and the FIFOs are empty.
Stream run_stream(vp::Evaluation e, int clen, int p, int ilv, int result_fifo, int instruction_fifo,
                  const std::vector<Instruction>& program, const Volume& vol, std::uint32_t seed) {
  vptest::fresh_simcontext();
  vp::VoxelProcessor v("vp", params(clen, p, ilv, e, result_fifo, instruction_fifo));
  REQUIRE(v.evaluation() == e);
  v.store_volume(vol);
  while (!v.idle()) v.step();
  v.reset_statistics();
  Stream s;
  v.set_issue_log(&s.issues);
  const std::uint64_t start = v.cycle();
  std::size_t next = 0;
  const std::uint64_t limit = 60 * program.size() + 3000000;
  while (v.cycle() - start < limit) {
    while (next < program.size() && v.push(program[next])) ++next;
    if (next == program.size() && v.idle() && v.result_count() == 0) break;
    const std::uint64_t c = v.cycle() - start;
    // The reader's mood changes every 256 cycles: from every cycle to never (then the pipeline holds).
    const std::uint32_t mood = (static_cast<std::uint32_t>(c >> 8) * 2654435761u + seed) >> 24;  // 0..255
    const bool reads = mood < 64 || (mood < 192 && ((c * 40503u + seed) >> 4) % 256 < mood - 64);
    if (reads && v.result_count() > 0) {
      s.records.push_back(v.result_head());
      s.read_at.push_back(c);
      v.flush();
    }
    v.step();
  }
  REQUIRE(next == program.size());
  s.cycles = v.cycle() - start;
  s.stats = v.statistics();
  for (vp::IssueEvent& i : s.issues) i.cycle -= start;
  return s;
}

}  // namespace

TEST_CASE("loosely timed: the fast evaluation's records, and every record read in the same cycle, on random streams "
          "with reader holds",
          "[vp][loosely_timed]") {
  struct Config {
    int clen, p, ilv, result_fifo, instruction_fifo;
    std::size_t instructions;
  };
  // p 1 to 8, result FIFOs from 1 entry (every record meets a full FIFO) to 30, instruction FIFOs 1 and 8.
  const std::vector<Config> configs = {
      {32, 1, 1, 30, 8, 1500}, {32, 2, 1, 4, 8, 2500}, {64, 4, 2, 30, 8, 3000}, {64, 8, 1, 1, 2, 2500}, {32, 4, 1, 8, 1, 2000}};
  std::size_t records = 0, holds = 0, cycles = 0;
  for (std::size_t k = 0; k < configs.size(); ++k) {
    const Config& c = configs[k];
    const std::uint32_t seed = 4242u + static_cast<std::uint32_t>(k);
    const Volume vol = make_random_volume(c.clen, seed);
    const Geometry g = make_geometry(VoxelProcessorConfig{c.clen, c.p, c.ilv});
    const std::vector<Instruction> program = vptest::random_program(g, seed + 1, c.instructions);
    const Stream fast = run_stream(vp::Evaluation::Fast, c.clen, c.p, c.ilv, c.result_fifo, c.instruction_fifo, program, vol, seed);
    const Stream lt =
        run_stream(vp::Evaluation::LooselyTimed, c.clen, c.p, c.ilv, c.result_fifo, c.instruction_fifo, program, vol, seed);
    INFO("configuration " << k << ": clen " << c.clen << ", p " << c.p << ", ilv " << c.ilv << ", result FIFO "
                          << c.result_fifo << ", instruction FIFO " << c.instruction_fifo);
    REQUIRE(fast.records.size() == lt.records.size());
    REQUIRE(fast.records.size() > c.instructions / 2);
    for (std::size_t i = 0; i < fast.records.size(); ++i) {
      INFO("record " << i);
      REQUIRE(fast.records[i] == lt.records[i]);
      REQUIRE(fast.read_at[i] == lt.read_at[i]);
    }
    REQUIRE(fast.issues.size() == lt.issues.size());
    for (std::size_t i = 0; i < fast.issues.size(); ++i) {
      INFO("instruction " << i);
      REQUIRE(fast.issues[i].op == lt.issues[i].op);
      REQUIRE(fast.issues[i].cycle == lt.issues[i].cycle);
    }
    CHECK(fast.cycles == lt.cycles);
    // The statistics: the same cycles by cause, except one. The fast evaluation's controller
    // stays busy for a cycle after a search or trace has seen its stop when no instruction
    // waits, and counts it under within_instruction; it is not a blocking cycle (a waiting
    // instruction would issue in it, as the equal issue cycles above show), and level 3, which
    // knows only blocking cycles, counts it as idle. The blocking cycles are the same.
    CHECK(fast.stats.cycles() == lt.stats.cycles());
    CHECK(fast.stats.issuing == lt.stats.issuing);
    CHECK(lt.stats.within_instruction == 0);
    CHECK(fast.stats.instruction_fifo_empty + fast.stats.within_instruction == lt.stats.instruction_fifo_empty);
    CHECK(fast.stats.result_fifo_full == lt.stats.result_fifo_full);
    CHECK(fast.stats.instructions == lt.stats.instructions);
    CHECK(fast.stats.records == lt.stats.records);
    CHECK(fast.stats.result_fifo_fill == lt.stats.result_fifo_fill);
    records += fast.records.size();
    holds += fast.stats.result_fifo_full;
    cycles += fast.cycles;
  }
  std::printf("loosely timed, random streams: %zu records, %zu cycles, %zu of them held: the same as the fast evaluation\n",
              records, cycles, holds);
  CHECK(holds > 1000);  // the streams do meet full result FIFOs
}

TEST_CASE("loosely timed: segments the point counter ends (a zero increment) take the fast evaluation's cycles",
          "[vp][loosely_timed]") {
  // 3.8 has no such case; the counter stops the segment at its 65536th point (docs/scheduler.md).
  const Volume vol = make_random_volume(32, 5);
  for (const Opcode op : {Opcode::Search, Opcode::Trace1, Opcode::Trace2}) {
    Instruction in;
    in.op = op;
    in.point = FixedPoint3{5 * kCoordOne + 100, 6 * kCoordOne, 7 * kCoordOne};  // inside processor 0's subcube (p 1)
    in.increment = FixedPoint3{0, 0, 0};
    Instruction th;  // a threshold no value exceeds, so that the search runs to the counter
    th.op = Opcode::LoadThreshold;
    th.value = kValueMax;
    const std::vector<Instruction> program = {th, in, in};
    const Stream fast = run_stream(vp::Evaluation::Fast, 32, 1, 1, 30, 8, program, vol, 1);
    const Stream lt = run_stream(vp::Evaluation::LooselyTimed, 32, 1, 1, 30, 8, program, vol, 1);
    INFO("opcode " << static_cast<int>(op));
    REQUIRE(fast.records.size() == lt.records.size());
    REQUIRE((fast.records.back().flags & kFlagCountLimit) != 0);
    CHECK(fast.records == lt.records);
    CHECK(fast.read_at == lt.read_at);
    REQUIRE(fast.issues.size() == 3);
    REQUIRE(lt.issues.size() == 3);
    CHECK(fast.issues[2].cycle == lt.issues[2].cycle);
    CHECK(fast.cycles == lt.cycles);
  }
}

TEST_CASE("loosely timed: what needs stages, banks or controllers is refused, naming it", "[vp][loosely_timed]") {
  vptest::fresh_simcontext();
  vp::VoxelProcessor v("vp", params(32, 2, 1, vp::Evaluation::LooselyTimed, 30, 8));
  int bank = 0;
  std::uint32_t address = 0;
  CHECK_THROWS_WITH(v.inject_sram_bit_flip({1, 2, 3}, 0, bank, address), Catch::Contains("an SRAM bit flip at the loosely-timed"));
  CHECK_THROWS_WITH(v.inject_controller_upset(0, 10, 0), Catch::Contains("a controller upset at the loosely-timed"));
  CHECK_THROWS_WITH(v.inject_stuck_result_fifo(10), Catch::Contains("a stuck result FIFO at the loosely-timed"));
  CHECK_THROWS_WITH(v.set_lockstep_check(true), Catch::Contains("the lockstep check at the loosely-timed"));
  CHECK_THROWS_WITH(v.threshold(), Catch::Contains("a peek at the threshold register at the loosely-timed"));
  CHECK_THROWS_WITH(v.bank_word(0, 0), Catch::Contains("a peek at the banks at the loosely-timed"));
  CHECK_THROWS_WITH(v.bank(0).peek_value(0), Catch::Contains("without storage"));
  CHECK_THROWS_WITH(v.enable_tracing("/nonexistent/x.vcd"), Catch::Contains("a waveform at the loosely-timed"));
  CHECK_NOTHROW(v.set_lockstep_check(false));
}

namespace {
struct Measured {
  sc_core::sc_time frame_time;
  double frame_ms = 0, vp_busy_ms = 0, dsp_busy_ms = 0, link_busy_ms = 0, energy_mj = 0;
  bool identical = false, each_pixel_once = false;
};
Measured measure(scenario::Scenario sc, vp::Evaluation e) {
  sc.machine.vp_evaluation = e;
  if (e == vp::Evaluation::LooselyTimed) sc.machine.checks.lockstep = false;
  const simulation::RunResult r = simulation::run(sc);
  Measured m;
  m.frame_time = r.frame.frame_time;
  m.frame_ms = r.frame.frame_time.to_seconds() * 1e3;
  m.identical = r.check.bit_identical;
  m.each_pixel_once = r.check.each_pixel_once;
  const double period = sc.machine.vp_clock_period_ns * 1e-6;
  for (const vp::VoxelProcessorStats& v : r.frame.vp)
    m.vp_busy_ms = std::max(m.vp_busy_ms, static_cast<double>(v.issuing) * period);  // blocking cycles (above)
  for (const auto& d : r.stats["dsps"]) m.dsp_busy_ms = std::max(m.dsp_busy_ms, d["busy_ms"].get<double>());
  for (const auto& l : r.stats["links"])
    for (const auto& d : l["directions"]) m.link_busy_ms = std::max(m.link_busy_ms, d["busy_ms"].get<double>());
  m.energy_mj = r.stats["energy_per_frame_mj"].get<double>();
  return m;
}
double relative(double a, double b) { return b == 0 ? (a == 0 ? 0 : 1) : std::fabs(a - b) / b; }
}  // namespace

TEST_CASE("loosely timed: small frames within 1 % of the fast evaluation's frame time and busy times (measured: "
          "equal), bit-identical",
          "[machine][loosely_timed]") {
  const std::string small = DIV2A_SOURCE_DIR "/scenarios/small_test.json";
  // The DSP-bound machine of the paper scaled down; several rays in flight; interrupts; a machine
  // the voxel processors bound (fast DSPs and links, a 1-entry result FIFO that holds).
  const std::vector<std::vector<std::string>> variants = {
      {"view.pixels=32"},
      {"view.pixels=24", "machine.p=8", "machine.ilv=1", "volume.clen=64"},
      {"view.pixels=24", "dsp.rays_in_flight=4", "dsp.result_reading=\"interrupt\""},
      {"view.pixels=24", "machine.p=2", "machine.ilv=1", "volume.clen=32", "dsp.rays_in_flight=8", "dsp.result_reading=\"dma\""},
      {"view.pixels=24", "dsp.speed_factor=16", "link.bytes_per_second=2e8", "voxel_processor.result_fifo_depth=1",
       "dsp.rays_in_flight=4"},
  };
  double worst = 0;
  for (const std::vector<std::string>& overrides : variants) {
    const scenario::Scenario sc = scenario::load(small, overrides);
    const Measured fast = measure(sc, vp::Evaluation::Fast), lt = measure(sc, vp::Evaluation::LooselyTimed);
    std::string name;
    for (const std::string& o : overrides) name += o + " ";
    INFO(name << ": frame " << fast.frame_ms << " ms (fast) against " << lt.frame_ms << " ms (loosely timed)");
    REQUIRE(fast.identical);
    REQUIRE(lt.identical);
    REQUIRE(lt.each_pixel_once);
    const double e = relative(lt.frame_ms, fast.frame_ms);
    worst = std::max(worst, e);
    CHECK(e <= 0.01);  // the issue's bound
    // What is measured: the same frame time to the picosecond. The DSP-bound frames hide a record
    // late by a cycle (planted: only the last frame moved, by 0.03 %), so the bound alone would
    // let such an error through.
    CHECK(lt.frame_time == fast.frame_time);
    CHECK(relative(lt.vp_busy_ms, fast.vp_busy_ms) <= 0.01);
    CHECK(relative(lt.dsp_busy_ms, fast.dsp_busy_ms) <= 0.01);
    CHECK(relative(lt.link_busy_ms, fast.link_busy_ms) <= 0.01);
    CHECK(relative(lt.energy_mj, fast.energy_mj) <= 0.01);
    std::printf("loosely timed %s: frame %.6f ms against %.6f ms (error %.4f %%)\n", name.c_str(), lt.frame_ms,
                fast.frame_ms, 100 * e);
  }
  std::printf("loosely timed, small frames: largest frame-time error %.4f %%\n", 100 * worst);
}

TEST_CASE("loosely timed: the transaction trace is the fast evaluation's, byte for byte", "[machine][loosely_timed]") {
  // Each instruction from its first access in stage 1 to its closing record (docs/traces.md):
  // level 3 makes the same events from its own issue and record cycles.
  const testbench::TempDir t("div2a_lt_trace");
  const std::string small = DIV2A_SOURCE_DIR "/scenarios/small_test.json";
  std::vector<std::string> trace;
  for (const char* e : {"\"fast\"", "\"loosely_timed\""}) {
    scenario::Scenario sc = scenario::load(small, {"view.pixels=24", "trace.events=true", "dsp.rays_in_flight=4",
                                                   std::string("voxel_processor.evaluation=") + e, "checks.lockstep=false"});
    simulation::RunOptions o;
    o.out = (t.path / e).string();
    const simulation::RunResult r = simulation::run(sc, o);
    REQUIRE(r.ok());
    trace.push_back(testbench::slurp(t.path / e / "trace.json"));
  }
  REQUIRE(trace[0].size() > 10000);
  CHECK(trace[0].find("\"trace1\"") != std::string::npos);
  CHECK(trace[0] == trace[1]);
}
