// The poll listing (models/machine/ray_tracing_processor/c40/poll.asm): RESULT_VALUE read until
// its valid bit (31) is set, as the machine's DSP polls. The register is an input FIFO here: k
// words without the valid bit, then the record's. Cycles by hand with the port's wait states.
#include <catch2/catch.hpp>

#include <random>

#include "machine/ray_tracing_processor/dsp_routines.hpp"
#include "testbench/c40/c40_harness.hpp"

using namespace div2a::c40;
using namespace div2a::c40::test;

namespace {

constexpr std::uint32_t kResultValue = kGlobal + 0x34 / 4;  // P1 on the global bus

struct Run {
  bool ok = true;
  std::uint64_t cycles = 0;
  RunStats stats;
};

Run poll_once(const Program& prog, int empty_polls, int wait_states, std::mt19937& rng, std::uint32_t patch = ~0u) {
  Simulator sim = make_simulator(0, wait_states);
  sim.load(prog);
  if (patch != ~0u) sim.word(patch) = 0x0c800000u;  // NOP
  sim.add_input_fifo(kResultValue);
  for (int i = 0; i < empty_polls; ++i) sim.push_input(kResultValue, static_cast<std::uint32_t>(rng()) & 0x7fffffffu);
  const std::uint32_t record = static_cast<std::uint32_t>(rng()) | 0x80000000u;
  sim.push_input(kResultValue, record);
  Run r;
  try {
    sim.set_int(AR0, static_cast<std::int32_t>(kGlobal));
    r.stats = sim.run(prog.label("poll"), 1000);
    r.cycles = r.stats.cycles;
    r.ok = static_cast<std::uint32_t>(sim.get_int(R1)) == record && sim.input_left(kResultValue) == 0;
  } catch (const std::exception&) {
    r.ok = false;
  }
  return r;
}

}  // namespace

TEST_CASE("poll listing: one load and one branch a poll", "[c40][differential]") {
  const Program prog = load_program(listing_dir() + "/poll.words");
  std::mt19937 rng(8);
  for (int w : {0, 1, 3})
    for (int k : {0, 1, 2, 7, 50}) {
      const Run r = poll_once(prog, k, w, rng);
      INFO("empty polls " << k << ", wait states " << w);
      REQUIRE(r.ok);
      // each poll: ldi 1 + w, bge 4 (taken or not); then retsu 4: (k + 1) (5 + w) + 4
      CHECK(r.cycles == static_cast<std::uint64_t>((k + 1) * (5 + w) + 4));
      // The machine's charge (dsp_routines.hpp): the RETS once, each poll its branch and its
      // access (1 + w cycles here).
      const div2a::machine::DspPathInfo &once = div2a::machine::info(div2a::machine::DspPath::PollCallReturn),
                                        &each = div2a::machine::info(div2a::machine::DspPath::Poll);
      CHECK(r.cycles == static_cast<std::uint64_t>(once.counted + (k + 1) * (each.counted + each.accesses * (1 + w))));
      // Fetches: ldi and bge a poll, retsu once: 2 (k + 1) + 1; data: RETS's pop only (the
      // loads are P1's, on the global bus: k + 1 of them).
      CHECK(r.stats.fetches == static_cast<std::uint64_t>(2 * (k + 1) + 1));
      CHECK(own_memory_accesses(r.stats) == 1);
      CHECK(r.stats.in("global").data_accesses == static_cast<std::uint64_t>(k + 1));
      CHECK(r.stats.fetches == static_cast<std::uint64_t>(once.fetches + (k + 1) * each.fetches));
      CHECK(own_memory_accesses(r.stats) == static_cast<std::uint64_t>(once.data_accesses + (k + 1) * each.data_accesses));
    }
}

TEST_CASE("any one instruction of poll.asm dropped fails its test", "[c40][differential]") {
  const Program prog = load_program(listing_dir() + "/poll.words");
  std::mt19937 rng(9);
  for (const auto& [address, word] : prog.words) {
    if (word == 0x78800000u) continue;  // RETSU
    INFO("instruction at " << address << ": " << prog.objdump_text.at(address));
    CHECK_FALSE(poll_once(prog, 3, 1, rng, address).ok);
  }
}
