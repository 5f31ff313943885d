// Structure of the SystemC voxel processor: the memory map over the real bank arrays, the
// controller copies in lockstep (and a fault caught), the 27-bit control vector, the pins.
#include <catch2/catch.hpp>

#include <random>

#include "golden/addressing.hpp"
#include "testbench/vp_harness.hpp"
#include "voxel_processor/control_vector.hpp"
#include "voxel_processor/multiplexor.hpp"
#include "volume/generators.hpp"

using namespace div2a;

namespace {
using vptest::params;
}  // namespace

TEST_CASE("stores land in the banks exactly where the documented memory map says", "[vp][addressing]") {
  for (auto c : {std::array<int, 4>{64, 4, 1, 1}, std::array<int, 4>{64, 2, 4, 0}, std::array<int, 4>{32, 8, 1, 6}}) {
    vptest::fresh_simcontext();
    vp::VoxelProcessor m("vp", params(c[0], c[1], c[2], c[3]));
    const Volume vol = make_random_volume(c[0], 99);
    std::vector<Instruction> program = vptest::load_program(vol);
    REQUIRE(vptest::drive(m, program).finished);
    const Geometry& g = m.geometry();
    // Every word the map gives a voxel holds that voxel; every other word is still zero.
    std::vector<std::vector<std::uint8_t>> used(kBankCount, std::vector<std::uint8_t>(g.bank_depth, 0));
    long checked = 0;
    for (int z = -2; z < g.clen + 2; ++z)
      for (int y = -2; y < g.clen + 2; ++y)
        for (int x = -2; x < g.clen + 2; ++x) {
          const Voxel3 v{x, y, z};
          const auto loc = golden::locate(g, c[3], v);
          if (!loc) continue;
          used[static_cast<std::size_t>(loc->bank)][loc->address] = 1;
          REQUIRE(m.bank(loc->bank).peek_value(loc->address) == vol.value_at(v));
          REQUIRE(m.bank(loc->bank).peek_segment(loc->address) == vol.segment_at(v));
          ++checked;
        }
    bool rest_zero = true;
    for (int b = 0; b < kBankCount; ++b)
      for (std::uint32_t a = 0; a < g.bank_depth; ++a)
        if (!used[static_cast<std::size_t>(b)][a])
          rest_zero &= m.bank(b).peek_value(a) == 0 && m.bank(b).peek_segment(a) == 0;
    CHECK(rest_zero);
    CHECK(checked > 0);
  }
}

TEST_CASE("the control vector is 27 bits", "[vp][control]") {
  CHECK(vp::ControlVector::kBits == 27);
  vp::ControlVector cv(0xFFFFFFFFu);
  CHECK(cv.bits() == (1u << 27) - 1);
  cv.set(vp::ControlVector::kGradientPoint, 5, 3);
  CHECK(cv.gradient_point() == 5);
  cv.set(vp::ControlVector::kAccess, vp::ControlVector::kVoxelRead, 2);
  CHECK(cv.access() == vp::ControlVector::kVoxelRead);
  CHECK(cv.flag(vp::ControlVector::kTag));
}

TEST_CASE("the three controller copies stay in step over a mixed stream", "[vp][lockstep]") {
  vptest::fresh_simcontext();
  vp::VoxelProcessor m("vp", params(64, 4, 2, 2));
  m.set_lockstep_check(true);
  const auto program = vptest::random_program(m.geometry(), 5, 20000);
  REQUIRE(vptest::drive(m, program).finished);
  CHECK_FALSE(m.lockstep_mismatch());
}

TEST_CASE("an upset in one controller copy is caught by the lockstep check in its cycle", "[vp][lockstep][fault]") {
  for (int chip = 0; chip < 3; ++chip)
    for (int field = 0; field < 5; ++field) {
      vptest::fresh_simcontext();
      vp::VoxelProcessor m("vp", params(64, 4, 2, 2));
      m.set_lockstep_check(true);
      const std::uint64_t at = 1000 + static_cast<std::uint64_t>(37 * field);
      m.inject_controller_upset(chip, at, field);
      const auto program = vptest::random_program(m.geometry(), 6, 2000);
      vptest::drive(m, program, 1, 200000);
      INFO("chip " << chip << ", field " << field);
      if (field >= 3) {  // the tag and the instruction count are live in every cycle
        REQUIRE(m.lockstep_mismatch());
        CHECK(m.lockstep_mismatch()->cycle == at);
      } else if (m.lockstep_mismatch()) {  // busy, opcode, phase: caught, or overwritten unseen
        CHECK(m.lockstep_mismatch()->cycle >= at);
      }
    }
}

TEST_CASE("pin report: each chip's signal pins from its ports", "[vp][pins]") {
  vptest::fresh_simcontext();
  vp::VoxelProcessor m("vp", params(256, 16, 1));  // 18 address lines for 256K-deep banks
  const auto report = m.pin_report();
  REQUIRE(report.size() == 3);
  int all = 0;
  for (const auto& c : report) {
    int sum = 0;
    for (const auto& g : c.groups) sum += g.second;
    CHECK(sum == c.signal_pins);
    all += c.signal_pins;
    std::printf("[pins] %s: %d signal pins, %d with one power pair per 20 (paper: AG 244, VI 190, SI 148)\n",
                c.chip.c_str(), c.signal_pins, c.signal_pins + 2 * ((c.signal_pins + 19) / 20));
  }
  // The three chips together need more signal pins than the one-chip design of 3.2 (472):
  // the ports go to all three and the chips talk to each other.
  CHECK(all > 472);
}

TEST_CASE("loading by store_volume equals running every store through the stages", "[vp][load]") {
  // p 2 (no row run skipped), p 8 and p 16 (most runs of a row skipped: subcube sums far from
  // the processor's residue).
  struct Case {
    int clen, p, ilv, processor;
  };
  const Case c = GENERATE(Case{32, 2, 1, 1}, Case{64, 8, 2, 3}, Case{64, 16, 1, 13});
  INFO("clen " << c.clen << " p " << c.p << " ilv " << c.ilv << " processor " << c.processor);
  const Volume vol = make_random_volume(c.clen, 5);
  const auto program_after = [](const vp::VoxelProcessor& m) { return vptest::random_program(m.geometry(), 9, 3000); };
  vptest::fresh_simcontext();
  vp::VoxelProcessor a("a", params(c.clen, c.p, c.ilv, c.processor));
  a.set_lockstep_check(true);
  const auto ra = vptest::drive(a, vptest::load_program(vol));
  vptest::fresh_simcontext();
  vp::VoxelProcessor b("b", params(c.clen, c.p, c.ilv, c.processor));
  b.set_lockstep_check(true);
  const std::uint64_t cycles = b.store_volume(vol);
  CHECK(cycles == static_cast<std::uint64_t>(c.clen) * c.clen * c.clen);
  CHECK(ra.cycles == cycles + (vp::kStageFifoWrite - vp::kStageIssue));  // the stepped load also drains
  for (int bank = 0; bank < kBankCount; ++bank)
    for (std::uint32_t addr = 0; addr < a.geometry().bank_depth; ++addr) {
      REQUIRE(a.bank(bank).peek_value(addr) == b.bank(bank).peek_value(addr));
      REQUIRE(a.bank(bank).peek_segment(addr) == b.bank(bank).peek_segment(addr));
    }
  // The same program afterwards: the same records and cycles, the controllers still in step.
  const auto pa = vptest::drive(a, program_after(a));
  const auto pb = vptest::drive(b, program_after(b));
  CHECK(pa.records == pb.records);
  CHECK(pa.cycles == pb.cycles);
  CHECK_FALSE(a.lockstep_mismatch());
  CHECK_FALSE(b.lockstep_mismatch());
}

TEST_CASE("the multiplexor's butterfly stages route corner d from bank d xor m", "[vp][mux]") {
  std::mt19937 rng(7);
  for (int trial = 0; trial < 200; ++trial) {
    std::array<VoxelValue, 8> values;
    std::array<SegmentNumber, 8> segments;
    for (int d = 0; d < 8; ++d) {
      values[static_cast<std::size_t>(d)] = static_cast<VoxelValue>(rng() & kValueMax);
      segments[static_cast<std::size_t>(d)] = static_cast<SegmentNumber>(rng() & 0xFF);
    }
    for (int m = 0; m < 8; ++m) {
      std::array<std::int32_t, 8> octet{};
      vp::route_octet(values, m, octet);
      const std::array<SegmentNumber, 8> seg = vp::route_octet(segments, m);
      for (int d = 0; d < 8; ++d) {
        REQUIRE(octet[static_cast<std::size_t>(d)] == values[static_cast<std::size_t>(d ^ m)]);
        REQUIRE(seg[static_cast<std::size_t>(d)] == segments[static_cast<std::size_t>(d ^ m)]);
      }
    }
  }
}
