// VCD waveforms of the voxel processor: GTKWave's converter reads them, the window limits them,
// and tracing changes neither results nor cycles.
#include <catch2/catch.hpp>

#include <unistd.h>

#include <cstdlib>
#include <fstream>
#include <iterator>
#include <map>
#include <sstream>
#include <string>

#include "testbench/vp_harness.hpp"
#include "voxel_processor/control_vector.hpp"
#include "volume/generators.hpp"

using namespace div2a;

namespace {
vp::VoxelProcessorParams params() {
  vp::VoxelProcessorParams p;
  p.memory.clen = 32;
  p.memory.p = 2;
  p.memory.ilv = 1;
  p.processor = 0;
  return p;
}
std::string temp_path(const std::string& name) {
  const char* dir = std::getenv("TMPDIR");
  return std::string(dir ? dir : "/tmp") + "/div2a_test_" + std::to_string(::getpid()) + "_" + name;
}
}  // namespace

TEST_CASE("a VCD window of the pipeline: readable by vcd2fst, bounded, and free of side effects", "[vp][vcd]") {
  const Volume vol = make_smooth_volume(32, 3);
  std::vector<Instruction> program = vptest::load_program(vol);
  vptest::fresh_simcontext();
  vp::VoxelProcessor probe("probe", params());
  const auto mixed = vptest::random_program(probe.geometry(), 4, 3000);
  program.insert(program.end(), mixed.begin(), mixed.end());

  vptest::fresh_simcontext();
  vp::VoxelProcessor plain("vp", params());
  const auto a = vptest::drive(plain, program);

  vptest::fresh_simcontext();
  vp::VoxelProcessor traced("vp", params());
  const std::string vcd = temp_path("window.vcd");
  const std::uint64_t first = 32768 + 100, last = 32768 + 1099;  // 1000 cycles of the mixed part
  traced.enable_tracing(vcd, first, last);
  const auto b = vptest::drive(traced, program);
  const std::uint64_t bytes = traced.finish_tracing();

  CHECK(a.cycles == b.cycles);
  CHECK(a.records == b.records);
  CHECK(bytes > 1000);
  std::ifstream in(vcd);
  REQUIRE(in.good());
  std::string line;
  std::uint64_t stamps = 0, lo = ~0ull, hi = 0;
  bool has_cv = false;
  while (std::getline(in, line)) {
    if (line.rfind("#", 0) == 0) {
      const std::uint64_t ps = std::stoull(line.substr(1));
      lo = std::min(lo, ps);
      hi = std::max(hi, ps);
      ++stamps;
    }
    has_cv |= line.find("stage13_cv") != std::string::npos;
  }
  CHECK(has_cv);
  CHECK(stamps == 2 * (last - first + 1));  // a rising and a falling clock edge per cycle
  CHECK(lo == first * 25000);
  CHECK(hi == last * 25000 + 12500);
  const std::string fst = vcd + ".fst";
  const int rc = std::system(("vcd2fst " + vcd + " " + fst + " > /dev/null 2>&1").c_str());
  CHECK(rc == 0);
  std::ifstream f(fst, std::ios::binary | std::ios::ate);
  CHECK(f.good());
  CHECK(f.tellg() > 0);
  std::remove(vcd.c_str());
  std::remove(fst.c_str());
}

TEST_CASE("tracing to a file that cannot be opened is a clear error", "[vp][vcd]") {
  vptest::fresh_simcontext();
  vp::VoxelProcessor m("vp", params());
  CHECK_THROWS_WITH(m.enable_tracing("/nonexistent-dir/x.vcd"), "/nonexistent-dir/x.vcd: cannot open for writing");
}

namespace {
// The changes of a VCD file: for each variable (scope.name), its value from each time on.
struct Waves {
  std::map<std::string, std::map<std::uint64_t, std::uint64_t>> changes;
  // The value of `var` during [ps, next change).
  std::uint64_t at(const std::string& var, std::uint64_t ps) const {
    const auto& c = changes.at(var);
    auto it = c.upper_bound(ps);
    return it == c.begin() ? 0 : std::prev(it)->second;
  }
  bool changes_at(const std::string& var, std::uint64_t ps) const {
    const auto& c = changes.at(var);
    return c.count(ps) != 0;
  }
};
Waves read_vcd(const std::string& path) {
  Waves w;
  std::ifstream in(path);
  std::map<std::string, std::string> name_of;  // id -> scope.name
  std::vector<std::string> scope;
  std::string line;
  std::uint64_t now = 0;
  while (std::getline(in, line)) {
    std::istringstream s(line);
    std::string tok;
    s >> tok;
    if (tok == "$scope") {
      std::string kind, name;
      s >> kind >> name;
      scope.push_back(name);
    } else if (tok == "$upscope") {
      scope.pop_back();
    } else if (tok == "$var") {
      std::string type, id, name;
      int width;
      s >> type >> width >> id >> name;
      name_of[id] = (scope.empty() ? "" : scope.back() + ".") + name;
    } else if (!tok.empty() && tok[0] == '#') {
      now = std::stoull(tok.substr(1));
    } else if (!tok.empty() && tok[0] == 'b') {
      std::string id;
      s >> id;
      w.changes[name_of.at(id)][now] = std::stoull(tok.substr(1), nullptr, 2);
    } else if (!tok.empty() && (tok[0] == '0' || tok[0] == '1') && name_of.count(tok.substr(1))) {
      w.changes[name_of.at(tok.substr(1))][now] = static_cast<std::uint64_t>(tok[0] - '0');
    }
  }
  return w;
}
}  // namespace

TEST_CASE("the waveform shows each access in stage k exactly k - 1 cycles after stage 1, and a held cycle as the one before",
          "[vp][vcd]") {
  vptest::fresh_simcontext();
  vp::VoxelProcessorParams p = params();
  p.result_fifo_depth = 1;  // the second record holds the pipeline until the first is read
  vp::VoxelProcessor m("vp", p);
  m.store_volume(make_smooth_volume(32, 3));
  std::vector<vp::IssueEvent> issues;
  m.set_issue_log(&issues);
  const std::uint64_t c0 = m.cycle();
  const std::string vcd = temp_path("stages.vcd");
  m.enable_tracing(vcd, c0, c0 + 199);
  m.run(5);  // idle cycles first: the cycle before the first issue is in the window
  Instruction r;
  r.op = Opcode::Resample;
  r.point = FixedPoint3{make_coord(5, 1024), make_coord(6, 2048), make_coord(7, 3072)};
  REQUIRE(m.push(r));
  r.point = FixedPoint3{make_coord(6, 1024), make_coord(6, 2048), make_coord(7, 3072)};
  REQUIRE(m.push(r));
  m.run(60);  // the second record waits at stage 38 behind the first: held cycles
  const std::uint64_t held = m.hold_cycles();
  m.flush();
  m.run(60);
  m.finish_tracing();
  REQUIRE(issues.size() == 2);
  REQUIRE(held > 0);
  const Waves w = read_vcd(vcd);
  const std::uint64_t period = 25000;
  auto chip = [](int k) { return std::string(k <= 4 ? "address_generator" : "voxel_interpolator"); };
  auto stage_var = [&](int k) { return chip(k) + ".stage" + std::to_string(k) + "_valid"; };
  auto cv_var = [&](int k) { return chip(k) + ".stage" + std::to_string(k) + "_cv"; };
  auto si_var = [](int k) { return "segment_interpolator.stage" + std::to_string(k) + "_cv"; };
  // The first access (never held: it is in the FIFO before the second reaches stage 38).
  const std::uint64_t i0 = issues[0].cycle;
  REQUIRE(i0 == c0 + 5);
  REQUIRE(issues[1].cycle == i0 + 1);
  // Its vector: valid, first access, a record, multiplexor select = parities of the octet base
  // (5, 6, 7): z.y.x = 1.0.1.
  const auto has = [](std::uint64_t bits, vp::ControlVector::Field f) { return (bits >> f) & 1; };
  for (int k = 1; k <= 38; ++k) {
    INFO("stage " << k);
    const std::uint64_t at = (i0 + k - 1) * period;
    CHECK(w.at(stage_var(k), at) == 1);
    CHECK(w.at(stage_var(k), (i0 + k - 2) * period) == 0);  // nothing was issued the cycle before
    const std::uint64_t cv = w.at(cv_var(k), at);
    CHECK(has(cv, vp::ControlVector::kValid) == 1);
    CHECK(has(cv, vp::ControlVector::kFirst) == 1);
    CHECK(has(cv, vp::ControlVector::kRecord) == 1);
    CHECK(((cv >> vp::ControlVector::kMuxSelect) & 7) == 5);
    CHECK(has(cv, vp::ControlVector::kError) == 0);
    if (k >= 5 && k <= 7) CHECK(w.at(si_var(k), at) == cv);  // the SI's copy, the same vector
  }
  // Held cycles: the hold wire is up, and no stage's control vector or valid bit changes at
  // their edge (the registers hold).
  int held_seen = 0;
  for (std::uint64_t c = c0; c < c0 + 120; ++c) {
    if (w.at("voxel_processor.hold", c * period) != 1) continue;
    ++held_seen;
    for (int k = 1; k <= 38; ++k) {
      INFO("held cycle " << c << " stage " << k);
      CHECK_FALSE(w.changes_at(stage_var(k), c * period));
      CHECK_FALSE(w.changes_at(cv_var(k), c * period));
      if (k >= 5 && k <= 7) CHECK_FALSE(w.changes_at(si_var(k), c * period));
    }
  }
  CHECK(held_seen == static_cast<int>(held));
  std::remove(vcd.c_str());
}
