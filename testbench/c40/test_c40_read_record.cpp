// The differential test of the record-reading listing (models/machine/ray_tracing_processor/c40/
// read_record.asm): random records put into the voxel processor's result registers as
// docs/register-map.md lays them out, read by the listing, must come out as the fields they were
// made from, with the C++'s rule of which records are read whole, read for their count or only
// flushed (RayTracingProcessor's result reading), and its number of port accesses. Integers: bit
// for bit. The port's wait states are counted per access.
#include <catch2/catch.hpp>

#include <cstdio>
#include <random>

#include "common/formats.hpp"
#include "machine/ray_tracing_processor/dsp_routines.hpp"
#include "testbench/c40/c40_harness.hpp"

using namespace div2a;
using namespace div2a::c40;
using namespace div2a::c40::test;

namespace {

constexpr std::uint32_t kRecord = kRam0;
constexpr std::uint32_t kPort = kGlobal;  // the voxel processor's P1 on the DSP's global bus
// Word addresses of the registers (docs/register-map.md: byte offset / 4).
constexpr std::uint32_t kFlushReg = 0x2C / 4, kXY = 0x38 / 4, kZL = 0x3C / 4, kCS = 0x40 / 4, kLut = 0x44 / 4,
                        kHighlight = 0x48 / 4;

std::uint32_t sign_magnitude(std::int16_t v) {  // docs/register-map.md: sign bit 15, 15-bit magnitude
  return v < 0 ? 0x8000u | static_cast<std::uint32_t>(-v) : static_cast<std::uint32_t>(v);
}

struct Case {
  ResultRecord rec;
  bool flags_only = false;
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
  return c;
}

enum Path { Dropped, End, Point };

struct Outcome {
  bool ok = true;
  Path path = Point;
  std::uint64_t cycles = 0;
  RunStats stats;
  std::string why;
};

Outcome run_case(Simulator& sim, const Program& prog, const Case& c, int port_wait_states) {
  Outcome o;
  const ResultRecord& r = c.rec;
  const std::uint32_t value_word = r.value | static_cast<std::uint32_t>(r.flags) << 16 | 1u << 31;
  sim.word(kPort + kXY) = sign_magnitude(r.normal[0]) | sign_magnitude(r.normal[1]) << 16;
  sim.word(kPort + kZL) = sign_magnitude(r.normal[2]) | static_cast<std::uint32_t>(r.length) << 16;
  sim.word(kPort + kCS) = r.count | static_cast<std::uint32_t>(r.segment) << 16;
  sim.word(kPort + kLut) = r.lut.r | r.lut.g << 8 | r.lut.b << 16 | static_cast<std::uint32_t>(r.lut.opacity) << 24;
  sim.word(kPort + kHighlight) = r.lut.highlight;
  sim.word(kPort + kFlushReg) = 0xdeadbeefu;
  for (std::uint32_t i = 0; i < 13; ++i) sim.word(kRecord + i) = 0x5a5a5a5au;
  // The C++'s rule: only flushed when flags_only and not the end of a segment; the fields of a
  // point record when not the end of a segment; count and segment otherwise too.
  const bool eos = (r.flags & kFlagEndOfSegment) != 0;
  const Path want = c.flags_only && !eos ? Dropped : (eos ? End : Point);
  RunStats s;
  try {
    sim.set_int(R1, static_cast<std::int32_t>(value_word));
    sim.set_int(R0, c.flags_only ? 1 : 0);
    sim.set_int(AR0, static_cast<std::int32_t>(kPort));
    sim.set_int(AR1, static_cast<std::int32_t>(kRecord));
    s = sim.run(prog.label("read_record"), 500);
  } catch (const std::exception& e) {
    o.ok = false;
    o.why = e.what();
    return o;
  }
  o.cycles = s.cycles;
  o.stats = s;
  const int accesses = port_wait_states ? static_cast<int>(s.wait_state_cycles) / port_wait_states : -1;
  const int want_accesses = want == Dropped ? 1 : (want == End ? 2 : 6);
  auto fail = [&](const std::string& why) {
    o.ok = false;
    o.why = why;
    return o;
  };
  if (sim.word(kPort + kFlushReg) == 0xdeadbeefu) return fail("no FLUSH");
  if (port_wait_states && accesses != want_accesses)
    return fail(std::to_string(accesses) + " port accesses, the C++ makes " + std::to_string(want_accesses));
  auto field = [&](std::uint32_t i) { return static_cast<std::int32_t>(sim.word(kRecord + i)); };
  if (field(0) != r.value || field(12) != r.flags) return fail("value or flags");
  o.path = want;
  if (want == Dropped) return o;
  if (field(10) != r.count || field(11) != r.segment) return fail("count or segment");
  if (want == End) return o;
  const std::int32_t expect[10] = {r.value, r.normal[0], r.normal[1], r.normal[2],   r.length,
                                   r.lut.r, r.lut.g,     r.lut.b,     r.lut.opacity, r.lut.highlight};
  for (std::uint32_t i = 1; i < 10; ++i)
    if (field(i) != expect[i]) return fail("field " + std::to_string(i));
  return o;
}

}  // namespace

TEST_CASE("record-reading listing against the register map and the C++'s rule", "[c40][differential]") {
  const Program prog = load_program(listing_dir() + "/read_record.words");
  constexpr int kPortWaitStates = 3;
  Simulator sim = make_simulator(0, kPortWaitStates);
  sim.load(prog);
  std::mt19937 rng(41);
  int count[3] = {0, 0, 0};
  std::uint64_t lo[3] = {~0ull, ~0ull, ~0ull}, hi[3] = {0, 0, 0};
  AccessTally tally[3];
  constexpr int kCases = 30000;
  for (int i = 0; i < kCases; ++i) {
    const Case c = random_case(rng);
    const Outcome o = run_case(sim, prog, c, kPortWaitStates);
    INFO("case " << i << ": " << o.why);
    REQUIRE(o.ok);
    ++count[o.path];
    lo[o.path] = std::min(lo[o.path], o.cycles);
    hi[o.path] = std::max(hi[o.path], o.cycles);
    tally[o.path].add(o.stats);
  }
  const char* names[3] = {"dropped", "end of segment", "point"};
  std::printf("c40 read_record differential: %d records, port wait states %d\n", kCases, kPortWaitStates);
  for (int p = 0; p < 3; ++p) {
    std::printf("  read_record %-15s %6d records, %llu..%llu cycles (with RETS)\n", names[p], count[p],
                static_cast<unsigned long long>(lo[p]), static_cast<unsigned long long>(hi[p]));
    CHECK(count[p] > 1000);
    CHECK(lo[p] == hi[p]);
  }
  // The machine charges each path's cycles without its accesses (dsp_routines.hpp), which take
  // 1 + w cycles each here.
  const machine::DspPath charged[3] = {machine::DspPath::ReadRecordDropped, machine::DspPath::ReadRecordEndOfSegment,
                                       machine::DspPath::ReadRecordPoint};
  for (int p = 0; p < 3; ++p) {
    const machine::DspPathInfo& in = machine::info(charged[p]);
    CHECK(lo[p] == static_cast<std::uint64_t>(in.counted + in.accesses * (1 + kPortWaitStates)));
    // What wait states would apply to: its fetches and data accesses (not P1's), one figure each.
    INFO("read_record " << names[p]);
    CHECK_FALSE(tally[p].varied);
    CHECK(tally[p].fetches == static_cast<std::uint64_t>(in.fetches));
    CHECK(tally[p].data_accesses == static_cast<std::uint64_t>(in.data_accesses));
  }
}

TEST_CASE("any one instruction of read_record.asm dropped fails the differential test", "[c40][differential]") {
  const Program prog = load_program(listing_dir() + "/read_record.words");
  std::mt19937 rng(43);
  std::vector<Case> cases;
  for (int i = 0; i < 2000; ++i) cases.push_back(random_case(rng));
  int survivors = 0;
  for (const auto& [address, word] : prog.words) {
    if (word == 0x78800000u || word == 0x0c800000u) continue;  // RETSU; a NOP is its own mutant
    Simulator sim = make_simulator(0, 3);
    sim.load(prog);
    sim.word(address) = 0x0c800000u;  // NOP
    bool detected = false;
    for (const Case& c : cases)
      if (!run_case(sim, prog, c, 3).ok) {
        detected = true;
        break;
      }
    INFO("instruction at " << address << ": " << prog.objdump_text.at(address));
    CHECK(detected);
    survivors += detected ? 0 : 1;
  }
  CHECK(survivors == 0);
}
