// The final-value listing (models/machine/ray_tracing_processor/c40/final.asm): the five words
// of encode_final (word 0 the pixel, 1-4 r, g, b, a as stored) from a segment's slot in
// message.asm's layout to the bus interface, its stores counted by their wait states, its cycles
// by hand; each instruction dropped in turn is caught.
#include <catch2/catch.hpp>

#include <random>
#include <string>

#include "machine/ray_tracing_processor/dsp_routines.hpp"
#include "testbench/c40/c40_harness.hpp"

using namespace div2a::c40;
using namespace div2a::c40::test;

namespace {

constexpr std::uint32_t kSlot = kRam0 + 0x40, kBus = kGlobal;

bool run_case(const Program& prog, int w, std::mt19937& rng, std::uint64_t& cycles, std::uint32_t patch = ~0u,
              AccessTally* tally = nullptr) {
  Simulator sim = make_simulator(0, w);
  sim.load(prog);
  if (patch != ~0u) sim.word(patch) = 0x0c800000u;  // NOP
  std::uint32_t slot[12];
  for (std::uint32_t i = 0; i < 12; ++i) sim.word(kSlot + i) = slot[i] = static_cast<std::uint32_t>(rng());
  for (std::uint32_t i = 0; i < 6; ++i) sim.word(kBus + i) = 0xdeadbeefu;
  sim.set_int(AR0, static_cast<std::int32_t>(kSlot));
  sim.set_int(AR2, static_cast<std::int32_t>(kBus));
  RunStats s;
  try {
    s = sim.run(prog.label("final"), 100);
  } catch (const std::exception&) {
    return false;
  }
  cycles = s.cycles;
  if (tally) tally->add(s);
  // encode_final: w[0] = m.pixel (message word 10), w[1..4] = the colour words 6..9, bit for bit.
  const std::uint32_t want[5] = {slot[10], slot[6], slot[7], slot[8], slot[9]};
  for (std::uint32_t i = 0; i < 5; ++i)
    if (sim.word(kBus + i) != want[i]) return false;
  return sim.word(kBus + 5) == 0xdeadbeefu && (!w || static_cast<int>(s.wait_state_cycles) == 5 * w);
}

}  // namespace

TEST_CASE("final-value listing: encode_final's five words to the bus", "[c40][differential]") {
  const Program prog = load_program(listing_dir() + "/final.words");
  std::mt19937 rng(71);
  AccessTally tally;
  for (int w : {0, 1, 4})
    for (int i = 0; i < 300; ++i) {
      std::uint64_t cycles = 0;
      INFO("wait states " << w);
      REQUIRE(run_case(prog, w, rng, cycles, ~0u, &tally));
      // LDI, STI, NOP, LDI 4; RPTS 4; 3 parallel LDI || STI 3; STI 1; RETSU 4 = 16, each store + w.
      REQUIRE(cycles == static_cast<std::uint64_t>(16 + 5 * w));
    }
  // The machine charges the cycles less the five stores: the central bus's time (the DSP waits for the bus).
  const auto& in = div2a::machine::info(div2a::machine::DspPath::FinalValue);
  CHECK(16 == in.counted + in.accesses);
  CHECK(in.accesses == 5);
  CHECK_FALSE(tally.varied);
  CHECK(tally.fetches == static_cast<std::uint64_t>(in.fetches));
  CHECK(tally.data_accesses == static_cast<std::uint64_t>(in.data_accesses));
}

TEST_CASE("any one instruction of final.asm dropped fails its test", "[c40][differential]") {
  const Program prog = load_program(listing_dir() + "/final.words");
  std::mt19937 rng(72);
  for (const auto& [address, word] : prog.words) {
    if (word == 0x78800000u) continue;  // RETSU
    std::uint64_t cycles = 0;
    INFO("instruction at " << address << ": " << prog.objdump_text.at(address));
    CHECK_FALSE(run_case(prog, 0, rng, cycles, address));
  }
}
