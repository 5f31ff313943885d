// Loading done once per process (models/simulation/load_cache.hpp): a run that reuses the voxel
// memories an earlier run of the process loaded gives the same bytes as one that loads them itself:
// frame, stats.json, trace.json, the VCD, and every bank's words and access counts; in a sweep, the
// parent's loading reaches every child. Only the same volume and geometry reuse.
#include <catch2/catch.hpp>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <thread>

#include "scenario/scenario.hpp"
#include "simulation/load_cache.hpp"
#include "simulation/simulation.hpp"
#include "simulation/sweep.hpp"
#include "testbench/nifti_files.hpp"
#include "testbench/temp_files.hpp"

using namespace div2a;
namespace fs = std::filesystem;

namespace {
const std::string kSmall = DIV2A_SOURCE_DIR "/scenarios/small_test.json";

using testbench::slurp;
// The test's temporary directories: /tmp/div2a_load_cache_XXXXXX.
struct TempDir : testbench::TempDir {
  TempDir() : testbench::TempDir("div2a_load_cache") {}
};

// Everything a run leaves that loading could touch: its files, and each bank's words and counts
// after the frame (the load's writes are not in stats.json: the energy model counts the frame's).
struct Outcome {
  simulation::RunResult result;
  std::vector<std::string> files;
  std::vector<std::string> banks;  // per processor and bank: its words, reads and writes
};

Outcome run(const fs::path& dir, const std::vector<std::string>& sets) {
  std::vector<std::string> all = {"view.pixels=20", "trace.vcd=true", "trace.events=true", "trace.processors=[1, 2]",
                                  "trace.vcd_cycles=3000"};
  all.insert(all.end(), sets.begin(), sets.end());
  simulation::RunOptions o;
  o.out = dir.string();
  Outcome out;
  o.inspect = [&](const machine::Div2aMachine& m) {
    for (int i = 0; i < m.geometry().p; ++i)
      for (int b = 0; b < kBankCount; ++b) {
        const vp::SramBank& bank = m.image_processor(i).voxel_processor.bank(b);
        const std::vector<std::uint8_t> words = bank.copy_words();
        out.banks.push_back(std::string(words.begin(), words.end()) + "/" + std::to_string(bank.reads()) + "/" +
                            std::to_string(bank.writes()));
      }
  };
  out.result = simulation::run(scenario::load(kSmall, all), o);
  for (const char* f : {"frame.exr", "frame.png", "stats.json", "trace.json", "vp1.vcd", "vp2.vcd"}) {
    REQUIRE(fs::exists(dir / f));
    out.files.push_back(slurp(dir / f));
  }
  return out;
}

void same(const Outcome& a, const Outcome& b) {
  REQUIRE(a.files.size() == b.files.size());
  for (std::size_t k = 0; k < a.files.size(); ++k) CHECK(a.files[k] == b.files[k]);
  CHECK(a.result.image.rgba == b.result.image.rgba);
  CHECK(a.banks == b.banks);
  CHECK(a.result.frame.load_cycles == b.result.frame.load_cycles);
  CHECK(a.result.frame.load_time == b.result.frame.load_time);
  CHECK(a.result.frame.broadcast_bursts == b.result.frame.broadcast_bursts);
}
}  // namespace

TEST_CASE("loading done once: a process that has not asked to keep loadings keeps nothing (div2a run, bench_frame)",
          "[simulation][load_cache]") {
  simulation::clear_load_cache();
  simulation::keep_loadings(false);
  const scenario::Scenario base = scenario::load(kSmall, {"view.pixels=12"});
  CHECK(!simulation::run(base).loading_reused);
  CHECK(!simulation::run(base).loading_reused);
  CHECK(simulation::load_cache_counts().kept == 0);
  CHECK(simulation::load_cache_counts().reused == 0);
}

TEST_CASE("loading done once: later runs of the same banks reuse them, with the same bytes as loading",
          "[simulation][load_cache]") {
  TempDir t;
  simulation::clear_load_cache();
  simulation::keep_loadings(true);
  // References: each run loads for itself.
  const Outcome x0 = run(t.path / "x0", {"view.azimuth_deg=10", "machine.reuse_loading=false"});
  const Outcome y0 = run(t.path / "y0", {"view.azimuth_deg=70", "render.early_termination=false", "machine.reuse_loading=false"});
  CHECK(simulation::load_cache_counts().kept == 0);
  REQUIRE(x0.result.ok());
  REQUIRE(y0.result.ok());
  CHECK(!x0.result.loading_reused);
  CHECK(x0.files[2] != y0.files[2]);  // the two views differ: the comparisons below can tell them apart

  // With reuse: the first loads and keeps, the next ones with the same volume and geometry reuse.
  const Outcome x1 = run(t.path / "x1", {"view.azimuth_deg=10"});
  CHECK(!x1.result.loading_reused);
  const Outcome y1 = run(t.path / "y1", {"view.azimuth_deg=70", "render.early_termination=false"});
  CHECK(y1.result.loading_reused);
  const Outcome x2 = run(t.path / "x2", {"view.azimuth_deg=10"});
  CHECK(x2.result.loading_reused);
  CHECK(simulation::load_cache_counts().kept == 1);
  CHECK(simulation::load_cache_counts().reused == 2);
  same(x0, x1);
  same(y0, y1);
  same(x0, x2);
  // The banks checked word by word against the golden addressing after a reused loading.
  const simulation::RunResult checked = simulation::run(scenario::load(kSmall, {"view.pixels=12", "checks.memory=true"}));
  CHECK(checked.loading_reused);
  CHECK(checked.check.memory_checked);
  CHECK(checked.check.memory_words_wrong == 0);
  CHECK(checked.check.memory_words_checked > 0);
  CHECK(checked.ok());
}

namespace {
// Each bank's array, processor by processor (the address of its storage).
std::vector<const std::uint8_t*> bank_storage(const machine::Div2aMachine& m) {
  std::vector<const std::uint8_t*> v;
  for (int i = 0; i < m.geometry().p; ++i)
    for (int b = 0; b < kBankCount; ++b) v.push_back(m.image_processor(i).voxel_processor.bank(b).storage());
  return v;
}
bool all_null(const std::vector<const std::uint8_t*>& v) {
  return std::all_of(v.begin(), v.end(), [](const std::uint8_t* a) { return a == nullptr; });
}
}  // namespace

TEST_CASE("loading done once: the kept loading is the machine's own bank arrays, moved into the cache and back, never a copy",
          "[simulation][load_cache]") {
  // A copy would hold every bank twice at the peak: 100 MB more at the paper's size.
  simulation::clear_load_cache();
  simulation::keep_loadings(true);
  const scenario::Scenario sc = scenario::load(kSmall, {"view.pixels=12"});
  std::vector<const std::uint8_t*> in_frame, kept_in_frame;
  simulation::RunOptions o;
  o.inspect = [&](const machine::Div2aMachine& m) {
    in_frame = bank_storage(m);
    kept_in_frame = simulation::kept_loading_storage();
  };
  CHECK(!simulation::run(sc, o).loading_reused);
  REQUIRE(in_frame.size() == 4 * kBankCount);
  CHECK(std::none_of(in_frame.begin(), in_frame.end(), [](const std::uint8_t* a) { return a == nullptr; }));
  CHECK(kept_in_frame.size() == in_frame.size());
  CHECK(all_null(kept_in_frame));  // while the frame runs, the arrays are the machine's alone
  const std::vector<const std::uint8_t*> first = in_frame;
  CHECK(simulation::kept_loading_storage() == first);  // after it, the cache's: the same arrays
  for (int run = 0; run < 2; ++run) {
    INFO("reusing run " << run);
    in_frame.clear();
    CHECK(simulation::run(sc, o).loading_reused);
    CHECK(in_frame == first);  // the next machine's banks have them
    CHECK(all_null(kept_in_frame));
    CHECK(simulation::kept_loading_storage() == first);  // and give them back
  }
  CHECK(simulation::load_cache_counts().kept == 1);
  CHECK(simulation::load_cache_counts().reused == 2);
  simulation::clear_load_cache();
  simulation::keep_loadings(false);
}

TEST_CASE("loading done once: banks written after their loading (an SRAM bit flip) are not kept", "[simulation][load_cache]") {
  // The loading is kept from the banks as the frame leaves them: a fault that wrote one would
  // hand its flipped word to every later run of the volume.
  simulation::clear_load_cache();
  simulation::keep_loadings(true);
  const scenario::Scenario base = scenario::load(kSmall, {"view.pixels=12"});
  simulation::Prepared flipped = simulation::prepare(base);
  flipped.machine.faults.sram_bit_flip.on = true;
  flipped.machine.faults.sram_bit_flip.processor = 2;
  flipped.machine.faults.sram_bit_flip.voxel = {48, 41, 38};
  flipped.machine.faults.sram_bit_flip.bit = 11;
  flipped.machine.checks.memory = true;
  const scenario::Scenario checked = scenario::load(kSmall, {"view.pixels=12", "checks.memory=true"});

  CHECK(!simulation::run(base).loading_reused);
  REQUIRE(!simulation::kept_loading_storage().empty());
  const simulation::RunResult f = simulation::run(flipped);  // takes the kept loading, then flips a word of it
  CHECK(f.loading_reused);
  CHECK(f.faults_injected.size() == 1);
  CHECK(f.check.memory_words_wrong == 1);
  CHECK(simulation::kept_loading_storage().empty());
  const simulation::RunResult after = simulation::run(checked);
  CHECK(!after.loading_reused);  // loaded anew, whole
  CHECK(after.check.memory_checked);
  CHECK(after.check.memory_words_wrong == 0);
  CHECK(after.ok());
  CHECK(simulation::run(checked).loading_reused);  // and that loading kept

  // A fault on a loading of its own: not kept either.
  simulation::clear_load_cache();
  CHECK(!simulation::run(flipped).loading_reused);
  CHECK(simulation::kept_loading_storage().empty());
  CHECK(simulation::load_cache_counts().kept == 0);
  CHECK(!simulation::run(base).loading_reused);
  simulation::clear_load_cache();
  simulation::keep_loadings(false);
}

TEST_CASE("loading done once: only the same volume and geometry reuse, and only the fast evaluation",
          "[simulation][load_cache]") {
  simulation::clear_load_cache();
  simulation::keep_loadings(true);
  const scenario::Scenario base = scenario::load(kSmall, {"view.pixels=12"});
  CHECK(!simulation::run(base).loading_reused);
  CHECK(simulation::run(base).loading_reused);
  // One voxel different: the banks would differ, so the volume is loaded (and kept instead).
  simulation::Prepared changed = simulation::prepare(base);
  const std::size_t k = changed.volume.index({30, 31, 32});
  changed.volume.value[k] = static_cast<VoxelValue>(changed.volume.value[k] ^ 1);
  const simulation::RunResult c = simulation::run(changed);
  CHECK(!c.loading_reused);
  CHECK(c.ok());
  CHECK(simulation::load_cache_counts().kept == 2);
  // The same values, one segment number different (a classification of its own): loaded too, and
  // the frame is the one of a loading of its own.
  simulation::Prepared segments = simulation::prepare(base);
  REQUIRE(segments.volume.segment.size() == segments.volume.value.size());
  for (auto& g : segments.volume.segment)
    g = static_cast<decltype(segments.volume.segment)::value_type>(g == 1 ? 2 : g == 2 ? 1 : g);
  REQUIRE(segments.volume.segment != simulation::prepare(base).volume.segment);
  REQUIRE(segments.volume.value == simulation::prepare(base).volume.value);
  CHECK(!simulation::run(base).loading_reused);  // the base kept again (the changed volume was)
  CHECK(!simulation::run(segments).loading_reused);
  CHECK(simulation::load_cache_counts().kept == 4);
  // Another seed, another p or ilv, another clen: loaded.
  CHECK(!simulation::run(scenario::load(kSmall, {"view.pixels=12", "machine.ilv=1"})).loading_reused);
  CHECK(!simulation::run(scenario::load(kSmall, {"view.pixels=12", "machine.p=2", "machine.ilv=1"})).loading_reused);
  CHECK(!simulation::run(scenario::load(kSmall, {"view.pixels=12", "volume.clen=32", "machine.p=2", "machine.ilv=1"}))
             .loading_reused);
  // A generated volume is made once for its kind, seed and clen, the same as made anew.
  const auto volume = [](const std::vector<std::string>& sets) {
    return simulation::prepare(scenario::load(kSmall, sets)).volume;
  };
  const Volume r1 = volume({"volume.kind=\"random\"", "volume.seed=1"}), r2 = volume({"volume.kind=\"random\"", "volume.seed=2"});
  CHECK(r1.value != r2.value);
  CHECK(volume({"volume.kind=\"random\"", "volume.seed=1"}).value == r1.value);
  const Volume made = volume({"volume.kind=\"random\"", "volume.seed=1", "machine.reuse_loading=false"});
  CHECK(made.value == r1.value);
  CHECK(made.segment == r1.segment);
  CHECK(volume({"volume.kind=\"random\"", "volume.seed=1", "volume.clen=32", "machine.p=2", "machine.ilv=1"}).clen == 32);
  CHECK(volume({"volume.kind=\"sphere\""}).value != r1.value);
  // The per-cycle evaluation loads through the stages: it never reuses, and the next fast run does.
  CHECK(!simulation::run(scenario::load(kSmall, {"view.pixels=8", "voxel_processor.evaluation=\"per_cycle\""})).loading_reused);
  CHECK(!simulation::run(base).loading_reused);
  CHECK(simulation::run(base).loading_reused);
}

TEST_CASE("loading done once: a sweep's points reuse the parent's loading, with the same bytes",
          "[simulation][load_cache][sweep]") {
  TempDir t;
  simulation::clear_load_cache();
  const auto write = [&](const std::string& name, bool reuse) {
    fs::create_directories(t.path / name);
    const fs::path f = t.path / name / "s.json";
    std::ofstream(f) << R"({"name": "reuse", "volume": {"kind": "head", "clen": 64},
      "machine": {"p": 4, "ilv": 2, "reuse_loading": )"
                     << (reuse ? "true" : "false") << R"(}, "view": {"pixels": 16},
      "sweep": {"view.azimuth_deg": [10, 50, 130], "render.previewing": [true, false]}})";
    return f.string();
  };
  simulation::SweepOptions o;
  o.jobs = 2;
  o.out = (t.path / "on" / "out").string();
  const simulation::SweepResult on = simulation::sweep(write("on", true), o);
  CHECK(simulation::load_cache_counts().kept == 1);  // one loading for the six points, made before the first fork
  o.out = (t.path / "off" / "out").string();
  const simulation::SweepResult off = simulation::sweep(write("off", false), o);
  CHECK(simulation::load_cache_counts().kept == 1);
  REQUIRE(on.rows.size() == 6);
  REQUIRE(off.rows.size() == 6);
  CHECK(on.failed == 0);
  CHECK(off.failed == 0);
  CHECK(slurp(on.csv) == slurp(off.csv));
  const std::string said = "the voxel memories an earlier run of this process loaded for the same volume reused";
  for (int i = 0; i < 6; ++i) {
    const std::string run = "run" + std::to_string(i);
    const std::string a = slurp(t.path / "on" / "out" / run / "stats.json"),
                      b = slurp(t.path / "off" / "out" / run / "stats.json");
    CHECK(!a.empty());
    CHECK(a == b);
    CHECK(slurp(t.path / "on" / "out" / (run + ".log")).find(said) != std::string::npos);
    CHECK(slurp(t.path / "off" / "out" / (run + ".log")).find(said) == std::string::npos);
  }
}

TEST_CASE("loading done once: a NIfTI file is read once while it stays the same file, again when it changes",
          "[simulation][load_cache]") {
  simulation::clear_load_cache();
  TempDir t;
  simulation::keep_loadings(true);
  const std::string path = (t.path / "v.nii").string();
  testbench::write(path, testbench::nifti(5, 4, 3, 4, false, [](std::size_t i) { return static_cast<double>(i); }));
  const Samples a = simulation::nifti_samples(path, true);
  REQUIRE(a.nx == 5);
  REQUIRE(a.values.size() == 60);
  CHECK(a.values[59] == 59.0);
  CHECK(simulation::load_cache_counts().nifti_reused == 0);
  const Samples b = simulation::nifti_samples(path, true);
  CHECK(simulation::load_cache_counts().nifti_reused == 1);
  CHECK(b.values == a.values);
  CHECK(simulation::nifti_samples(path, false).values == a.values);  // not reusing: read, not counted
  CHECK(simulation::load_cache_counts().nifti_reused == 1);
  simulation::keep_loadings(false);  // a process that keeps nothing reads every time
  CHECK(simulation::nifti_samples(path, true).values == a.values);
  CHECK(simulation::load_cache_counts().nifti_reused == 1);
  simulation::keep_loadings(true);
  // The same size, other samples, written later: the identity (modification time, or the inode of a
  // new file) differs, so it is read again.
  const std::string tmp = path + ".new";
  testbench::write(tmp, testbench::nifti(5, 4, 3, 4, false, [](std::size_t i) { return static_cast<double>(100 - i); }));
  fs::rename(tmp, path);
  const Samples c = simulation::nifti_samples(path, true);
  CHECK(simulation::load_cache_counts().nifti_reused == 1);
  CHECK(c.values[0] == 100.0);
  // Two files kept (a volume and its labels): both reused, each its own.
  const std::string labels = (t.path / "l.nii").string();
  testbench::write(labels, testbench::nifti(5, 4, 3, 2, false, [](std::size_t i) { return static_cast<double>(i % 3); }));
  const Samples l = simulation::nifti_samples(labels, true);
  CHECK(simulation::nifti_samples(path, true).values == c.values);
  CHECK(simulation::nifti_samples(labels, true).values == l.values);
  CHECK(simulation::load_cache_counts().nifti_reused == 3);
  // A missing file is read_nifti's error, not a kept copy.
  fs::remove(path);
  CHECK_THROWS_WITH(simulation::nifti_samples(path, true), Catch::Contains("cannot open"));
  simulation::clear_load_cache();
}

TEST_CASE("loading done once: one NIfTI file under two classifications is two loadings, each frame its own",
          "[simulation][load_cache]") {
  // The same file, the same values: only the segment numbers differ. A reuse keyed on the values
  // alone would render the second with the first's banks (24 pixels wrong in the Python session
  // that found it).
  TempDir t;
  const std::string path = (t.path / "v.nii").string();
  testbench::write(path, testbench::nifti(20, 20, 20, 4, false, [](std::size_t i) {
                     const long x = static_cast<long>(i % 20) - 10, y = static_cast<long>(i / 20 % 20) - 10,
                                z = static_cast<long>(i / 400) - 10;
                     return x * x + y * y + z * z < 64 ? 3000.0 : x * x + y * y + z * z < 90 ? 1200.0 : 0.0;
                   }));
  const auto make = [&](const std::string& edges) {
    return scenario::load_text(R"({"volume": {"kind": "nifti", "file": ")" + path + R"(", "classify": )" + edges +
                                   R"(}, "machine": {"p": 2, "ilv": 1}, "view": {"pixels": 8}})",
                               "nifti twice");
  };
  const auto frame = [&](const std::string& edges) {  // loaded for itself: nothing kept before
    simulation::clear_load_cache();
    simulation::keep_loadings(true);
    return simulation::run(make(edges)).image.rgba;
  };
  const auto a_alone = frame("[1000, 2000]"), b_alone = frame("[2000, 2500]");
  REQUIRE(a_alone != b_alone);  // the two classifications give two frames
  simulation::clear_load_cache();
  simulation::keep_loadings(true);
  const simulation::RunResult a = simulation::run(make("[1000, 2000]"));
  const simulation::RunResult b = simulation::run(make("[2000, 2500]"));
  CHECK(!b.loading_reused);
  CHECK(a.image.rgba == a_alone);
  CHECK(b.image.rgba == b_alone);
  CHECK(b.ok());
  simulation::clear_load_cache();
  simulation::keep_loadings(false);
}

TEST_CASE("a stop asked while the volume is made or the machine loads ends the run within 0.2 s, keeping nothing cut short",
          "[simulation][load_cache][stop]") {
  // The paper's volume (256^3, 16 processors): making it and loading it take most of a second
  // each, which a stop must not wait for. Few pixels: the golden frame takes no time.
  simulation::clear_load_cache();
  simulation::keep_loadings(true);
  const scenario::Scenario sc = scenario::load(DIV2A_SOURCE_DIR "/scenarios/paper_machine.json", {"view.pixels=8"});
  using Clock = std::chrono::steady_clock;
  std::atomic<bool> stop{false};
  Clock::time_point asked{};
  simulation::RunOptions o;
  o.stop = [&] { return stop.load(); };

  SECTION("while the machine loads (the volume's broadcast, after elaboration)") {
#if defined(__SANITIZE_ADDRESS__)
    // Interrupted is thrown on the main thread right after the loading's sc_start: ASan, which does
    // not see SystemC's coroutine stack switches (QuickThreads), then unwinds with a wrong stack top
    // and reports a stack overflow it warns may be false (google/sanitizers issue 189). The plain
    // build runs this section.
    WARN("skipped under AddressSanitizer: an exception after sc_start confuses its stack bounds");
#else
    o.phase = [&](simulation::Phase p) {
      if (p != simulation::Phase::Load) return;
      asked = Clock::now();
      stop = true;
    };
    CHECK_THROWS_AS(simulation::run(sc, o), simulation::Interrupted);
    CHECK(std::chrono::duration<double>(Clock::now() - asked).count() < 0.2);
    CHECK(simulation::load_cache_counts().kept == 0);  // the half loading is not kept
    const simulation::RunResult next = simulation::run(sc);
    CHECK(!next.loading_reused);
    CHECK(next.ok());
#endif
  }
  SECTION("while the volume is made") {
    std::thread asker([&] {
      std::this_thread::sleep_for(std::chrono::milliseconds(20));
      asked = Clock::now();
      stop = true;
    });
    CHECK_THROWS_AS(simulation::run(sc, o), simulation::Interrupted);
    const Clock::time_point ended = Clock::now();
    asker.join();  // it asked before the run could end
    CHECK(std::chrono::duration<double>(ended - asked).count() < 0.2);
    CHECK(simulation::run(sc).ok());  // the volume made again, whole
  }
  simulation::keep_loadings(false);
}
