// The issuing listing (models/machine/ray_tracing_processor/c40/issue.asm): the registers of P0
// written as RayTracingProcessor::issue writes them (coord_bits: each coordinate's 23 bits; DATA
// for LOAD THRESHOLD only; OPCODE last), its port writes counted by their wait states, its cycles
// by hand; each instruction dropped in turn is caught.
#include <catch2/catch.hpp>

#include <random>
#include <string>

#include "machine/ray_tracing_processor/dsp_routines.hpp"
#include "testbench/c40/c40_harness.hpp"

using namespace div2a::c40;
using namespace div2a::c40::test;
using div2a::machine::DspPath;

namespace {

constexpr std::uint32_t kFlight = kRam0 + 0x40, kPort = kGlobal;  // P0 on the global bus
constexpr std::uint32_t kSentinel = 0xdeadbeefu;

struct Case {
  std::int32_t v[6] = {};  // point, increment: Q11.12 sign-extended from 23 bits
  std::int32_t opcode = 7;
  std::uint32_t data = 0;
};

Case random_case(std::mt19937& rng) {
  Case c;
  std::uniform_int_distribution<std::int32_t> coord(-(1 << 22), (1 << 22) - 1);
  for (auto& x : c.v) x = coord(rng);
  const std::int32_t ops[3] = {6, 7, 11};  // SEARCH, TRACE1, LOAD THRESHOLD (common/formats.hpp)
  c.opcode = ops[rng() % 3];
  c.data = static_cast<std::uint32_t>(rng());
  return c;
}

struct Outcome {
  bool ok = true;
  std::uint64_t cycles = 0;
  RunStats stats;
  std::string why;
};

Outcome run_case(const Program& prog, const Case& c, int w, std::uint32_t patch = ~0u) {
  Simulator sim = make_simulator(0, w);
  sim.load(prog);
  if (patch != ~0u) sim.word(patch) = 0x0c800000u;  // NOP
  for (std::uint32_t i = 0; i < 6; ++i) sim.word(kFlight + i) = static_cast<std::uint32_t>(c.v[i]);
  for (std::uint32_t i = 0; i < 12; ++i) sim.word(kPort + i) = kSentinel;
  sim.set_int(AR0, static_cast<std::int32_t>(kFlight));
  sim.set_int(AR1, static_cast<std::int32_t>(kPort));
  sim.set_int(R0, c.opcode);
  sim.set_int(R2, static_cast<std::int32_t>(c.data));
  sim.set_int(R7, 0x12345678);
  Outcome o;
  auto fail = [&](const std::string& why) {
    o.ok = false;
    o.why = why;
    return o;
  };
  RunStats s;
  try {
    s = sim.run(prog.label("issue"), 200);
  } catch (const std::exception& e) {
    return fail(e.what());
  }
  o.cycles = s.cycles;
  o.stats = s;
  // issue's rule: X Y Z DX DY DZ = coord_bits, DATA only for LOAD THRESHOLD, OPCODE.
  const bool load_threshold = c.opcode == 11;
  for (std::uint32_t i = 0; i < 6; ++i)
    if (sim.word(kPort + i) != (static_cast<std::uint32_t>(c.v[i]) & 0x7fffffu)) return fail("operand " + std::to_string(i));
  if (sim.word(kPort + 6) != (load_threshold ? c.data : kSentinel)) return fail("DATA");
  if (sim.word(kPort + 10) != static_cast<std::uint32_t>(c.opcode)) return fail("OPCODE");
  for (std::uint32_t i : {7u, 8u, 9u, 11u})
    if (sim.word(kPort + i) != kSentinel) return fail("a register not written by issue");
  const int writes = load_threshold ? 8 : 7;
  if (w && static_cast<int>(s.wait_state_cycles) != writes * w) return fail("port writes");
  return o;
}

}  // namespace

TEST_CASE("issuing listing: P0's registers as issue writes them", "[c40][differential]") {
  const Program prog = load_program(listing_dir() + "/issue.words");
  std::mt19937 rng(61);
  AccessTally tally[2];
  for (int w : {0, 2}) {
    int n[2] = {0, 0};
    for (int i = 0; i < 3000; ++i) {
      const Case c = random_case(rng);
      const Outcome o = run_case(prog, c, w);
      INFO("case " << i << " wait states " << w << ": " << o.why);
      REQUIRE(o.ok);
      // LDI, LSH 2; 5 x (AND3, STI) 10; AND3, CMPI, BNED 3; its 3 slots (STI DZ, NOP, NOP) 3;
      // STI DATA 1 (LOAD THRESHOLD only); STI OPCODE 1; RETSU 4: 23, 24; each port write + w.
      const bool lt = c.opcode == 11;
      ++n[lt];
      tally[lt].add(o.stats);
      REQUIRE(o.cycles == static_cast<std::uint64_t>(lt ? 24 + 8 * w : 23 + 7 * w));
    }
    CHECK(n[0] > 1000);
    CHECK(n[1] > 500);
  }
  // The machine charges the cycles less the port writes (each charged apart, at P0's bus time).
  const auto& in = div2a::machine::info(DspPath::IssueInstruction);
  const auto& lt = div2a::machine::info(DspPath::IssueLoadThreshold);
  CHECK(23 == in.counted + in.accesses);
  CHECK(in.accesses == 7);
  CHECK(24 == lt.counted + lt.accesses);
  CHECK(lt.accesses == 8);
  for (int k = 0; k < 2; ++k) {
    const auto& path = k ? lt : in;
    CHECK_FALSE(tally[k].varied);
    CHECK(tally[k].fetches == static_cast<std::uint64_t>(path.fetches));
    CHECK(tally[k].data_accesses == static_cast<std::uint64_t>(path.data_accesses));
  }
}

TEST_CASE("any one instruction of issue.asm dropped fails its test", "[c40][differential]") {
  const Program prog = load_program(listing_dir() + "/issue.words");
  std::mt19937 rng(62);
  std::vector<Case> cases;
  for (int i = 0; i < 200; ++i) cases.push_back(random_case(rng));
  for (const auto& [address, word] : prog.words) {
    if (word == 0x78800000u || word == 0x0c800000u) continue;  // RETSU; a NOP is its own mutant
    bool detected = false;
    for (const Case& c : cases)
      if (!run_case(prog, c, 0, address).ok) {
        detected = true;
        break;
      }
    INFO("instruction at " << address << ": " << prog.objdump_text.at(address));
    CHECK(detected);
  }
}
