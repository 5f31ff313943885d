// One of the eight voxel memory banks (paper 3.3): a static RAM of 12-bit values and 8-bit
// segment numbers, stage 4 of the pipeline. Own data in the first half, replicated data in the
// second (3.4); the address comes from R3. Reset clears it to zero (the zero border relies on it).
#pragma once

#include <cstdint>
#include <cstring>
#include <stdexcept>
#include <string>
#include <utility>
#include <vector>

#include <systemc>

#include "common/formats.hpp"
#include "common/zeroed_bytes.hpp"
#include "voxel_processor/chip_wires.hpp"
#include "voxel_processor/ports.hpp"

namespace div2a::vp {

class SramBank : public Chip {
 public:
  // Pins: its address, chip select and write enables from R3 (lane `index` of the command), the
  // data lines (value to the VI, segment to the SI), and the data the VI and SI drive for a
  // store (the same lines, in the other direction).
  InPort<MemoryCommand> commandIn;
  InPort<VoxelValue> storeValueIn;
  InPort<SegmentNumber> storeSegmentIn;
  OutPort<BankWord> dataOut;

  // Without storage (the loosely-timed evaluation, which reads the golden's memory instead) the
  // bank keeps its pins and counters and refuses every read of its words.
  SramBank(sc_core::sc_module_name name, int index, std::uint32_t depth, int address_bits, double access_time_ns,
           bool storage = true)
      : Chip(name),
        commandIn(*this, "command_from_r3", {{"address, CS, WE value, WE segment", address_bits + 3}}),
        storeValueIn(*this, "store_value_from_vi", {}),
        storeSegmentIn(*this, "store_segment_from_si", {}),
        dataOut(*this, "data_to_vi_si", {{"value lines", kValueBits}, {"segment lines", kSegmentBits}}),
        index_(static_cast<std::size_t>(index)),
        select_bit_(static_cast<std::uint8_t>(1u << index)),
        bytes_(storage ? 3 * static_cast<std::size_t>(depth) + 1 : 0),
        depth_(depth),
        access_time_ns_(access_time_ns) {}

  // Stage 4 for one access: what the bank's pins say. A read drives the data lines (zero when
  // deselected), a write takes the store data from the VI and SI.
  void cycle() {
    const MemoryCommand& c = commandIn.read();
    BankWord& out = dataOut.drive();
    if ((c.we_value | c.we_segment) & select_bit_) {
      access(c.address[index_], c.cs & select_bit_, c.we_value & select_bit_, c.we_segment & select_bit_, storeValueIn.read(),
             storeSegmentIn.read(), out.value, out.segment);
      return;
    }
    read(c.address[index_], c.cs & select_bit_, out.value, out.segment);
  }

  // One access cycle. A deselected bank drives nothing: the data lines read as zero.
  void access(std::uint32_t address, bool cs, bool we_value, bool we_segment, VoxelValue wvalue, SegmentNumber wsegment,
              VoxelValue& rvalue, SegmentNumber& rsegment) {
    rvalue = 0;
    rsegment = 0;
    if (!cs) return;
    check(address);
    std::uint32_t w = word(address);
    if (we_value || we_segment) {
      if (we_value) w = (w & ~kValueMask) | (static_cast<std::uint32_t>(wvalue) & kValueMask);
      if (we_segment) w = (w & kValueMask) | static_cast<std::uint32_t>(wsegment) << kValueBits;
      set_word(address, w);
      ++writes_;
      return;
    }
    ++reads_;
    rvalue = value_of(w);
    rsegment = segment_of(w);
  }
  // A read cycle (no write enable), the same as access() without a branch on the chip select
  // (a deselected bank's address lines hold the last address R3 drove on them, always one of
  // the bank's; its data lines read zero).
  void read(std::uint32_t address, bool cs, VoxelValue& rvalue, SegmentNumber& rsegment) {
    check(address);
    const std::uint32_t w = word(address) & (0u - static_cast<std::uint32_t>(cs));
    reads_ += cs;
    rvalue = value_of(w);
    rsegment = segment_of(w);
  }

  std::uint32_t depth() const { return depth_; }
  double access_time_ns() const { return access_time_ns_; }
  // Access cycles with this bank's chip select active, since construction (loading included): the
  // energy model's action counts (docs/cost.md). A deselected bank draws only its standby current
  // and counts nothing.
  std::uint64_t reads() const { return reads_; }
  // The loosely-timed evaluation's estimate of the reads its accesses would make (its banks have
  // no storage and see no access): counted here, so that the energy model reads every level alike.
  void count_reads(std::uint64_t n) { reads_ += n; }
  std::uint64_t writes() const { return writes_; }
  // Test and fault-injection access to the array (a bit flip in a bank). Either marks the bank
  // altered: its words are no longer what its pins wrote (a kept loading must not take them).
  VoxelValue peek_value(std::uint32_t a) const { return value_of(checked_word(a)); }
  SegmentNumber peek_segment(std::uint32_t a) const { return segment_of(checked_word(a)); }
  void poke_value(std::uint32_t a, VoxelValue v) {
    set_word(a, (word(a) & ~kValueMask) | (v & kValueMask));
    altered_ = true;
  }
  // Bits 0..11 are the value, 12..19 the segment number of the word.
  void flip_bit(std::uint32_t a, int bit) {
    set_word(a, checked_word(a) ^ 1u << bit);
    altered_ = true;
  }
  bool altered() const { return altered_; }

  // The array goes to a later bank with the same loading (simulation/load_cache.hpp) by moving it,
  // never by a copy: at the paper's size a copy of the 128 banks is 100 MB more at the peak.
  // Afterwards the bank has no words and refuses every access (depth 0): a model error.
  ZeroedBytes take_storage() noexcept {
    depth_ = 0;
    return std::move(bytes_);
  }
  // Only into a bank nothing has accessed yet, with an array of the same size (a model error
  // otherwise, and `from` is left as it was). The bank's own array goes, and with it what a poke
  // wrote there (an SRAM bit flip's check at elaboration, which the loading would overwrite).
  void restore(ZeroedBytes& from, std::uint64_t reads, std::uint64_t writes) {
    if (from.size() != bytes_.size() || bytes_.empty() || reads_ != 0 || writes_ != 0)
      throw std::logic_error(std::string(name()) + ": a reused loading does not fit this bank (depth, or accessed already)");
    bytes_ = std::exchange(from, ZeroedBytes{});
    reads_ = reads;
    writes_ = writes;
    altered_ = false;
  }
  // For the tests: the array's address (the one a kept loading holds, not a copy) and its bytes.
  const std::uint8_t* storage() const { return bytes_.data(); }
  std::vector<std::uint8_t> copy_words() const {
    checked_word(0);
    return bytes_.copy();
  }

 private:
  // A bank word is 20 bits (3.3): the 12-bit value in bits 0..11, the segment number above it,
  // kept in 3 bytes per word (the memory a bank of the real machine has).
  static constexpr std::uint32_t kValueMask = (1u << kValueBits) - 1;
  // The AG's mapping never makes an address beyond the bank: one that is, is a model error.
  void check(std::uint32_t address) const {
    if (address >= depth_)
      throw std::logic_error(std::string(name()) + ": address " + std::to_string(address) + " beyond the bank's " +
                             std::to_string(depth_) + " words");
  }
  std::uint32_t checked_word(std::uint32_t a) const {  // the slow paths: peeks, faults, copies
    if (bytes_.empty())
      throw std::logic_error(std::string(name()) +
                             ": a bank without storage (the loosely-timed evaluation) has no words to read");
    return word(a);
  }
  static VoxelValue value_of(std::uint32_t w) { return static_cast<VoxelValue>(w & kValueMask); }
  static SegmentNumber segment_of(std::uint32_t w) { return static_cast<SegmentNumber>(w >> kValueBits); }
  std::size_t index_;
  std::uint8_t select_bit_;  // this bank's bit in the chip selects and write enables
  // Word a in bytes 3a..3a+2 (little-endian), read and written as one unaligned 4-byte access
  // whose top byte belongs to the next word (the array has one byte to spare at its end).
  std::uint32_t word(std::uint32_t a) const {
    std::uint32_t w;
    std::memcpy(&w, bytes_.data() + 3 * static_cast<std::size_t>(a), 4);
    return w & kWordMask;
  }
  void set_word(std::uint32_t a, std::uint32_t w) {
    std::uint32_t four;
    std::memcpy(&four, bytes_.data() + 3 * static_cast<std::size_t>(a), 4);
    four = (four & ~kWordMask) | (w & kWordMask);
    std::memcpy(bytes_.data() + 3 * static_cast<std::size_t>(a), &four, 4);
  }
  static constexpr std::uint32_t kWordMask = (1u << 24) - 1;
  ZeroedBytes bytes_;  // zero until the loading writes it (reset clears the bank, 3.3)
  std::uint64_t reads_ = 0, writes_ = 0;
  bool altered_ = false;  // written other than through the pins (poke_value, flip_bit)
  std::uint32_t depth_;
  double access_time_ns_;
};

}  // namespace div2a::vp
