// The message-unpacking listing (models/machine/ray_tracing_processor/c40/unpack.asm): the 12
// words of a ray message from a communication port's input FIFO into the DSP's memory, each word
// as it came, the FIFO emptied, and its cycles by hand with the port's wait states per read.
#include <catch2/catch.hpp>

#include <random>

#include "machine/ray_tracing_processor/dsp_routines.hpp"
#include "testbench/c40/c40_harness.hpp"

using namespace div2a::c40;
using namespace div2a::c40::test;

namespace {

constexpr std::uint32_t kPeripherals = 0x00100000, kPort0Input = 0x00100041, kSlot = kRam0 + 0x80;

struct Run {
  bool ok = true;
  std::uint64_t cycles = 0;
  RunStats stats;
};

Run unpack_once(const Program& prog, std::uint32_t patch_address, bool patch, int wait_states, std::mt19937& rng) {
  Simulator sim = make_simulator();
  sim.add_region("peripherals", kPeripherals, 0x100, wait_states);
  sim.load(prog);
  if (patch) sim.word(patch_address) = 0x0c800000u;  // NOP
  sim.add_input_fifo(kPort0Input);
  std::uint32_t words[12];
  for (auto& w : words) {
    w = static_cast<std::uint32_t>(rng());
    sim.push_input(kPort0Input, w);
  }
  for (std::uint32_t i = 0; i < 13; ++i) sim.word(kSlot + i) = 0xdeadbeefu;
  Run r;
  try {
    sim.set_int(AR0, static_cast<std::int32_t>(kPort0Input));
    sim.set_int(AR1, static_cast<std::int32_t>(kSlot));
    r.stats = sim.run(prog.label("unpack"), 200);
    r.cycles = r.stats.cycles;
  } catch (const std::exception&) {
    r.ok = false;
    return r;
  }
  for (std::uint32_t i = 0; i < 12; ++i) r.ok = r.ok && sim.word(kSlot + i) == words[i];
  r.ok = r.ok && sim.word(kSlot + 12) == 0xdeadbeefu && sim.input_left(kPort0Input) == 0;
  return r;
}

}  // namespace

TEST_CASE("message unpacking listing: 12 words from the port, one a cycle", "[c40][differential]") {
  const Program prog = load_program(listing_dir() + "/unpack.words");
  std::mt19937 rng(3);
  for (int w : {0, 1, 2}) {
    for (int i = 0; i < 200; ++i) {
      const Run r = unpack_once(prog, 0, false, w, rng);
      INFO("wait states " << w);
      REQUIRE(r.ok);
      // ldi 1 + w, rpts 4, 11 parallel pairs of 1 + w, sti 1, retsu 4 = 21 + 12 w
      REQUIRE(r.cycles == static_cast<std::uint64_t>(21 + 12 * w));
      // The machine charges the port's reads at 0 wait states (dsp_routines.hpp).
      if (w == 0) CHECK(r.cycles == static_cast<std::uint64_t>(div2a::machine::info(div2a::machine::DspPath::Unpack).counted));
      // Fetches: ldi, rpts, the pair (once), sti, retsu = 5. Data accesses to the DSP's memory:
      // 12 stores into the slot and RETS's pop = 13; the 12 reads are the port's FIFO.
      CHECK(r.stats.fetches == 5);
      CHECK(own_memory_accesses(r.stats) == 13);
      CHECK(r.stats.in("peripherals").data_accesses == 12);
      CHECK(r.stats.fetches == static_cast<std::uint64_t>(div2a::machine::info(div2a::machine::DspPath::Unpack).fetches));
      CHECK(own_memory_accesses(r.stats) ==
            static_cast<std::uint64_t>(div2a::machine::info(div2a::machine::DspPath::Unpack).data_accesses));
    }
  }
}

TEST_CASE("any one instruction of unpack.asm dropped fails its test", "[c40][differential]") {
  const Program prog = load_program(listing_dir() + "/unpack.words");
  std::mt19937 rng(4);
  for (const auto& [address, word] : prog.words) {
    if (word == 0x78800000u) continue;  // RETSU
    INFO("instruction at " << address << ": " << prog.objdump_text.at(address));
    CHECK_FALSE(unpack_once(prog, address, true, 1, rng).ok);
  }
}
