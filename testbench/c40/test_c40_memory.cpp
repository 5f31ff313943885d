// Where code, data and messages live (docs/c40.md): the listings' code words are what the machine
// counts as on-chip code, and a listing run with its code and data in external memory takes its
// on-chip count plus each fetch and each data access times its memory's wait states: the
// additivity that lets the machine charge counted + fetches * w(code) + data_accesses * w(data)
// per path, computed once, instead of running the simulator per point.
#include <catch2/catch.hpp>

#include <filesystem>

#include "machine/ray_tracing_processor/dsp_routines.hpp"
#include "testbench/c40/shading_harness.hpp"

using namespace div2a;
using namespace div2a::c40;
using namespace div2a::c40::test;

TEST_CASE("the listings' code words are dsp_routines.hpp's kDspCodeWords", "[c40][memory]") {
  std::size_t words = 0;
  int listings = 0;
  for (const auto& e : std::filesystem::directory_iterator(listing_dir()))
    if (e.path().extension() == ".words") {
      words += load_program(e.path().string()).words.size();
      ++listings;
    }
  CHECK(listings >= 8);
  CHECK(words == static_cast<std::size_t>(machine::kDspCodeWords));
}

TEST_CASE("shade's specular path with code and data in external memory: counted + fetches w(code) + data w(data)",
          "[c40][memory]") {
  const Program shade = load_program(listing_dir() + "/shade.words");
  // The record, table and output on the local bus, the stack too (SP above them).
  constexpr std::uint32_t kRec = kLocal, kTab = kLocal + 0x20, kOutput = kLocal + 0x40;
  // The specular path by hand (shade.words): fetches: the 29 instructions at 0-1ch (RPTS fetches
  // its MPYF once), RPTBD, its three slots, the block of 7 three times (21), the last STF and RETSU
  // = 56. Data accesses: the record's and table's operands up to 1ch (16, NOP *++ar0(5)'s read
  // among them), the block's FLOAT || STF (2) and MPYF *+ar1(3) (1) three times (9), the last STF,
  // RETSU's pop = 27.
  const machine::DspPathInfo& in = machine::info(machine::DspPath::ShadeSpecular);
  REQUIRE(in.fetches == 56);
  REQUIRE(in.data_accesses == 27);
  for (int w_code : {0, 1, 3})
    for (int w_data : {0, 2, 5}) {
      INFO("code wait states " << w_code << ", data wait states " << w_data);
      Simulator sim = make_simulator(w_data, 0, w_code);
      sim.load(shade);
      sim.set_int(SP, static_cast<std::int32_t>(kLocal + 0x300));
      render::RenderParams params;
      params.lut = render::default_lut();
      // The shading table as write_table lays it out, here in local memory.
      const auto& s = params.shading;
      for (std::uint32_t i = 0; i < 3; ++i)
        sim.store_float(kTab + i, static_cast<float>(-static_cast<double>(s.light[i]) / 32767.0));
      sim.store_float(kTab + 3, static_cast<float>(1.0 / 255.0));
      sim.store_float(kTab + 4, s.ambient);
      sim.store_float(kTab + 5, s.diffuse);
      sim.word(kTab + 6) = 3;  // log2(16) - 1
      sim.store_float(kTab + 7, static_cast<float>(1.0 / s.surface_gradient));
      // A lit point with a highlight: the normal against the light (n.l > 0 with the sign folded in).
      const std::int32_t rec[10] = {900, -20000, -20000, -20000, 800, 100, 150, 200, 128, 200};
      for (std::uint32_t i = 0; i < 10; ++i) sim.word(kRec + i) = static_cast<std::uint32_t>(rec[i]);
      sim.set_int(AR0, static_cast<std::int32_t>(kRec));
      sim.set_int(AR1, static_cast<std::int32_t>(kTab));
      sim.set_int(AR2, static_cast<std::int32_t>(kOutput));
      const RunStats r = sim.run(shade.label("shade"), 2000);
      REQUIRE(sim.executions(shade.label("shade_specular")) == 1);
      CHECK(r.fetches == static_cast<std::uint64_t>(in.fetches));
      CHECK(r.in("local").data_accesses == static_cast<std::uint64_t>(in.data_accesses));
      CHECK(r.cycles == static_cast<std::uint64_t>(in.counted + in.fetches * w_code + in.data_accesses * w_data));
    }
}

TEST_CASE("read_record's point path with code and data in external memory: the same sum beside its port accesses",
          "[c40][memory]") {
  const Program prog = load_program(listing_dir() + "/read_record.words");
  constexpr std::uint32_t kRec = kLocal, kPort = kGlobal;  // the record on the local bus, P1 on the global
  constexpr int kPortWaitStates = 1;
  const machine::DspPathInfo& in = machine::info(machine::DspPath::ReadRecordPoint);
  for (int w_code : {0, 1, 3})
    for (int w_data : {0, 2, 5}) {
      INFO("code wait states " << w_code << ", data wait states " << w_data);
      Simulator sim = make_simulator(w_data, kPortWaitStates, w_code);
      sim.load(prog);
      sim.set_int(SP, static_cast<std::int32_t>(kLocal + 0x300));
      for (std::uint32_t i = 0; i < 0x20; ++i) sim.word(kPort + i) = 0x00120034u + i;
      sim.set_int(R1, static_cast<std::int32_t>(0x80000000u | 0x123u));  // valid, value 0x123, no flags: a point
      sim.set_int(R0, 0);
      sim.set_int(AR0, static_cast<std::int32_t>(kPort));
      sim.set_int(AR1, static_cast<std::int32_t>(kRec));
      const RunStats r = sim.run(prog.label("read_record"), 500);
      CHECK(r.in("global").data_accesses == static_cast<std::uint64_t>(in.accesses));
      CHECK(r.fetches == static_cast<std::uint64_t>(in.fetches));
      CHECK(r.in("local").data_accesses == static_cast<std::uint64_t>(in.data_accesses));
      // The port's accesses: their instruction's cycle and wait states (the machine's PortAccess).
      CHECK(r.cycles == static_cast<std::uint64_t>(in.counted + in.accesses * (1 + kPortWaitStates) + in.fetches * w_code +
                                                   in.data_accesses * w_data));
    }
}
