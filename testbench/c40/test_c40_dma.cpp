// The DMA listing (models/machine/ray_tracing_processor/c40/dma.asm): dma_setup's writes to DMA
// channel 0's registers, and per record dma_record's IDLE, the channel's interrupt handler, the
// decode of the record from the buffer the channel wrote (random records laid out as the register
// map's six result registers, docs/register-map.md, decoded by read_record's rule written again
// here) and the re-arming store; each path's cycles by hand, the simulator's cycles, fetches and
// own-memory data accesses equal to dsp_routines.hpp's rows; each instruction dropped in turn is
// caught.
#include <catch2/catch.hpp>

#include <random>

#include "common/formats.hpp"
#include "machine/ray_tracing_processor/dsp_routines.hpp"
#include "testbench/c40/c40_harness.hpp"

using namespace div2a;
using namespace div2a::c40;
using namespace div2a::c40::test;
using div2a::machine::DspPath;

namespace {

constexpr std::uint32_t kRecord = kRam0, kTable = kRam0 + 0x80, kBuffer = kRam0 + 0x100;
constexpr std::uint32_t kChannel0 = 0x001000A0;  // SPRS038's peripheral map as the brief reads it (docs/c40.md)
constexpr std::uint32_t kNop = 0x0c800000u;
constexpr std::uint32_t kGie = 1u << 13;  // ST's global interrupt enable

Simulator dma_simulator(const Program& prog, std::uint32_t patch) {
  Simulator sim = make_simulator();
  sim.add_region("peripherals", 0x00100000, 0x100, 0);  // not the DSP's own memory
  sim.load(prog);
  if (patch != ~0u) sim.word(patch) = kNop;
  return sim;
}

std::uint32_t sign_magnitude(std::int16_t v) {
  return v < 0 ? 0x8000u | static_cast<std::uint32_t>(-v) : static_cast<std::uint32_t>(v);
}

struct Case {
  ResultRecord rec;
  bool flags_only = false;
  std::uint32_t control = 0, block = 0, sentinel = 0;  // the table's words, the registers' before
};

Case random_case(std::mt19937& rng) {
  std::uniform_int_distribution<int> value(0, 4095), flags(0, 31), normal(-32767, 32767), u16(0, 65535), byte(0, 255), pct(0, 99);
  Case c;
  c.rec.value = static_cast<VoxelValue>(value(rng));
  c.rec.flags = static_cast<std::uint8_t>(flags(rng));
  for (auto& n : c.rec.normal) n = static_cast<std::int16_t>(normal(rng));
  c.rec.length = static_cast<std::uint16_t>(u16(rng));
  c.rec.count = static_cast<std::uint16_t>(u16(rng));
  c.rec.segment = static_cast<SegmentNumber>(byte(rng));
  c.rec.lut =
      LutEntry{static_cast<std::uint8_t>(byte(rng)), static_cast<std::uint8_t>(byte(rng)), static_cast<std::uint8_t>(byte(rng)),
               static_cast<std::uint8_t>(byte(rng)), static_cast<std::uint8_t>(byte(rng))};
  c.flags_only = pct(rng) < 30;
  c.control = static_cast<std::uint32_t>(rng()) | 1u;  // any word: the listing only moves it
  c.block = kRam0 + 0x200 + static_cast<std::uint32_t>(rng() % 64);
  c.sentinel = static_cast<std::uint32_t>(rng()) | 0x100u;
  return c;
}

enum Path { Dropped, End, Point };

struct Outcome {
  bool ok = true;
  Path path = Point;
  std::uint64_t cycles = 0, idle = 0, handler = 0, fetches = 0, data = 0;
  std::string why;
};

void preset_channel(Simulator& sim, const Case& c) {
  for (std::uint32_t i = 0; i < 9; ++i) sim.word(kChannel0 + i) = c.sentinel + i;
  sim.word(kTable) = c.control;
  sim.word(kTable + 1) = c.block;
  sim.set_int(AR2, static_cast<std::int32_t>(kChannel0));
  sim.set_int(AR3, static_cast<std::int32_t>(kTable));
}

// dma_record on one record: the run to IDLE, the handler's, the run from after IDLE to the RETS.
Outcome run_record(Simulator& sim, const Program& prog, const Case& c) {
  Outcome o;
  const ResultRecord& r = c.rec;
  sim.word(kBuffer + 0) = r.value | static_cast<std::uint32_t>(r.flags) << 16 | 1u << 31;
  sim.word(kBuffer + 1) = sign_magnitude(r.normal[0]) | sign_magnitude(r.normal[1]) << 16;
  sim.word(kBuffer + 2) = sign_magnitude(r.normal[2]) | static_cast<std::uint32_t>(r.length) << 16;
  sim.word(kBuffer + 3) = r.count | static_cast<std::uint32_t>(r.segment) << 16;
  sim.word(kBuffer + 4) = r.lut.r | r.lut.g << 8 | r.lut.b << 16 | static_cast<std::uint32_t>(r.lut.opacity) << 24;
  sim.word(kBuffer + 5) = r.lut.highlight;
  for (std::uint32_t i = 0; i < 13; ++i) sim.word(kRecord + i) = 0x5a5a5a5au;
  preset_channel(sim, c);
  for (int reg : {R1, R2, R3, R4, R5, R6, R7}) sim.set_int(reg, 0x3c3c3c3c);  // nothing inherited
  auto fail = [&](const std::string& why) {
    o.ok = false;
    o.why = why;
    return o;
  };
  const bool eos = (r.flags & kFlagEndOfSegment) != 0;
  const Path want = c.flags_only && !eos ? Dropped : (eos ? End : Point);
  try {
    sim.set_int(R0, c.flags_only ? 1 : 0);
    sim.set_int(AR0, static_cast<std::int32_t>(kBuffer));
    sim.set_int(AR1, static_cast<std::int32_t>(kRecord));
    const std::uint32_t entry = prog.label("dma_record");
    const RunStats a = sim.run(entry, 10);
    if (sim.executions(entry) != 1 || sim.executions(entry + 1) != 0) return fail("not stopped at IDLE");
    const RunStats h = sim.run(prog.label("dma_handler"), 10);
    if (!(sim.status() & kGie)) return fail("RETI did not set GIE");
    const RunStats b = sim.run(entry + 1, 500);
    o.idle = a.cycles;
    o.handler = h.cycles;
    o.cycles = a.cycles + h.cycles + b.cycles;
    o.fetches = a.fetches + h.fetches + b.fetches;
    // The interrupt's push of the return address is not an instruction, and the simulator ends the
    // handler's run at its RETI without the pop (no CALL open): both by hand, 2 (as interrupt.asm's).
    o.data = own_memory_accesses(a) + own_memory_accesses(h) + own_memory_accesses(b) + 2;
  } catch (const std::exception& e) {
    return fail(e.what());
  }
  if (sim.word(kChannel0) != c.control) return fail("the channel not re-armed with the table's control word");
  for (std::uint32_t i = 1; i < 9; ++i)
    if (sim.word(kChannel0 + i) != c.sentinel + i) return fail("channel register " + std::to_string(i) + " written");
  auto field = [&](std::uint32_t i) { return static_cast<std::int32_t>(sim.word(kRecord + i)); };
  if (field(0) != r.value || field(12) != r.flags) return fail("value or flags");
  o.path = want;
  if (want == Dropped) {
    for (std::uint32_t i = 1; i < 12; ++i)
      if (sim.word(kRecord + i) != 0x5a5a5a5au) return fail("a dropped record's field written");
    return o;
  }
  if (field(10) != r.count || field(11) != r.segment) return fail("count or segment");
  if (want == End) {
    for (std::uint32_t i = 1; i < 10; ++i)
      if (sim.word(kRecord + i) != 0x5a5a5a5au) return fail("an end record's point field written");
    return o;
  }
  const std::int32_t expect[10] = {r.value, r.normal[0], r.normal[1], r.normal[2],   r.length,
                                   r.lut.r, r.lut.g,     r.lut.b,     r.lut.opacity, r.lut.highlight};
  for (std::uint32_t i = 1; i < 10; ++i)
    if (field(i) != expect[i]) return fail("field " + std::to_string(i));
  return o;
}

Outcome run_setup(Simulator& sim, const Program& prog, const Case& c) {
  Outcome o;
  preset_channel(sim, c);
  sim.set_int(R1, 0x3c3c3c3c);
  try {
    const RunStats s = sim.run(prog.label("dma_setup"), 50);
    o.cycles = s.cycles;
    o.fetches = s.fetches;
    o.data = own_memory_accesses(s);
  } catch (const std::exception& e) {
    o.ok = false;
    o.why = e.what();
    return o;
  }
  const std::uint32_t want[9] = {c.control, c.sentinel + 1, c.sentinel + 2, 0, c.sentinel + 4, c.sentinel + 5,
                                 c.block,   c.sentinel + 7, c.sentinel + 8};
  for (std::uint32_t i = 0; i < 9; ++i)
    if (sim.word(kChannel0 + i) != want[i]) {
      o.ok = false;
      o.why = "channel register " + std::to_string(i);
    }
  return o;
}

// By hand. dma_setup: three LDI and three STI 1 each, RETSU 4 = 10 cycles; 7 fetches; data: the
// table's two words and RETSU's pop = 3 (the stores go to the peripheral bus, not own memory).
// dma_record, beside the IDLE 1 and the handler's RETIU 4 (5 cycles, 2 fetches, RETIU's pop and the
// interrupt's push 2 data accesses): LDI of RESULT_VALUE from the buffer 1, read_record's 8 to the
// BNED, BNED 1 and its three slots 3 =
//   dropped: + BNE taken 4, the re-arm's LDI and STI 2, RETSU 4 = 1 + 8 + 1 + 3 + 4 + 2 + 4 = 23; 28
//     in all; fetches 17 + 2 = 19; data: the value's read, its two stores, the control word's read,
//     the pop = 5, + 2 = 7;
//   end of segment: + RESULT_COUNT_SEGMENT's block 6, re-arm 2, RETSU 4 = 1 + 8 + 4 + 6 + 2 + 4 = 25;
//     30 in all; fetches 22 + 2 = 24; data: 2 reads, 4 stores, the control word, the pop = 8, + 2 = 10;
//   point: + BNE not taken 4, the fields 41 (read_record's, the buffer's words for the port's), the
//     end block 6, re-arm 2, RETSU 4 = 1 + 8 + 4 + 4 + 41 + 6 + 2 + 4 = 70; 75 in all; fetches 64 +
//     2 = 66; data: 6 reads, 13 stores, the control word, the pop = 21, + 2 = 23.
constexpr std::uint64_t kCycles[3] = {28, 30, 75}, kFetches[3] = {19, 24, 66}, kData[3] = {7, 10, 23};

}  // namespace

TEST_CASE("DMA listing: the record decoded from the channel's buffer, the channel re-armed", "[c40][differential]") {
  const Program prog = load_program(listing_dir() + "/dma.words");
  Simulator sim = dma_simulator(prog, ~0u);
  std::mt19937 rng(91);
  {
    const Outcome s = run_setup(sim, prog, random_case(rng));
    INFO(s.why);
    REQUIRE(s.ok);
    CHECK(s.cycles == 10);
    CHECK(s.fetches == 7);
    CHECK(s.data == 3);
    const machine::DspPathInfo& in = machine::info(DspPath::DmaSetup);
    CHECK(s.cycles == static_cast<std::uint64_t>(in.counted));
    CHECK(s.fetches == static_cast<std::uint64_t>(in.fetches));
    CHECK(s.data == static_cast<std::uint64_t>(in.data_accesses));
  }
  const DspPath charged[3] = {DspPath::DmaRecordDropped, DspPath::DmaRecordEndOfSegment, DspPath::DmaRecordPoint};
  int count[3] = {0, 0, 0};
  constexpr int kCases = 20000;
  for (int i = 0; i < kCases; ++i) {
    const Case c = random_case(rng);
    const Outcome o = run_record(sim, prog, c);
    INFO("case " << i << ": " << o.why);
    REQUIRE(o.ok);
    ++count[o.path];
    REQUIRE(o.idle == 1);
    REQUIRE(o.handler == 4);
    REQUIRE(o.cycles == kCycles[o.path]);
    REQUIRE(o.fetches == kFetches[o.path]);
    REQUIRE(o.data == kData[o.path]);
  }
  for (int p = 0; p < 3; ++p) {
    CHECK(count[p] > 1000);
    const machine::DspPathInfo& in = machine::info(charged[p]);
    CHECK(static_cast<std::uint64_t>(in.counted) == kCycles[p]);
    CHECK(static_cast<std::uint64_t>(in.fetches) == kFetches[p]);
    CHECK(static_cast<std::uint64_t>(in.data_accesses) == kData[p]);
    CHECK(in.accesses == 0);  // the channel's bus cycles are not the CPU's
    CHECK(in.called);
  }
}

TEST_CASE("any one instruction of dma.asm dropped fails its test", "[c40][differential]") {
  const Program prog = load_program(listing_dir() + "/dma.words");
  std::mt19937 rng(92);
  std::vector<Case> cases;
  for (int i = 0; i < 400; ++i) cases.push_back(random_case(rng));
  int survivors = 0;
  for (const auto& [address, word] : prog.words) {
    if (word == kNop) continue;  // a delay slot's NOP is its own mutant
    Simulator sim = dma_simulator(prog, address);
    bool detected = false;
    {
      const Outcome s = run_setup(sim, prog, cases[0]);
      detected = !s.ok || s.cycles != 10;
    }
    for (const Case& c : cases) {
      if (detected) break;
      const Outcome o = run_record(sim, prog, c);
      detected = !o.ok || o.cycles != kCycles[o.path];
    }
    INFO("instruction at " << address << ": " << prog.objdump_text.at(address));
    CHECK(detected);
    survivors += detected ? 0 : 1;
  }
  CHECK(survivors == 0);
}
