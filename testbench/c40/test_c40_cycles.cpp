// Each counting rule alone, on a tiny program in testbench/c40/programs/ (assembled by the real
// assembler), with its cycles worked out by hand here from the rule (docs/c40.md gives the
// sources): the simulator's count must equal the hand count.
#include <catch2/catch.hpp>

#include "testbench/c40/c40_harness.hpp"

using namespace div2a::c40;
using namespace div2a::c40::test;

namespace {
Program program(const std::string& name) { return load_program(program_dir() + "/" + name + ".words"); }
}  // namespace

TEST_CASE("one cycle per instruction, a parallel pair one", "[c40][cycles]") {
  Simulator sim = make_simulator();
  const Program p = program("parallel_pair");
  sim.load(p);
  sim.set_int(AR0, kRam0);
  sim.set_int(AR1, kRam0 + 1);
  sim.store_float(kRam0, 3.0f);
  sim.store_float(kRam0 + 1, 5.0f);
  const RunStats s = sim.run(p.label("start"));
  // ldf 1 + ldf 1 + mpyf3||addf3 1 + retsu 4 = 7
  CHECK(s.cycles == 7);
  CHECK(s.instructions == 4);
  CHECK(sim.get_float(R0) == 15.0f);  // 3 * 5
  CHECK(sim.get_float(R2) == 3.0f);   // 2 + the old R0 (1): both halves read before either writes
}

TEST_CASE("standard branches take 4 cycles, delayed 1 with three slots", "[c40][cycles]") {
  Simulator sim = make_simulator();
  const Program p = program("branches");
  sim.load(p);
  sim.set_int(R0, 0);
  sim.set_int(R3, -5);
  const RunStats s = sim.run(p.label("start"));
  // cmpi 1 + bne (not taken) 4 + br 4 + bud 1 + three slots 3 + retsu 4 = 17
  CHECK(s.cycles == 17);
  CHECK(s.branch_cycles == 3 + 3 + 3);  // bne, br and retsu beyond their first cycle
  CHECK(sim.get_int(R1) == 2);          // the slots ran, the instruction after br did not
  CHECK(sim.get_int(R2) == 3);
  CHECK(sim.get_int(R3) == -5);  // the instruction after the slots did not run
}

TEST_CASE("a write to an auxiliary register delays its group's use for addressing", "[c40][cycles]") {
  Simulator sim = make_simulator();
  const Program p = program("conflict");
  sim.load(p);
  sim.set_int(AR1, kRam0);
  sim.set_int(AR5, kRam0);
  for (int i = 0; i < 4; ++i) sim.store_float(kRam0 + static_cast<std::uint32_t>(i), 1.0f);
  const RunStats s = sim.run(p.label("start"));
  // ldi 1, ldf 1+2, ldi 1, nop 1, ldf 1+1, ldi 1, nop 1, nop 1, ldf 1, ldi 1, ldf 1+2,
  // nop *ar5++ 1, ldf 1, retsu 4: 13 instructions of 1 + retsu 4 + 5 stalled = 22
  CHECK(s.conflict_stalls == 5);
  CHECK(s.cycles == 22);
}

TEST_CASE("wait states per memory region", "[c40][cycles]") {
  const Program p = program("wait_states");
  auto run = [&](int local_ws, int global_ws) {
    Simulator sim = make_simulator(local_ws, global_ws);
    sim.load(p);
    sim.set_int(AR0, kLocal);
    sim.set_int(AR1, kRam0);
    sim.set_int(AR2, kGlobal);
    sim.store_float(kLocal, 2.5f);
    sim.store_float(kRam0, 1.0f);
    const RunStats s = sim.run(p.label("start"));
    CHECK(sim.load_float(kGlobal) == 2.5f);
    return s;
  };
  // ldf (local) 1 + 2, ldf (RAM) 1, stf (global) 1 + 5, retsu 4 = 14
  CHECK(run(2, 5).cycles == 14);
  // no wait states: 1 + 1 + 1 + 4 = 7
  CHECK(run(0, 0).cycles == 7);
  CHECK(run(2, 5).wait_state_cycles == 7);
}

TEST_CASE("instruction fetch from a region with wait states", "[c40][cycles]") {
  const Program p = program("parallel_pair");
  Simulator sim;
  sim.add_region("code", 0, 0x100, 1);  // code in external memory with one wait state
  sim.add_region("ram0", kRam0, 0x100, 0);
  sim.load(p);
  sim.set_int(AR0, kRam0);
  sim.set_int(AR1, kRam0 + 1);
  sim.set_int(SP, kRam0 + 0x80);  // the stack on-chip: RETS's pop adds no wait state
  // 7 cycles as in the parallel-pair test, plus one wait state for each of the 4 fetches
  CHECK(sim.run(p.label("start")).cycles == 11);
}

TEST_CASE("fetches and data accesses per region: what wait states apply to", "[c40][cycles]") {
  const Program p = program("accesses");
  constexpr std::uint32_t kPeripherals = 0x00100000;  // SPRS038's peripheral addresses (ports, timers, DMA)
  auto run = [&](int code_ws, int local_ws, int port_ws) {
    Simulator sim;
    sim.add_region("code", 0, 0x100, code_ws);
    sim.add_region("ram0", kRam0, 0x400, 0);
    sim.add_region("ram1", kRam1, 0x400, 0);
    sim.add_region("local", kLocal, 0x400, local_ws);
    sim.add_region("peripherals", kPeripherals, 0x100, port_ws);
    sim.load(p);
    sim.set_int(AR0, kRam0);
    sim.set_int(AR1, kLocal);
    sim.set_int(AR2, kPeripherals + 0x41);
    sim.set_int(SP, kRam1 + 0x100);
    sim.word(kRam0) = 5;
    sim.word(kPeripherals + 0x41) = 7;
    const RunStats s = sim.run(p.label("start"));
    CHECK(sim.word(kLocal + 2) == 5);  // the RPTS'd store ran three times
    CHECK(sim.get_int(R1) == 12);      // 7 + 5
    return s;
  };
  // Run: ldi, rpts, sti x3, ldi, call, addi (sub), retsu (sub's), retsu.
  // Fetches: ldi, rpts, sti (once: RPTS fetches it once), ldi, call, addi, retsu, retsu = 8, all code.
  // Data accesses: ram0 2 (the two *ar0 reads), local 3 (the stores), peripherals 1 (the port
  // read), ram1 3 (call's push, the two pops) = 9.
  // Cycles with no wait states: ldi 1, rpts 4, sti 3, ldi 1, call 4, addi 1, retsu 4, retsu 4 = 22;
  // with 1 code, 2 local and 3 port wait states: 22 + 8 * 1 + 3 * 2 + 1 * 3 = 39.
  const RunStats s = run(1, 2, 3);
  CHECK(s.fetches == 8);
  CHECK(s.data_accesses == 9);
  CHECK(s.in("code").fetches == 8);
  CHECK(s.in("code").data_accesses == 0);
  CHECK(s.in("ram0").data_accesses == 2);
  CHECK(s.in("ram1").data_accesses == 3);
  CHECK(s.in("local").data_accesses == 3);
  CHECK(s.in("peripherals").data_accesses == 1);
  CHECK(s.in("ram0").fetches + s.in("ram1").fetches + s.in("local").fetches + s.in("peripherals").fetches == 0);
  CHECK(s.cycles == 39);
  CHECK(s.wait_state_cycles == 17);
  CHECK(run(0, 0, 0).cycles == 22);
}

TEST_CASE("RPTS and RPTB by trip count", "[c40][cycles]") {
  Simulator sim = make_simulator();
  const Program p = program("repeats");
  sim.load(p);
  const RunStats s = sim.run(p.label("start"));
  // ldf 1, rpts 4, addf x5 5, ldi 1, rptb 4, block (2 instructions) x3 6, ldi 1, rptbd 1,
  // slots 3, block (1 instruction) x2 2, retsu 4 = 32
  CHECK(s.cycles == 32);
  CHECK(sim.get_float(R0) == 11.0f);  // 5 + 2 * 3
  CHECK(sim.get_float(R1) == 2.0f);
}

TEST_CASE("RPTS fetches the repeated instruction once", "[c40][cycles]") {
  const Program p = program("repeats");
  Simulator sim;
  sim.add_region("code", 0, 0x100, 2);  // two wait states per fetch
  sim.add_region("ram1", kRam1, 0x100, 0);
  sim.set_int(SP, kRam1 + 0x80);  // the stack on-chip: RETS's pop adds no wait state
  sim.load(p);
  const RunStats s = sim.run(p.label("start"));
  // Executions: ldf, rpts, addf x5, ldi, rptb, the block's two x3, ldi, rptbd, three slots,
  // addf x2, retsu = 23. Fetches: all but the 4 repeats of the RPTS'd addf = 19 (the block's
  // words are fetched at each iteration: the C40's instruction cache is not modelled).
  // 32 cycles + 19 * 2 = 70
  CHECK(s.instructions == 23);
  CHECK(s.cycles == 70);
}

TEST_CASE("the User's Guide's delayed branch example", "[c40][cycles]") {
  Simulator sim = make_simulator();
  const Program p = program("delayed_branch_example");
  sim.load(p);
  sim.set_float(R1, 1.5f);
  sim.set_int(R2, 7);
  const RunStats s = sim.run(p.label("start"));
  // brd 1 + mpyf 1 + addf 1 + subf 1 + (and not run) + mpyf 1 + retsu 4 = 9
  CHECK(s.cycles == 9);
  CHECK(sim.get_int(R2) == 7);  // AND did not run
  CHECK(sim.executions(p.label("three")) == 1);
}

TEST_CASE("calibration: the sum of products under RPTS, one tap a cycle", "[c40][cycles]") {
  // TI's published throughput of this loop: one multiply and one add a cycle, the data sheet's
  // 40 MFLOPS at 50 ns (SPRS038, features), with RPTS's 4 cycles once (SPRU063 7.1). By hand:
  // mpyf3 1 + ldf 1 + rpts 4 + (N - 1) + addf 1 + retsu 4 = N + 10.
  const Program p = program("dot_product");
  for (int n : {2, 3, 8, 32, 100}) {
    Simulator sim = make_simulator();
    sim.load(p);
    double want = 0;
    for (int i = 0; i < n; ++i) {
      const float x = static_cast<float>(i + 1) * 0.5f, h = static_cast<float>(n - i) * 0.25f;
      sim.store_float(kRam0 + static_cast<std::uint32_t>(i), x);
      sim.store_float(kRam1 + static_cast<std::uint32_t>(i), h);
      want += static_cast<double>(x) * h;  // exact: small multiples of 1/8
    }
    sim.set_int(AR0, kRam0);
    sim.set_int(AR1, kRam1);
    sim.set_int(IR0, n - 2);
    const RunStats s = sim.run(p.label("dot"));
    INFO("N = " << n);
    CHECK(s.cycles == static_cast<std::uint64_t>(n + 10));
    CHECK(static_cast<double>(sim.get_float(R2)) == want);
  }
}

TEST_CASE("a delayed decrement-and-branch loop and a call", "[c40][cycles]") {
  Simulator sim = make_simulator();
  const Program p = program("call_and_loop");
  sim.load(p);
  const std::int32_t sp = sim.get_int(SP);
  const RunStats s = sim.run(p.label("start"));
  // ldi 1, ldi 1, four passes of (addi 1 + dbud 1 + three slots 3) 20, call 4, addi 1, retsu 4
  // (the subroutine's), retsu 4 = 35
  CHECK(s.cycles == 35);
  CHECK(sim.get_int(R0) == 14);   // four passes and the subroutine's 10
  CHECK(sim.get_int(AR0) == -1);  // the loop ends when the decrement goes below 0
  CHECK(sim.get_int(SP) == sp);   // the call's return address popped
  CHECK(sim.executions(p.label("sub")) == 1);
}
