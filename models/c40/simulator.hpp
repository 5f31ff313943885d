// An instruction-set simulator of the TMS320C40 for the subset of instructions the listings in
// models/machine/ray_tracing_processor/c40/ use: it runs the assembled words on given register
// and memory contents and counts the cycles by the TMS320C4x User's Guide's rules (docs/c40.md
// lists each rule with its source):
//   - one cycle per instruction, a parallel pair included (one word);
//   - a standard branch, call, return, RPTS and RPTB take 4 cycles (the pipeline is flushed),
//     a delayed branch (BcondD, BRD, DBcondD, RPTBD) 1, and the three instructions after it run;
//   - RPTS n runs the next instruction n+1 times, fetched once; RPTB runs a block RC+1 times with
//     no cost per iteration;
//   - a register conflict: an instruction writing an auxiliary or index register or BK (group 1),
//     DP (group 2) or SP (group 3) in its execute phase delays the decode of a following
//     instruction that uses that group to form an address until the write is done: 2 cycles for
//     the next instruction, 1 for the one after;
//   - wait states per memory region, for each data access and each instruction fetch from it.
// Addressing includes the circular (BK) and bit-reversed (*ARn++(IR0)B) modes, by the rules of
// the User's Guide (SPRU031 6.7 and 6.8); a use outside those rules is reported as an error.
// Arithmetic is IEEE single precision with subnormals flushed to zero (the C4x has none); the
// C4x's extended registers keep 8 more mantissa bits, which can move the last bit of a result.
#pragma once

#include <cstdint>
#include <deque>
#include <map>
#include <string>
#include <vector>

#include "c40/decode.hpp"

namespace div2a::c40 {

// An assembled listing: its words at their addresses and its labels (scripts/c4x_assemble.sh
// writes them from the real assembler's output).
struct Program {
  std::vector<std::pair<std::uint32_t, std::uint32_t>> words;  // address, word
  std::map<std::string, std::uint32_t> labels;
  std::map<std::uint32_t, std::string> objdump_text;  // address -> the disassembler's text
  std::uint32_t label(const std::string& name) const;
};
Program load_program(const std::string& path);  // a .words file; throws std::runtime_error

struct MemoryRegion {
  std::string name;
  std::uint32_t base = 0;
  std::vector<std::uint32_t> words;
  int wait_states = 0;  // added to each access (data or instruction fetch) to the region
};

// The extended-precision registers R0-R11 hold either an integer (their 32 LSBs, as LDI writes
// them) or a float; reading one as the other is a listing error the simulator reports.
struct ExtendedReg {
  std::int32_t i = 0;
  float f = 0;
  bool is_float = false;
};

// What wait states apply to, in one region: its instruction fetches and its data accesses.
struct RegionCounts {
  std::uint64_t fetches = 0;
  std::uint64_t data_accesses = 0;
};

struct RunStats {
  std::uint64_t cycles = 0;
  std::uint64_t instructions = 0;       // instructions executed (a repeated one each time)
  std::uint64_t conflict_stalls = 0;    // cycles lost to register conflicts
  std::uint64_t wait_state_cycles = 0;  // cycles of wait states (data and fetch)
  std::uint64_t branch_cycles = 0;      // cycles beyond one of standard branches, calls, returns, repeats
  // Each region's wait states are added to each of these (SPRU031 8.2.3): an instruction fetch
  // (an RPTS-repeated instruction is fetched once), a data read or write (an input FIFO's read
  // is one in its region; CALL's push and RETS's pop of the return address are one each on the
  // stack: SPRU063, CALL and RETScond).
  std::uint64_t fetches = 0;
  std::uint64_t data_accesses = 0;
  std::map<std::string, RegionCounts> regions;  // by region name; a region not touched is absent
  RegionCounts in(const std::string& region) const {
    const auto it = regions.find(region);
    return it == regions.end() ? RegionCounts{} : it->second;
  }
};

class Simulator {
 public:
  void add_region(const std::string& name, std::uint32_t base, std::uint32_t words, int wait_states);
  void load(const Program& program);  // into the regions that hold its addresses

  // A word-wide input FIFO at one address (a communication port's input FIFO, data sheet SPRS038):
  // each read takes the oldest word, with the region's wait states; reading it empty is an error
  // (the real CPU would wait for the link, which is the machine's time, not the routine's).
  void add_input_fifo(std::uint32_t address);
  void push_input(std::uint32_t address, std::uint32_t value);
  std::size_t input_left(std::uint32_t address) const;

  std::uint32_t& word(std::uint32_t address);  // throws std::out_of_range outside every region
  void store_float(std::uint32_t address, float value);
  float load_float(std::uint32_t address);

  void set_int(int reg, std::int32_t value);
  void set_float(int reg, float value);
  std::int32_t get_int(int reg) const;
  float get_float(int reg) const;
  std::uint32_t status() const { return st_; }

  // Runs from `entry` until a RETS or RETI with no CALL open (the routine or the interrupt handler
  // returns to its caller) or IDLE;
  // throws std::runtime_error on an invalid word, a register read in the wrong format, an access
  // outside memory or more than max_instructions. The stats are this run's only.
  RunStats run(std::uint32_t entry, std::uint64_t max_instructions = 1000000);

  // Executions of each address in the last run (paths: which labels were reached).
  std::uint64_t executions(std::uint32_t address) const;

 private:
  struct Access {
    std::uint32_t address = 0;
  };
  MemoryRegion* region_of(std::uint32_t address);
  void data_access(std::uint32_t address);  // its wait states into data_wait_, counted per region
  const Instruction& fetch(std::uint32_t address);
  std::uint32_t effective_address(const Operand& o);
  bool condition(int cond) const;
  void set_flags_float(float v);
  void set_flags_int(std::int64_t v, bool carry, bool overflow);
  float read_float(const Operand& o, std::uint32_t address);
  std::int32_t read_int(const Operand& o, std::uint32_t address);
  std::uint32_t reg_raw(int reg) const;
  void write_raw(int reg, std::uint32_t value);

  bool pop_input(std::uint32_t address, std::uint32_t& value);

  std::vector<MemoryRegion> regions_;
  std::map<std::uint32_t, std::deque<std::uint32_t>> fifos_;
  std::map<std::uint32_t, Instruction> decoded_;
  std::map<std::uint32_t, std::uint64_t> executions_;
  ExtendedReg ext_[32]{};      // indexed by register number (R0-R7, R8-R11)
  std::uint32_t other_[32]{};  // auxiliary, index, DP, BK, SP, ST, RS, RE, RC, ...
  std::uint32_t st_ = 0;
  int data_wait_ = 0;                 // wait states of the accesses of the current instruction
  RunStats* stats_ = nullptr;         // the run's, while it runs
  std::vector<RegionCounts> counts_;  // per region (regions_'s order), during a run
};

}  // namespace div2a::c40
