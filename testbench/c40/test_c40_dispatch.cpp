// The dispatch loop's listing (models/machine/ray_tracing_processor/c40/dispatch.asm): its two
// routines on random queue states against the C++'s rules written again here from
// frame_software's loop and record_for_head (ray_tracing_processor.cpp): the choice, the queues
// after it, the slot and register handed on, the STATUS reads (counted by their wait states) and
// each path's cycles worked out by hand.
#include <catch2/catch.hpp>

#include <random>
#include <string>
#include <vector>

#include "common/formats.hpp"
#include "machine/ray_tracing_processor/dsp_routines.hpp"
#include "rendering/ray_software.hpp"
#include "testbench/c40/c40_harness.hpp"

using namespace div2a;
using namespace div2a::c40;
using namespace div2a::c40::test;
using machine::DspPath;

namespace {

constexpr std::uint32_t kState = kRam0, kReadyRing = kRam0 + 0x20, kFlightRing = kRam0 + 0x40, kInboxRing = kRam0 + 0x60,
                        kSlots = kRam0 + 0x100, kRecord = kRam0 + 0x80;
constexpr std::uint32_t kMask = 15, kStatusReg = 12;  // rings of 16; STATUS at 0x30 / 4
constexpr std::uint32_t kPort = kGlobal;              // P1 on the global bus
constexpr int kWait = 3;                              // its wait states, to count the STATUS reads

struct Queues {
  std::uint32_t ready = 0, ready_head = 0, flights = 0, flight_head = 0, inbox = 0, inbox_head = 0;
  std::uint32_t rif = 1, depth = 8;
  bool full = false;  // STATUS's INSTRUCTION_FULL
  std::vector<std::uint32_t> ready_ring, flight_ring, inbox_ring, flag_words;
};

std::uint32_t slot(int i) { return kSlots + 12u * static_cast<std::uint32_t>(i); }

Queues random_queues(std::mt19937& rng) {
  std::uniform_int_distribution<int> u16(0, 15), pct(0, 99);
  Queues q;
  q.rif = static_cast<std::uint32_t>(1 + rng() % 8);
  q.depth = static_cast<std::uint32_t>(1 + rng() % 8);
  q.ready = pct(rng) < 40 ? static_cast<std::uint32_t>(1 + rng() % 3) : 0;
  q.flights = pct(rng) < 15 ? 0 : static_cast<std::uint32_t>(1 + rng() % 10);
  q.inbox = pct(rng) < 30 ? 0 : static_cast<std::uint32_t>(1 + rng() % 6);
  q.ready_head = static_cast<std::uint32_t>(u16(rng));
  q.flight_head = static_cast<std::uint32_t>(u16(rng));
  q.inbox_head = static_cast<std::uint32_t>(u16(rng));
  q.full = pct(rng) < 50;
  for (auto* ring : {&q.ready_ring, &q.flight_ring, &q.inbox_ring}) {
    ring->resize(16);
    for (auto& s : *ring) s = slot(u16(rng));
  }
  for (int i = 0; i < 16; ++i) {
    const std::uint32_t previewing = pct(rng) < 40 ? 1u : 0u, terminated = !previewing && pct(rng) < 30 ? 2u : 0u;
    q.flag_words.push_back(previewing | terminated | static_cast<std::uint32_t>(rng() % 3) << 16 |
                           static_cast<std::uint32_t>(rng() & 0xff) << 8 | static_cast<std::uint32_t>(rng() & 0xff) << 24);
  }
  return q;
}

void put(Simulator& sim, const Queues& q, std::mt19937& rng) {
  const std::uint32_t st[14] = {q.ready,     q.ready_head,  (q.ready_head + q.ready) & kMask,
                                q.flights,   q.flight_head, (q.flight_head + q.flights) & kMask,
                                q.inbox,     q.inbox_head,  q.rif,
                                q.depth,     kMask,         kReadyRing,
                                kFlightRing, kInboxRing};
  for (std::uint32_t i = 0; i < 14; ++i) sim.word(kState + i) = st[i];
  for (std::uint32_t i = 0; i < 16; ++i) {
    sim.word(kReadyRing + i) = q.ready_ring[i];
    sim.word(kFlightRing + i) = q.flight_ring[i];
    sim.word(kInboxRing + i) = q.inbox_ring[i];
    for (std::uint32_t k = 0; k < 11; ++k) sim.word(slot(static_cast<int>(i)) + k) = static_cast<std::uint32_t>(rng());
    sim.word(slot(static_cast<int>(i)) + 11) = q.flag_words[i];
  }
  sim.word(kPort + kStatusReg) = (q.full ? 1u << 11 : 0u) | (static_cast<std::uint32_t>(rng()) & ~(1u << 11));
  sim.set_int(AR7, static_cast<std::int32_t>(kState));
  sim.set_int(AR6, static_cast<std::int32_t>(kPort));
}

std::uint32_t flag_word_of(const Queues& q, std::uint32_t s) { return q.flag_words[(s - kSlots) / 12]; }

// dispatch's paths and their cycles by hand (dispatch.asm's instructions, one cycle each, a
// standard branch and RETSU 4, a delayed branch 1 and its 3 slots; a STATUS read 1 + w; a memory
// access through an auxiliary register right after a write to an auxiliary or index register 2
// stalled cycles, with one instruction between 1: SPRU031 8.2.2):
//   the head: LDI, BNED and 3 slots = 5; the inbox's and rays_in_flight's test: LDIEQ, CMPI, BGED and
//   3 slots = 6;
//   the message's room: SUBI, LDI 1 + 1 stalled (IR0 loaded in the last slot), 3 LDI, 3 LDI of AR1 IR0
//   IR1, ADDI, AND, LDI AR0, CMPI, BLTD and 3 slots = 17;
//   ready_'s: 5 LDI, 2 LDI of IR0 IR1, ADDI, AND, CMPI, BLTD and 3 slots = 14;
//   STATUS's test: LDI (1 + w), AND, BNE 4 = 6 + w; after a full one, flights_'s head and ring again: 3;
//   starting the message: 16 and RETSU = 20; issuing ready_'s head: 10 and RETSU = 14;
//   the head flight's record: CMPI, BEQD and 3 slots 5, LDI AR0, the LDI of its flag word 1 + 2 stalled
//   (AR0 just loaded), AND, CMPI, LDIEQ, RETSU = 16; idle: CMPI, BEQD, 3 slots, LDI, RETSU = 10.
enum DPath { Idle, Wait, WaitFullReady, WaitFullTake, Ready, ReadyStatus, Take, TakeStatus, kDPaths };
const char* kDNames[] = {"idle",
                         "wait",
                         "wait_full_ready",
                         "wait_full_take",
                         "issue_ready",
                         "issue_ready_status",
                         "take_message",
                         "take_message_status"};
constexpr int kDCycles[kDPaths] = {
    5 + 6 + 10,                       // idle 21
    5 + 6 + 16,                       // wait 27 (the inbox empty or rays_in_flight reached)
    5 + 14 + 6 + kWait + 3 + 16,      // wait_full_ready 44 + w
    5 + 6 + 17 + 6 + kWait + 3 + 16,  // wait_full_take 53 + w
    5 + 14 + 14,                      // issue_ready 33
    5 + 14 + 6 + kWait + 14,          // issue_ready_status 39 + w
    5 + 6 + 17 + 20,                  // take_message 48
    5 + 6 + 17 + 6 + kWait + 20,      // take_message_status 54 + w
};
constexpr DspPath kDCharged[kDPaths] = {DspPath::DispatchIdle,          DspPath::DispatchWait,
                                        DspPath::DispatchWaitFullReady, DspPath::DispatchWaitFullTake,
                                        DspPath::DispatchIssueReady,    DspPath::DispatchIssueReadyStatus,
                                        DspPath::DispatchTakeMessage,   DspPath::DispatchTakeMessageStatus};

struct Outcome {
  bool ok = true;
  int path = 0;
  std::uint64_t cycles = 0;
  RunStats stats;  // what the memory's wait states apply to
  std::string why;
};

Outcome run_dispatch(Simulator& sim, const Program& prog, const Queues& q, std::mt19937& rng) {
  Outcome o;
  put(sim, q, rng);
  auto fail = [&](const std::string& why) {
    o.ok = false;
    o.why = why;
    return o;
  };
  RunStats s;
  try {
    s = sim.run(prog.label("dispatch"), 500);
  } catch (const std::exception& e) {
    return fail(e.what());
  }
  o.cycles = s.cycles;
  o.stats = s;
  // The C++'s rule (frame_software's loop; instruction_room reads STATUS only with as many
  // instructions outstanding as the FIFO holds).
  int accesses = 0;
  auto room = [&] {
    if (q.flights < q.depth) return true;
    ++accesses;
    return !q.full;
  };
  int want;
  bool status = false;
  if (q.ready > 0) {
    const bool r = room();
    status = accesses > 0;
    want = r ? (status ? ReadyStatus : Ready) : WaitFullReady;
  } else if (q.inbox > 0 && q.flights < q.rif) {
    const bool r = room();
    status = accesses > 0;
    want = r ? (status ? TakeStatus : Take) : WaitFullTake;
  } else if (q.flights == 0) {
    want = Idle;
  } else {
    want = Wait;
  }
  o.path = want;
  if (static_cast<int>(s.wait_state_cycles) != accesses * kWait) return fail("STATUS reads");
  const std::int32_t r1 = sim.get_int(R1);
  auto st = [&](std::uint32_t i) { return sim.word(kState + i); };
  const std::uint32_t ready_tail = (q.ready_head + q.ready) & kMask, flight_tail = (q.flight_head + q.flights) & kMask;
  if (want == Ready || want == ReadyStatus) {
    const std::uint32_t s0 = q.ready_ring[q.ready_head];
    if (r1 != 1 || static_cast<std::uint32_t>(sim.get_int(AR0)) != s0 || sim.get_int(R0) != 7) return fail("issue ready");
    if (st(0) != q.ready - 1 || st(1) != ((q.ready_head + 1) & kMask) || st(3) != q.flights + 1 ||
        st(5) != ((flight_tail + 1) & kMask) || sim.word(kFlightRing + flight_tail) != s0 || st(6) != q.inbox ||
        st(7) != q.inbox_head)
      return fail("queues after issuing ready_'s head");
    return o;
  }
  if (want == Take || want == TakeStatus) {
    const std::uint32_t s0 = q.inbox_ring[q.inbox_head], fw = flag_word_of(q, s0);
    const std::int32_t opcode = (fw & 1) ? 6 : 7, action = ((fw >> 16) & 0xff) ? 3 : 2;
    if (r1 != action || static_cast<std::uint32_t>(sim.get_int(AR0)) != s0 || sim.get_int(R0) != opcode) return fail("take");
    if (st(6) != q.inbox - 1 || st(7) != ((q.inbox_head + 1) & kMask) || st(3) != q.flights + 1 ||
        st(5) != ((flight_tail + 1) & kMask) || sim.word(kFlightRing + flight_tail) != s0 || st(0) != q.ready ||
        st(1) != q.ready_head)
      return fail("queues after taking a message");
    return o;
  }
  if (want == Idle) return r1 == 0 ? o : fail("idle");
  const std::uint32_t head = q.flight_ring[q.flight_head];
  const bool flags_only = (flag_word_of(q, head) & 3) == 2;  // !f.search && f.m.state.terminated
  if (r1 != 4 || static_cast<std::uint32_t>(sim.get_int(AR0)) != head || sim.get_int(R0) != (flags_only ? 1 : 0))
    return fail("wait");
  for (std::uint32_t i : {0u, 1u, 3u, 4u, 5u, 6u, 7u})
    if (st(i) != (i == 0   ? q.ready
                  : i == 1 ? q.ready_head
                  : i == 3 ? q.flights
                  : i == 4 ? q.flight_head
                  : i == 5 ? flight_tail
                  : i == 6 ? q.inbox
                           : q.inbox_head))
      return fail("a queue moved while waiting");
  (void)ready_tail;
  return o;
}

// record: a record for the head flight.
struct RecordCase {
  std::uint32_t flights = 1, depth = 8, ready = 0, flight_head = 0, ready_head = 0;
  std::uint32_t flag_word = 0;  // the head flight's
  std::uint32_t rec_flags = 0, count = 0;
  std::int32_t p[3] = {}, d[3] = {};
};

RecordCase random_record(std::mt19937& rng) {
  std::uniform_int_distribution<int> pct(0, 99), coord(-(1 << 22), (1 << 22) - 1), inc(-4096, 4096);
  RecordCase c;
  c.depth = static_cast<std::uint32_t>(1 + rng() % 8);
  c.flights = static_cast<std::uint32_t>(1 + rng() % 10);
  c.ready = static_cast<std::uint32_t>(rng() % 3);
  c.flight_head = static_cast<std::uint32_t>(rng() % 16);
  c.ready_head = static_cast<std::uint32_t>(rng() % 16);
  const bool search = pct(rng) < 40, terminated = !search && pct(rng) < 30;
  c.flag_word = (search ? 1u : 0u) | (terminated ? 2u : 0u) | (static_cast<std::uint32_t>(rng()) & 0xffffff00u);
  c.rec_flags = static_cast<std::uint32_t>(rng() % 32);
  c.count = static_cast<std::uint32_t>(pct(rng) < 10 ? rng() % 65536 : 1 + rng() % 300);
  for (int k = 0; k < 3; ++k) {
    c.p[k] = pct(rng) < 10 ? coord(rng) : static_cast<std::int32_t>(rng() % (256 << 12));
    c.d[k] = inc(rng);
  }
  return c;
}

// record's paths by hand: the head LDI, LDI, LDI, AND, BEQD and 3 slots = 8;
//   a search: the pop 5 (ADDI, AND, STI, SUBI, STI), LDI, AND, BEQD and 3 slots 6;
//     its end (no threshold): RETSU = 8 + 5 + 6 + 4 = 23;
//     over the threshold: the advance 3 x 6 (LDI, MPYI, ADDI, LSH, ASH, STI), ANDN, STI, 3 LDI, CMPI,
//     BGED and 3 slots 8 = 8 + 5 + 6 + 18 + 2 + 8 = 47; issued: AND, LDI, STI, STI, ADDI, STI, LDI 7,
//     RETSU = 47 + 7 + 4 = 58; queued: LDI AR2 1 + 1 stalled (IR1 loaded in the last slot but one),
//     9 more, RETSU = 47 + 2 + 9 + 4 = 62;
//   a trace1: LDI, AND, BEQD and 3 slots 6 (the pop's ADDI and SUBI in them); its end: AND, STI, STI, AND,
//     LDINE, RETSU = 8 + 6 + 5 + 4 = 23 (forward or final, one count); a point: LDI, AND, LDINE, RETSU = 8 + 6 + 3 + 4 = 21
//     (dropped or not).
enum RPath { Dropped, Point, EndForward, EndFinal, SearchEnd, ThresholdIssued, ThresholdQueued, kRPaths };
const char* kRNames[] = {"dropped", "point", "end_forward", "end_final", "search_end", "threshold_issued", "threshold_queued"};
constexpr int kRCycles[kRPaths] = {21, 21, 23, 23, 23, 58, 62};
constexpr DspPath kRCharged[kRPaths] = {DspPath::RecordDropped,        DspPath::RecordPoint,     DspPath::RecordEndForward,
                                        DspPath::RecordEndFinal,       DspPath::RecordSearchEnd, DspPath::RecordThresholdIssued,
                                        DspPath::RecordThresholdQueued};

Outcome run_record(Simulator& sim, const Program& prog, const RecordCase& c) {
  Outcome o;
  auto fail = [&](const std::string& why) {
    o.ok = false;
    o.why = why;
    return o;
  };
  const std::uint32_t head = slot(3);
  const std::uint32_t st[14] = {c.ready,
                                c.ready_head,
                                (c.ready_head + c.ready) & kMask,
                                c.flights,
                                c.flight_head,
                                (c.flight_head + c.flights) & kMask,
                                0,
                                0,
                                8,
                                c.depth,
                                kMask,
                                kReadyRing,
                                kFlightRing,
                                kInboxRing};
  for (std::uint32_t i = 0; i < 14; ++i) sim.word(kState + i) = st[i];
  for (std::uint32_t i = 0; i < 16; ++i) sim.word(kFlightRing + i) = sim.word(kReadyRing + i) = 0x77777777u;
  sim.word(kFlightRing + c.flight_head) = head;
  for (std::uint32_t k = 0; k < 3; ++k) {
    sim.word(head + k) = static_cast<std::uint32_t>(c.p[k]);
    sim.word(head + 3 + k) = static_cast<std::uint32_t>(c.d[k]);
  }
  sim.word(head + 11) = c.flag_word;
  for (std::uint32_t i = 0; i < 13; ++i) sim.word(kRecord + i) = 0x5a5a5a5au;
  sim.word(kRecord + 10) = c.count;
  sim.word(kRecord + 12) = c.rec_flags;
  sim.set_int(AR0, static_cast<std::int32_t>(head));
  sim.set_int(AR1, static_cast<std::int32_t>(kRecord));
  sim.set_int(AR7, static_cast<std::int32_t>(kState));
  for (int r : {R2, R4, R5, R6, R7}) sim.set_int(r, 0x3c3c3c3c);  // nothing left from an earlier run
  RunStats s;
  try {
    s = sim.run(prog.label("record"), 500);
  } catch (const std::exception& e) {
    return fail(e.what());
  }
  o.cycles = s.cycles;
  o.stats = s;
  // record_for_head's rule.
  const bool search = c.flag_word & 1, terminated = c.flag_word & 2;
  const bool eos = c.rec_flags & kFlagEndOfSegment, over = c.rec_flags & kFlagThresholdExceeded;
  int want;
  if (search)
    want = !over ? SearchEnd : (c.flights - 1 < c.depth ? ThresholdIssued : ThresholdQueued);
  else if (eos)
    want = terminated ? EndFinal : EndForward;
  else
    want = terminated ? Dropped : Point;
  o.path = want;
  const std::int32_t action[kRPaths] = {0, 1, 2, 3, 2, 4, 5};
  if (sim.get_int(R1) != action[want]) return fail("the choice");
  auto w = [&](std::uint32_t i) { return sim.word(kState + i); };
  const bool pops = want >= EndForward;
  if (w(3) != c.flights - (pops ? 1 : 0) + (want == ThresholdIssued ? 1 : 0)) return fail("flights_.size()");
  if (w(4) != (pops ? (c.flight_head + 1) & kMask : c.flight_head)) return fail("flights_'s head");
  if ((want == EndForward || want == SearchEnd) && sim.get_int(R0) != static_cast<std::int32_t>(c.count)) return fail("k");
  if (want == ThresholdIssued || want == ThresholdQueued) {
    const FixedPoint3 p = render::advance({c.p[0], c.p[1], c.p[2]}, {c.d[0], c.d[1], c.d[2]}, c.count - 1u);
    if (static_cast<std::int32_t>(sim.word(head)) != p.x || static_cast<std::int32_t>(sim.word(head + 1)) != p.y ||
        static_cast<std::int32_t>(sim.word(head + 2)) != p.z)
      return fail("the point over the threshold");
    if (sim.word(head + 11) != (c.flag_word & ~1u)) return fail("previewing not cleared");
    const std::uint32_t ftail = (c.flight_head + c.flights) & kMask, rtail = (c.ready_head + c.ready) & kMask;
    if (want == ThresholdIssued) {
      if (sim.get_int(R0) != 7 || sim.word(kFlightRing + ftail) != head || w(5) != ((ftail + 1) & kMask) || w(0) != c.ready)
        return fail("issued");
    } else if (sim.word(kReadyRing + rtail) != head || w(2) != ((rtail + 1) & kMask) || w(0) != c.ready + 1 || w(5) != ftail) {
      return fail("queued");
    }
  } else if (w(0) != c.ready || w(2) != ((c.ready_head + c.ready) & kMask) || sim.word(head + 11) != c.flag_word) {
    return fail("ready_ or the flag word moved");
  }
  return o;
}

constexpr int kCases =
#ifdef DIV2A_SANITIZE
    4000;
#else
    20000;
#endif

}  // namespace

TEST_CASE("dispatch listing: the loop's choice against frame_software's rule", "[c40][differential]") {
  const Program prog = load_program(listing_dir() + "/dispatch.words");
  Simulator sim = make_simulator(0, kWait);
  sim.load(prog);
  std::mt19937 rng(51);
  int count[kDPaths] = {};
  AccessTally tally[kDPaths];
  for (int i = 0; i < kCases; ++i) {
    const Queues q = random_queues(rng);
    const Outcome o = run_dispatch(sim, prog, q, rng);
    INFO("case " << i << " path " << kDNames[o.path] << ": " << o.why);
    REQUIRE(o.ok);
    ++count[o.path];
    tally[o.path].add(o.stats);
    REQUIRE(o.cycles == static_cast<std::uint64_t>(kDCycles[o.path]));
  }
  for (int p = 0; p < kDPaths; ++p) {
    INFO(kDNames[p]);
    CHECK(count[p] > kCases / 200);
    // The machine charges the cycles less the STATUS read (a port access, charged apart).
    const machine::DspPathInfo& in = machine::info(kDCharged[p]);
    CHECK(std::string(in.path) == kDNames[p]);
    CHECK(kDCycles[p] == in.counted + in.accesses * (1 + kWait));
    CHECK_FALSE(tally[p].varied);
    CHECK(tally[p].fetches == static_cast<std::uint64_t>(in.fetches));
    CHECK(tally[p].data_accesses == static_cast<std::uint64_t>(in.data_accesses));
  }
}

TEST_CASE("dispatch listing: record_for_head's tree against its rule", "[c40][differential]") {
  const Program prog = load_program(listing_dir() + "/dispatch.words");
  Simulator sim = make_simulator(0, kWait);
  sim.load(prog);
  std::mt19937 rng(52);
  int count[kRPaths] = {};
  AccessTally tally[kRPaths];
  for (int i = 0; i < kCases; ++i) {
    const RecordCase c = random_record(rng);
    const Outcome o = run_record(sim, prog, c);
    INFO("case " << i << " path " << kRNames[o.path] << ": " << o.why);
    REQUIRE(o.ok);
    ++count[o.path];
    tally[o.path].add(o.stats);
    REQUIRE(o.cycles == static_cast<std::uint64_t>(kRCycles[o.path]));
  }
  for (int p = 0; p < kRPaths; ++p) {
    INFO(kRNames[p]);
    CHECK(count[p] > kCases / 200);
    const machine::DspPathInfo& in = machine::info(kRCharged[p]);
    CHECK(std::string(in.path) == kRNames[p]);
    CHECK(kRCycles[p] == in.counted);
    CHECK_FALSE(tally[p].varied);
    CHECK(tally[p].fetches == static_cast<std::uint64_t>(in.fetches));
    CHECK(tally[p].data_accesses == static_cast<std::uint64_t>(in.data_accesses));
  }
}

TEST_CASE("any one instruction of dispatch.asm dropped fails its tests", "[c40][differential]") {
  const Program prog = load_program(listing_dir() + "/dispatch.words");
  std::mt19937 rng(53);
  std::vector<Queues> queues;
  std::vector<RecordCase> records;
  for (int i = 0; i < 3000; ++i) {
    queues.push_back(random_queues(rng));
    records.push_back(random_record(rng));
  }
  int survivors = 0;
  for (const auto& [address, word] : prog.words) {
    if (word == 0x78800000u || word == 0x0c800000u) continue;  // RETSU; a NOP is its own mutant
    Simulator sim = make_simulator(0, kWait);
    sim.load(prog);
    sim.word(address) = 0x0c800000u;  // NOP
    bool detected = false;
    for (std::size_t i = 0; i < queues.size() && !detected; ++i) {
      const Outcome a = run_dispatch(sim, prog, queues[i], rng);
      const Outcome b = run_record(sim, prog, records[i]);
      detected = !a.ok || !b.ok || a.cycles != static_cast<std::uint64_t>(kDCycles[a.path]) ||
                 b.cycles != static_cast<std::uint64_t>(kRCycles[b.path]);
    }
    INFO("instruction at " << address << ": " << prog.objdump_text.at(address));
    CHECK(detected);
    survivors += detected ? 0 : 1;
  }
  CHECK(survivors == 0);
}
