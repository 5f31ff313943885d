// The two evaluations of the voxel processor against each other (docs/scheduler.md, "Evaluation
// levels"): the per-cycle reference, every stage every cycle from its registers of the cycle
// before, and the fast evaluation, each access through all its stages when it enters stage 1.
// Random instruction streams with random reader holds, bit flips in the banks while accesses
// are in flight, controller upsets and peeks run through both in lockstep; the records, the
// cycles, the statistics and the waveform's bytes must be the same. What the fast evaluation
// cannot make exact it refuses, with an error naming it, and those refusals are checked too.
#include <catch2/catch.hpp>

#include <unistd.h>

#include <cstdlib>
#include <fstream>
#include <iterator>
#include <random>
#include <sstream>
#include <stdexcept>
#include <string>

#include "testbench/vp_harness.hpp"
#include "volume/generators.hpp"

using namespace div2a;

namespace {
std::string temp_path(const std::string& name) {
  const char* dir = std::getenv("TMPDIR");
  return std::string(dir ? dir : "/tmp") + "/div2a_test_" + std::to_string(::getpid()) + "_" + name;
}
std::string slurp(const std::string& path) {
  std::ifstream f(path, std::ios::binary);
  return std::string(std::istreambuf_iterator<char>(f), std::istreambuf_iterator<char>());
}
vp::VoxelProcessorParams params(int clen, int p, int ilv, int processor, vp::Evaluation e, int result_fifo = kResultFifoDepth) {
  vp::VoxelProcessorParams q = vptest::params(clen, p, ilv, processor);
  q.evaluation = e;
  q.result_fifo_depth = result_fifo;
  return q;
}
bool same_statistics(const vp::VoxelProcessorStats& a, const vp::VoxelProcessorStats& b) {
  return a.issuing == b.issuing && a.within_instruction == b.within_instruction && a.structural_hazard == b.structural_hazard &&
         a.result_fifo_full == b.result_fifo_full && a.instruction_fifo_empty == b.instruction_fifo_empty &&
         a.instruction_fifo_fill == b.instruction_fifo_fill && a.result_fifo_fill == b.result_fifo_fill &&
         a.instructions == b.instructions && a.records == b.records;
}

struct Run {
  int clen, p, ilv, processor, result_fifo;
  std::size_t instructions;
  bool upset;
};
struct Outcome {
  std::size_t records = 0, flips = 0, flips_refused = 0, flips_mid_flight = 0, peeks = 0, peeks_refused = 0;
  std::uint64_t cycles = 0, held = 0;
};

// Both evaluations in lockstep: the same pushes, the same reader, the same faults at the same
// cycles; any difference fails at the cycle it appears.
Outcome differential(const Run& r, std::uint32_t seed) {
  vptest::fresh_simcontext();
  vp::VoxelProcessor fast("fast", params(r.clen, r.p, r.ilv, r.processor, vp::Evaluation::Fast, r.result_fifo));
  vp::VoxelProcessor ref("ref", params(r.clen, r.p, r.ilv, r.processor, vp::Evaluation::PerCycle, r.result_fifo));
  REQUIRE(fast.evaluation() == vp::Evaluation::Fast);
  REQUIRE(ref.evaluation() == vp::Evaluation::PerCycle);
  const Volume vol = make_random_volume(r.clen, seed);
  // The reference loads through every stage: its last row's stores are still in the FIFO when
  // store_volume returns (the fast one has issued them in bulk), so it runs until they are issued.
  fast.store_volume(vol);
  ref.store_volume(vol);
  while (ref.instruction_count() > 0) ref.step();
  REQUIRE(fast.cycle() == ref.cycle());
  CHECK(fast.statistics().issuing == ref.statistics().issuing);
  // (The bulk loading counts its FIFO as empty, the stages see it full: the fill histograms of
  // loading differ, and the machine resets the statistics after loading, as here.)
  fast.reset_statistics();
  ref.reset_statistics();
  const std::string vcd_fast = temp_path("eval_fast.vcd"), vcd_ref = temp_path("eval_ref.vcd");
  const std::uint64_t first = fast.cycle() + 50, last = first + 6000;
  fast.enable_tracing(vcd_fast, first, last);
  ref.enable_tracing(vcd_ref, first, last);
  fast.set_lockstep_check(true);
  ref.set_lockstep_check(true);
  const std::vector<Instruction> program = vptest::random_program(fast.geometry(), seed + 1, r.instructions);
  std::mt19937 rng(seed * 7919u + 13u);
  std::uniform_int_distribution<int> percent(0, 99), bit(0, 19), coord(0, r.clen - 1);
  if (r.upset) {
    const std::uint64_t at = fast.cycle() + 500 + static_cast<std::uint64_t>(percent(rng)) * 37;
    const int chip = percent(rng) % 3, field = percent(rng) % 5;
    fast.inject_controller_upset(chip, at, field);
    ref.inject_controller_upset(chip, at, field);
  }
  Outcome o;
  std::size_t next = 0;
  int read_percent = 100;  // the reader's mood: changes every few hundred cycles (holds come from slow phases)
  const std::uint64_t start = fast.cycle(), limit = 40 * r.instructions + 20000;
  while (fast.cycle() - start < limit) {
    while (next < program.size()) {
      const bool a = fast.push(program[next]), b = ref.push(program[next]);
      REQUIRE(a == b);
      if (!a) break;
      ++next;
    }
    if (next == program.size() && fast.idle() && fast.result_count() == 0) break;
    if (percent(rng) < 2) {  // a bit flip, often with accesses in flight
      // Half of them at a voxel of an octet just issued or about to be (so that an access in
      // flight meets the flipped word), half anywhere.
      Voxel3 v{coord(rng), coord(rng), coord(rng)};
      if (next > 0 && percent(rng) < 50) {
        const Instruction& recent = program[next - 1 - static_cast<std::size_t>(percent(rng)) % std::min<std::size_t>(next, 4)];
        const int dx = percent(rng) & 1, dy = percent(rng) & 1, dz = percent(rng) & 1;
        v = Voxel3{coord_int(recent.point.x) + dx, coord_int(recent.point.y) + dy, coord_int(recent.point.z) + dz};
        if (recent.op == Opcode::StoreValue || recent.op == Opcode::StoreSegment || recent.op == Opcode::StoreBoth ||
            recent.op == Opcode::ReadVoxel)
          v = recent.voxel;
      }
      const int b = bit(rng);
      REQUIRE(ref.sram_bit_flip_refusal(v).empty());  // the reference makes every flip
      const std::string why = fast.sram_bit_flip_refusal(v);
      if (!why.empty()) {
        ++o.flips_refused;
        INFO(why);
        CHECK(why.find("SRAM bit flip") != std::string::npos);
      } else {
        int b1 = 0, b2 = 0;
        std::uint32_t a1 = 0, a2 = 0;
        const bool kept = fast.inject_sram_bit_flip(v, b, b1, a1);
        REQUIRE(kept == ref.inject_sram_bit_flip(v, b, b2, a2));
        if (kept) {
          ++o.flips;
          o.flips_mid_flight += !fast.idle();
          REQUIRE((b1 == b2 && a1 == a2));
        }
      }
    }
    if (percent(rng) < 3) {  // peeks: exact, or refused by the fast evaluation
      ++o.peeks;
      const int which = percent(rng) % 3;
      const auto what = which == 0   ? vp::VoxelProcessor::Peek::Threshold
                        : which == 1 ? vp::VoxelProcessor::Peek::Lut
                                     : vp::VoxelProcessor::Peek::Bank;
      REQUIRE(ref.peek_refusal(what).empty());
      if (!fast.peek_refusal(what).empty()) {
        ++o.peeks_refused;
      } else if (which == 0) {
        REQUIRE(fast.threshold() == ref.threshold());
      } else if (which == 1) {
        const int i = percent(rng) * 2;
        REQUIRE(fast.lut_entry(i) == ref.lut_entry(i));
      } else {
        const int b = percent(rng) % kBankCount;
        const std::uint32_t a = static_cast<std::uint32_t>(rng() % fast.bank(b).depth());
        const vp::BankWord x = fast.bank_word(b, a), y = ref.bank_word(b, a);
        REQUIRE((x.value == y.value && x.segment == y.segment));
      }
    }
    fast.step();
    ref.step();
    REQUIRE(fast.cycle() == ref.cycle());
    INFO("cycle " << fast.cycle());
    REQUIRE(fast.held() == ref.held());
    o.held += fast.held();
    REQUIRE(fast.result_count() == ref.result_count());
    REQUIRE(fast.instruction_count() == ref.instruction_count());
    if (fast.cycle() % 256 == 0) read_percent = std::array<int, 4>{100, 50, 10, 0}[static_cast<std::size_t>(percent(rng) % 4)];
    if (fast.result_count() > 0 && percent(rng) < read_percent) {
      REQUIRE(fast.result_head() == ref.result_head());
      fast.flush();
      ref.flush();
      ++o.records;
    }
  }
  o.cycles = fast.cycle() - start;
  if (!r.upset) REQUIRE(next == program.size());
  REQUIRE(fast.lockstep_mismatch().has_value() == ref.lockstep_mismatch().has_value());
  if (fast.lockstep_mismatch()) {
    CHECK(fast.lockstep_mismatch()->cycle == ref.lockstep_mismatch()->cycle);
    CHECK(fast.lockstep_mismatch()->what == ref.lockstep_mismatch()->what);
  }
  CHECK(same_statistics(fast.statistics(), ref.statistics()));
  const std::uint64_t bytes = fast.finish_tracing();
  CHECK(bytes == ref.finish_tracing());
  CHECK(bytes > 100000);
  const bool same_vcd = slurp(vcd_fast) == slurp(vcd_ref);
  for (const std::string& f : {vcd_fast, vcd_ref}) {
    std::remove(f.c_str());
    std::remove((f.substr(0, f.size() - 4) + ".gtkw").c_str());
  }
  CHECK(same_vcd);
  return o;
}
}  // namespace

TEST_CASE(
    "evaluations: the per-cycle reference and the fast evaluation agree on random streams with reader holds, "
    "flips in flight and upsets",
    "[vp][evaluation]") {
  const Run runs[] = {
      {32, 4, 1, 1, kResultFifoDepth, 6000, false},
      {32, 2, 2, 0, 4, 6000, false},  // a short result FIFO: many holds
      {32, 8, 1, 5, 1, 4000, false},  // one entry: the pipeline holds behind nearly every record
      {32, 4, 1, 2, kResultFifoDepth, 3000, true},
      {32, 1, 1, 0, 6, 3000, true},
  };
  std::uint32_t seed = 11;
  Outcome total;
  for (const Run& r : runs) {
    INFO("clen " << r.clen << " p " << r.p << " ilv " << r.ilv << " processor " << r.processor << " result FIFO " << r.result_fifo
                 << (r.upset ? ", with an upset" : "") << ", seed " << seed);
    const Outcome o = differential(r, seed++);
    total.records += o.records;
    total.flips += o.flips;
    total.flips_refused += o.flips_refused;
    total.flips_mid_flight += o.flips_mid_flight;
    total.peeks += o.peeks;
    total.peeks_refused += o.peeks_refused;
    total.cycles += o.cycles;
    total.held += o.held;
  }
  std::printf(
      "[evaluation] %llu cycles (%llu held), %zu records, %zu flips (%zu with work in flight, %zu refused), "
      "%zu peeks (%zu refused)\n",
      static_cast<unsigned long long>(total.cycles), static_cast<unsigned long long>(total.held), total.records, total.flips,
      total.flips_mid_flight, total.flips_refused, total.peeks, total.peeks_refused);
  // The comparison must have exercised what it claims: holds, flips made while accesses were in
  // flight, and refusals.
  CHECK(total.held > 1000);
  CHECK(total.flips_mid_flight > 20);
  CHECK(total.flips_refused > 5);
  CHECK(total.peeks > total.peeks_refused);
  CHECK(total.peeks_refused > 5);
}

TEST_CASE("evaluations: the fast evaluation refuses what it cannot make exact, naming it, the reference makes it",
          "[vp][evaluation]") {
  // (Every throw here is before any SystemC run: AddressSanitizer, google/sanitizers#189.)
  vptest::fresh_simcontext();
  vp::VoxelProcessor fast("fast", params(32, 2, 1, 0, vp::Evaluation::Fast));
  vp::VoxelProcessor ref("ref", params(32, 2, 1, 0, vp::Evaluation::PerCycle));
  Instruction lt;
  lt.op = Opcode::LoadThreshold;
  lt.value = 1234;
  for (vp::VoxelProcessor* m : {&fast, &ref}) {
    REQUIRE(m->push(lt));
    m->run(5);  // the load threshold is in stage 5: it takes effect at stage 13
  }
  CHECK_THROWS_WITH(fast.threshold(), Catch::Contains("threshold register") && Catch::Contains("a load threshold") &&
                                          Catch::Contains("past stage 5 "));
  CHECK(ref.threshold() == kValueMax);                    // the clocked register still holds its old value
  for (vp::VoxelProcessor* m : {&fast, &ref}) m->run(8);  // stage 13 has taken it
  CHECK(fast.threshold() == 1234);
  CHECK(ref.threshold() == 1234);

  Instruction w;
  w.op = Opcode::LutWrite;
  w.lut_index = 7;
  w.lut = LutEntry{1, 2, 3, 4, 5};
  Instruction s;
  s.op = Opcode::StoreBoth;
  s.voxel = Voxel3{3, 4, 5};
  s.value = 99;
  s.segment = 9;
  for (vp::VoxelProcessor* m : {&fast, &ref}) {
    REQUIRE(m->push(w));
    REQUIRE(m->push(s));
    m->run(2);  // the LUT write in stage 2, the store in stage 1 (about to be in stage 2)
  }
  CHECK_THROWS_WITH(fast.lut_entry(7), Catch::Contains("lookup table") && Catch::Contains("a LUT write"));
  CHECK(ref.lut_entry(7) == LutEntry{});
  CHECK_THROWS_WITH(fast.bank_word(0, 0), Catch::Contains("banks") && Catch::Contains("a store"));
  int bank = 0;
  std::uint32_t address = 0;
  CHECK_THROWS_WITH(fast.inject_sram_bit_flip(Voxel3{3, 4, 5}, 0, bank, address),
                    Catch::Contains("SRAM bit flip") && Catch::Contains("a store") && Catch::Contains("past stage 1 "));
  CHECK(fast.sram_bit_flip_refusal(Voxel3{3, 4, 4}).empty());            // another word: exact
  REQUIRE(ref.inject_sram_bit_flip(Voxel3{3, 4, 5}, 0, bank, address));  // before the store's stage 4
  for (vp::VoxelProcessor* m : {&fast, &ref}) m->run(40);
  CHECK(ref.bank_word(bank, address).value == 99);  // the store came after the flip
  CHECK(fast.bank_word(bank, address).value == 99);
  CHECK(fast.lut_entry(7) == LutEntry{1, 2, 3, 4, 5});
}
