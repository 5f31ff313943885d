// VCD waveforms of the voxel processor: GTKWave's converter reads them, the window limits them,
// and tracing changes neither results nor cycles.
#include <catch2/catch.hpp>

#include <unistd.h>

#include <cstdlib>
#include <fstream>
#include <sstream>
#include <string>

#include "testbench/vp_harness.hpp"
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
