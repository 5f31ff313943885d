// The interrupt-wait listing (models/machine/ray_tracing_processor/c40/interrupt.asm): the record
// returned when RESULT_VALUE holds one, IDLE reached when it does not, the handler's RETI (GIE set
// again) and the read after it, each with its cycles by hand and the port's wait states per read;
// each instruction dropped in turn is caught.
#include <catch2/catch.hpp>

#include <random>

#include "machine/ray_tracing_processor/dsp_routines.hpp"
#include "testbench/c40/c40_harness.hpp"

using namespace div2a::c40;
using namespace div2a::c40::test;
using div2a::machine::DspPath;

namespace {

constexpr std::uint32_t kResultValue = kGlobal + 0x34 / 4;  // P1 on the global bus
constexpr std::uint32_t kGie = 1u << 13;                    // ST's global interrupt enable

struct Run {
  bool ok = true;
  std::uint64_t cycles = 0;  // the wait to IDLE, the handler, the read after it: together
  std::uint64_t first = 0, handler = 0, after = 0;
};

// `interrupts` reads find no record (each followed by IDLE, the handler and the branch back), then one does.
Run wait_once(const Program& prog, int interrupts, int w, std::mt19937& rng, std::uint32_t patch = ~0u) {
  Simulator sim = make_simulator(0, w);
  sim.load(prog);
  if (patch != ~0u) sim.word(patch) = 0x0c800000u;  // NOP
  sim.add_input_fifo(kResultValue);
  for (int i = 0; i < interrupts; ++i) sim.push_input(kResultValue, static_cast<std::uint32_t>(rng()) & 0x7fffffffu);
  const std::uint32_t record = static_cast<std::uint32_t>(rng()) | 0x80000000u;
  sim.push_input(kResultValue, record);
  sim.set_int(AR0, static_cast<std::int32_t>(kGlobal));
  Run r;
  try {
    std::uint32_t entry = prog.label("wait_irq");
    for (int i = 0; i <= interrupts; ++i) {
      const RunStats s = sim.run(entry, 100);
      r.cycles += s.cycles;
      if (i == 0) r.first = s.cycles;
      if (i == interrupts) {  // the record: returned in R1
        r.after = s.cycles;
        r.ok = r.ok && static_cast<std::uint32_t>(sim.get_int(R1)) == record && sim.input_left(kResultValue) == 0;
        break;
      }
      // Stopped at IDLE (the instruction after it not run): the interrupt comes, its handler runs.
      r.ok = r.ok && sim.executions(prog.label("wait_irq") + 2) == 1 &&
             sim.executions(prog.label("wait_irq") + 3) == (i > 0 ? 1u : 0u);  // the BR only after a RETI
      const RunStats h = sim.run(prog.label("iiof_handler"), 10);
      r.handler = h.cycles;
      r.cycles += h.cycles;
      r.ok = r.ok && (sim.status() & kGie) != 0;
      entry = prog.label("wait_irq") + 3;  // RETI returns after the IDLE
    }
  } catch (const std::exception&) {
    r.ok = false;
  }
  return r;
}

}  // namespace

TEST_CASE("interrupt-wait listing: IDLE until the result-valid interrupt, RETI, the read again", "[c40][differential]") {
  const Program prog = load_program(listing_dir() + "/interrupt.words");
  std::mt19937 rng(81);
  for (int w : {0, 1, 3})
    for (int k : {0, 1, 2, 5}) {
      INFO("wait states " << w << ", interrupts " << k);
      const Run r = wait_once(prog, k, w, rng);
      REQUIRE(r.ok);
      // A record there: LDI (1 + w), RETSLT taken 4 = 5 + w. None: LDI (1 + w), RETSLT not taken 4,
      // IDLE 1 = 6 + w to the IDLE; the handler RETIU 4; after it BR 4, LDI (1 + w), RETSLT 4 =
      // 9 + w, or 6 + w again to the next IDLE. In all: k (4 + 1 + 4 + 4 + (1 + w)) + 5 + w.
      if (k == 0) CHECK(r.first == static_cast<std::uint64_t>(5 + w));
      if (k > 0) {
        CHECK(r.first == static_cast<std::uint64_t>(6 + w));
        CHECK(r.handler == 4);
        CHECK(r.after == static_cast<std::uint64_t>(9 + w));
      }
      CHECK(r.cycles == static_cast<std::uint64_t>(k * (14 + w) + 5 + w));
    }
  // The machine charges each interrupt the listing's 13 beside the read's access, and once per
  // record waited for the final RETSLT 4 (with the CALL: 8); the response before the handler's
  // first instruction is dsp.interrupt_latency_cycles (an estimate), apart.
  CHECK(div2a::machine::info(DspPath::InterruptWait).counted == 4 + 1 + 4 + 4);
  CHECK(div2a::machine::info(DspPath::InterruptCallReturn).counted == 4);
}

TEST_CASE("any one instruction of interrupt.asm dropped fails its test", "[c40][differential]") {
  const Program prog = load_program(listing_dir() + "/interrupt.words");
  std::mt19937 rng(82);
  for (const auto& [address, word] : prog.words) {
    INFO("instruction at " << address << ": " << prog.objdump_text.at(address));
    bool detected = false;
    for (int k : {0, 2}) {
      const Run r = wait_once(prog, k, 1, rng, address);
      detected = detected || !r.ok || r.cycles != static_cast<std::uint64_t>(k * 15 + 6);
    }
    CHECK(detected);
  }
}
