// The simulation API (models/simulation/): a run of a scenario as a library call, several runs in
// one process with nothing leaking from one to the next, results written only when complete, and
// the one-line errors of bad input.
#include <catch2/catch.hpp>

#include <sys/resource.h>

#include <algorithm>
#include <csignal>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <sstream>

#include "golden/golden_renderer.hpp"
#include "scenario/scenario.hpp"
#include "simulation/simulation.hpp"
#include "simulation/sweep.hpp"
#include "testbench/temp_files.hpp"

using namespace div2a;
namespace fs = std::filesystem;

namespace {
const std::string kSmall = DIV2A_SOURCE_DIR "/scenarios/small_test.json";

using testbench::slurp;
// The test's temporary directories: /tmp/div2a_sim_XXXXXX.
struct TempDir : testbench::TempDir {
  TempDir() : testbench::TempDir("div2a_sim") {}
};

// Two scenarios that differ in everything a run keeps state for: volume, p, ilv, view, speed-ups,
// FIFO depths, bus arbitration, a fault and its diagnosis.
scenario::Scenario scenario_a() { return scenario::load(kSmall, {"view.pixels=20"}); }
scenario::Scenario scenario_b() {
  return scenario::load(kSmall, {"volume.kind=\"sphere\"", "volume.clen=32", "machine.p=2", "machine.ilv=1", "view.pixels=16",
                                 "view.perspective=false", "render.early_termination=false",
                                 "voxel_processor.result_fifo_depth=3", "bus.arbitration=\"round-robin\""});
}

// What run_command printed on stdout and stderr for small_test with `sets`, and its exit status
// (the printed text passes through files in t).
struct Printed {
  int rc = 0;
  std::string out, err;
};
Printed run_printed(const TempDir& t, const std::vector<std::string>& sets, const simulation::RunCommandOptions& o) {
  const fs::path out = t.path / "o.txt", err = t.path / "e.txt";
  std::FILE* fo = std::fopen(out.c_str(), "w");
  std::FILE* fe = std::fopen(err.c_str(), "w");
  const int rc = simulation::run_command(kSmall, sets, o, fo, fe);
  std::fclose(fo);
  std::fclose(fe);
  return {rc, slurp(out), slurp(err)};
}
}  // namespace

TEST_CASE("simulation: a run returns the frame, its statistics and the golden comparison", "[simulation]") {
  const scenario::Scenario sc = scenario_a();
  const simulation::RunResult r = simulation::run(sc);
  CHECK(r.ok());
  CHECK(r.check.bit_identical);
  CHECK(r.check.values_differing == 0);
  CHECK(r.image.width == 20);
  CHECK(r.image.rgba.size() == 20u * 20u * 4u);
  CHECK(r.written.empty());  // no out: no files
  // The image is the golden renderer's, computed apart from the run.
  const simulation::Prepared pr = simulation::prepare(sc);
  const Image want = golden::render(pr.volume, pr.machine.render);
  CHECK(r.image.rgba == want.rgba);
  CHECK(r.stats["p"] == 4);
  CHECK(r.stats["frame_ms"].get<double>() > 0);
  CHECK(r.stats["bit_identical_to_golden"] == true);
}

TEST_CASE("simulation: several runs in one process are independent (no state leaks between them)", "[simulation]") {
  TempDir t;
  simulation::RunOptions o;
  o.out = (t.path / "a1").string();
  const simulation::RunResult a1 = simulation::run(scenario_a(), o);
  o.out = (t.path / "b").string();
  const simulation::RunResult b = simulation::run(scenario_b(), o);
  o.out = (t.path / "a2").string();
  const simulation::RunResult a2 = simulation::run(scenario_a(), o);
  REQUIRE(a1.ok());
  REQUIRE(b.ok());
  REQUIRE(a2.ok());
  // The same scenario before and after another gives the same bytes.
  for (const char* f : {"stats.json", "frame.exr", "frame.png"}) CHECK(slurp(t.path / "a1" / f) == slurp(t.path / "a2" / f));
  CHECK(a1.stats.dump() == a2.stats.dump());
  CHECK(a1.stats.dump() != b.stats.dump());
  CHECK(b.stats["p"] == 2);
}

TEST_CASE("simulation: files are written into DIR only when the run completes", "[simulation]") {
  // The refusals come first: under AddressSanitizer an exception thrown after a SystemC run in the
  // same process trips a false stack-buffer-overflow (the coroutine stacks confuse its stack
  // bookkeeping, google/sanitizers#189), and ctest runs each test case in its own process.
  TempDir t;
  simulation::RunOptions o;
  // A run that fails before it simulates leaves neither DIR nor a staging directory.
  o.out = (t.path / "failed").string();
  scenario::Scenario bad = scenario_a();
  bad.volume.kind = "nifti";
  bad.volume.file = (t.path / "missing.nii").string();
  CHECK_THROWS_WITH(simulation::run(bad, o), Catch::Contains("missing.nii: cannot open"));
  for (const auto& e : fs::directory_iterator(t.path)) CHECK(e.path().filename().string().rfind("failed", 0) != 0);
  // An output directory that cannot be made is refused before any work.
  o.out = "/nonexistent-dir/x";
  CHECK_THROWS_WITH(simulation::run(scenario_a(), o), "--out: the directory /nonexistent-dir does not exist or is not writable");
  o.out = (t.path / "out").string();
  const simulation::RunResult r = simulation::run(scenario_a(), o);
  CHECK(r.written == std::vector<std::string>{"frame.exr", "frame.png", "stats.json", "scenario.json"});
  CHECK(fs::exists(t.path / "out" / "stats.json"));
  CHECK(slurp(t.path / "out" / "stats.json") == r.stats.dump(2) + "\n");
}

TEST_CASE("simulation: waveforms need an output directory", "[simulation]") {
  const scenario::Scenario sc = scenario::load(kSmall, {"view.pixels=8", "trace.vcd=true"});
  CHECK_THROWS_WITH(simulation::run(sc), Catch::Contains("trace.vcd: the waveforms need an output directory"));
}

TEST_CASE("simulation: the phases are reported in order, the inputs checked before `started`", "[simulation]") {
  std::vector<simulation::Phase> seen;
  int started = 0;
  simulation::RunOptions o;
  o.started = [&](const simulation::Prepared& p) {
    ++started;
    CHECK(seen.empty());
    CHECK(p.geometry.p == 4);
  };
  o.phase = [&](simulation::Phase p) { seen.push_back(p); };
  std::uint64_t last_done = 0, total = 0;
  o.pixels = [&](std::uint64_t done, std::uint64_t all) {
    CHECK(done >= last_done);
    last_done = done;
    total = all;
  };
  simulation::run(scenario_a(), o);
  CHECK(started == 1);
  using P = simulation::Phase;
  CHECK(seen == std::vector<P>{P::Golden, P::Elaborate, P::Load, P::Frame, P::Outputs});
  CHECK(total == 400);
}

TEST_CASE("simulation: scenarios from JSON text carry their name into the one-line errors", "[simulation]") {
  CHECK(scenario::load_text("{}", "(defaults)").machine.vp.memory.p == 16);
  CHECK_THROWS_WITH(scenario::load_text("{\"machine\": {\"p\": 3}}", "(scenario dict)"),
                    "(scenario dict): machine.p: must be a power of two from 1 to 128 (got 3)");
  CHECK_THROWS_WITH(scenario::load_text("  ", "(scenario dict)"), Catch::StartsWith("(scenario dict): empty"));
  CHECK_THROWS_WITH(scenario::load_text("[1]", "(scenario dict)"), Catch::Contains("(top level): must be an object"));
}

TEST_CASE("simulation: run_command prints what div2a run prints and returns its exit status", "[simulation]") {
  TempDir t;
  simulation::RunCommandOptions o;
  o.out = (t.path / "run").string();
  // The refusal first (see "files are written into DIR only when the run completes").
  const Printed refused = run_printed(t, {"machine.p=3"}, o);
  CHECK(refused.rc == 2);
  const Printed ran = run_printed(t, {"view.pixels=12"}, o);
  CHECK(ran.rc == 0);
  const std::string text = refused.out + ran.out, errors = refused.err + ran.err;
  CHECK(text.rfind("DIV2A machine: 64^3 head, p 4, ilv 2 (sclen 8), 12x12 pixels", 0) == 0);
  CHECK(text.find("image: bit-identical to the golden renderer") != std::string::npos);
  CHECK(text.find("wrote " + o.out + "/: frame.exr, frame.png, stats.json") != std::string::npos);
  CHECK(errors == "div2a: " + kSmall + ": machine.p: must be a power of two from 1 to 128 (got 3)\n");
}

TEST_CASE("simulation: a DSP too slow for SystemC's time range is refused in one line, exit 2, nothing written", "[simulation]") {
  // Each key inside its range: a 1 ms DSP cycle and a million cycles a task make small_test's frame
  // pass 2^64 ps, where SystemC's time wraps without a word (it ended in an internal E549 from a
  // port access "in the model's past"). The DSP stops at half of the range, before its own time can
  // wrap, and the run names the keys.
  TempDir t;
  simulation::RunCommandOptions o;
  o.out = (t.path / "run").string();
  const std::vector<std::string> slow = {
      "dsp.cycle_ns=10000",           "dsp.speed_factor=0.01",        "dsp.cost_model=\"estimated\"", "dsp.shade_cycles=1000000",
      "dsp.ray_setup_cycles=1000000", "dsp.composite_cycles=1000000", "dsp.message_cycles=1000000",   "view.pixels=96"};
  const Printed refused = run_printed(t, slow, o);
  CHECK(refused.rc == 2);
  CHECK(refused.err == "div2a: " + kSmall +
                           ": dsp.cycle_ns: the frame's simulated time passed 107 days, half of what SystemC's time can count, "
                           "with a DSP cycle of 1e+06 ns (dsp.cycle_ns 10000 / dsp.speed_factor 0.01) and the dsp.*_cycles "
                           "given: too slow a DSP to simulate (the paper's frame is 0.6 s)\n");
  CHECK_FALSE(fs::exists(o.out));
  // The same DSP 1000 times faster: a frame of 15 hours, which runs (1000 times it, 619 days, would not fit).
  std::vector<std::string> faster = slow;
  faster[1] = "dsp.speed_factor=10";
  CHECK(simulation::run(scenario::load(kSmall, faster)).frame.complete);
}

TEST_CASE(
    "simulation: a waveform write that fails inside the simulation is one line with its cause, exit 2, nothing "
    "written",
    "[simulation][vcd]") {
  // The VCD is written from inside the simulation's processes, where an exception becomes
  // SystemC's multi-line "(E549) uncaught exception" report. A file size limit makes the write
  // fail as a full disk does (EFBIG instead of ENOSPC), without a disk to fill.
#if defined(__SANITIZE_ADDRESS__)
  // The run's error is thrown right after its sc_start: AddressSanitizer, which does not see
  // SystemC's coroutine stack switches, then reports a stack overflow it warns may be false
  // (google/sanitizers issue 189). The plain build runs this test.
  WARN("skipped under AddressSanitizer: an exception after sc_start confuses its stack bounds");
  return;
#endif
  TempDir t;
  simulation::RunCommandOptions o;
  o.out = (t.path / "run").string();
  rlimit saved{};
  REQUIRE(getrlimit(RLIMIT_FSIZE, &saved) == 0);
  const auto old_handler = std::signal(SIGXFSZ, SIG_IGN);  // the write fails instead of ending the process
  rlimit small = saved;
  small.rlim_cur = 64 * 1024;  // above every file but the waveform
  REQUIRE(setrlimit(RLIMIT_FSIZE, &small) == 0);
  const Printed failed = run_printed(
      t, {"view.pixels=12", "trace.vcd=true", "trace.processors=[0]", "trace.vcd_cycles=100000", "trace.format=\"vcd\""}, o);
  setrlimit(RLIMIT_FSIZE, &saved);
  std::signal(SIGXFSZ, old_handler);
  const std::string& errors = failed.err;
  CHECK(failed.rc == 2);
  CHECK(errors.find("vp0.vcd: write failed (File too large)\n") != std::string::npos);
  CHECK(std::count(errors.begin(), errors.end(), '\n') == 1);
  CHECK(errors.find("E549") == std::string::npos);
  CHECK_FALSE(fs::exists(o.out));
  for (const auto& e : fs::directory_iterator(t.path)) CHECK(e.path().filename().string().find(".part") == std::string::npos);
}
