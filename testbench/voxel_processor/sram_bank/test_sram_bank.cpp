// One SRAM bank alone (models/voxel_processor/sram_bank/, paper 3.3): driven through its pins by a
// stand-in for R3 and the VI's and SI's store lines, against values worked out by hand from the
// paper's word: a 12-bit value and an 8-bit segment number with a write enable each, a chip
// select per bank, and zero on the data lines of a deselected bank.
#include <catch2/catch.hpp>

#include <unistd.h>

#include <algorithm>
#include <cstdint>
#include <fstream>
#include <stdexcept>

#include "testbench/voxel_processor/chip_stand_ins.hpp"
#include "testbench/vp_harness.hpp"
#include "voxel_processor/sram_bank/sram_bank.hpp"

using namespace div2a;

namespace {

constexpr int kIndex = 5;  // the bank under test: bit 5 of the chip selects and write enables
constexpr std::uint8_t kMe = 1u << kIndex;
constexpr int kAddressBits = 4;

struct Bench {
  vptest::StandIn r3{"r3", kAddressBits};
  vp::SramBank bank{"bank5", kIndex, 1u << kAddressBits, kAddressBits, 20.0};
  Bench() {
    bank.commandIn.bind(r3.command, "bank address, CS, WE value, WE segment (x8)", kBankCount);
    bank.storeValueIn.bind(r3.store_value);
    bank.storeSegmentIn.bind(r3.store_segment);
  }
  // One access cycle: the command on R3's lines (address in this bank's lane), the store data.
  vp::BankWord cycle(std::uint32_t address, std::uint8_t cs, std::uint8_t we_value = 0, std::uint8_t we_segment = 0,
                     VoxelValue value = 0, SegmentNumber segment = 0) {
    vp::MemoryCommand c;
    c.address.fill(address ^ 1u);  // the other lanes point elsewhere: the bank takes its own
    c.address[kIndex] = address;
    c.cs = cs;
    c.we_value = we_value;
    c.we_segment = we_segment;
    r3.command.write(c);
    r3.store_value.write(value);
    r3.store_segment.write(segment);
    bank.cycle();
    return bank.dataOut.read();
  }
};

}  // namespace

TEST_CASE("SRAM bank: the value and the segment number are written by their own enables and read back together",
          "[vp][sram_bank]") {
  vptest::fresh_simcontext();
  Bench b;
  b.cycle(3, kMe, kMe, 0, 0xABC, 0x77);  // value only: the segment lines' 0x77 is not written
  vp::BankWord w = b.cycle(3, kMe);
  CHECK(w.value == 0xABC);
  CHECK(w.segment == 0);
  b.cycle(3, kMe, 0, kMe, 0x111, 0x5A);  // segment only
  w = b.cycle(3, kMe);
  CHECK(w.value == 0xABC);
  CHECK(w.segment == 0x5A);
  b.cycle(3, kMe, kMe, kMe, 0xFFF, 0xFF);  // both, the largest of each
  w = b.cycle(3, kMe);
  CHECK(w.value == 0xFFF);
  CHECK(w.segment == 0xFF);
  // The words beside it (three bytes each, packed) are untouched, and still zero from reset.
  for (std::uint32_t a : {2u, 4u}) {
    w = b.cycle(a, kMe);
    CHECK(w.value == 0);
    CHECK(w.segment == 0);
  }
  CHECK(b.bank.peek_value(3) == 0xFFF);
  CHECK(b.bank.peek_segment(3) == 0xFF);
  CHECK(b.bank.writes() == 3u);
  CHECK(b.bank.reads() == 5u);
}

TEST_CASE("SRAM bank: deselected, it drives zero, writes nothing and counts nothing, the other banks' enables are not its own",
          "[vp][sram_bank]") {
  vptest::fresh_simcontext();
  Bench b;
  b.cycle(7, kMe, kMe, kMe, 0x321, 0x12);
  const std::uint8_t others = static_cast<std::uint8_t>(~kMe);
  vp::BankWord w = b.cycle(7, others);  // another bank's chip select
  CHECK(w.value == 0);
  CHECK(w.segment == 0);
  b.cycle(7, others, others, others, 0x999, 0x99);  // the other banks' write enables
  b.cycle(7, 0, kMe, kMe, 0x999, 0x99);             // its write enables without its chip select
  w = b.cycle(7, kMe);
  CHECK(w.value == 0x321);
  CHECK(w.segment == 0x12);
  CHECK(b.bank.writes() == 1u);
  CHECK(b.bank.reads() == 1u);
}

TEST_CASE("SRAM bank: every word reads zero after reset, and an address beyond the bank is a model error", "[vp][sram_bank]") {
  vptest::fresh_simcontext();
  Bench b;
  for (std::uint32_t a = 0; a < 16; ++a) {
    const vp::BankWord w = b.cycle(a, kMe);
    CHECK(w.value == 0);
    CHECK(w.segment == 0);
  }
  CHECK_THROWS_AS(b.cycle(16, kMe), std::logic_error);
  // One bit flipped (bits 0..11 the value, 12..19 the segment): the word reads with it.
  b.bank.flip_bit(9, 11);
  b.bank.flip_bit(9, 12);
  const vp::BankWord w = b.cycle(9, kMe);
  CHECK(w.value == 0x800);
  CHECK(w.segment == 0x01);
}

namespace {
// This process's resident memory, from /proc/self/statm (its second field, in pages).
std::size_t resident_bytes() {
  std::ifstream f("/proc/self/statm");
  std::size_t size = 0, resident = 0;
  f >> size >> resident;
  return resident * static_cast<std::size_t>(sysconf(_SC_PAGESIZE));
}
}  // namespace

TEST_CASE("SRAM bank: its array is not written at construction (the kernel's zero pages), and reads zero until stored",
          "[vp][sram_bank]") {
  // Elaboration builds 128 banks at the paper's size and cannot stop for Ctrl-C: a bank that
  // wrote its 12 MB here would make it 128 times slower than the loading's page-by-page writes.
  vptest::fresh_simcontext();
  constexpr std::uint32_t kDepth = 1u << 22;  // 4M words, 12 MB
  const std::size_t before = resident_bytes();
  vp::SramBank bank("large_bank", kIndex, kDepth, 22, 20.0);
  const std::size_t after = resident_bytes();
  CHECK(after - std::min(after, before) < (1u << 20));
  for (std::uint32_t a : {0u, 1u, kDepth / 2, kDepth - 1}) {
    CHECK(bank.peek_value(a) == 0);
    CHECK(bank.peek_segment(a) == 0);
  }
  bank.poke_value(kDepth - 1, 0xFFF);  // the last word, and the spare byte after it
  CHECK(bank.peek_value(kDepth - 1) == 0xFFF);
  CHECK(bank.peek_segment(kDepth - 1) == 0);
  CHECK(bank.peek_value(kDepth - 2) == 0);
}
