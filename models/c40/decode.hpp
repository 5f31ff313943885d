// Decoding TMS320C4x instruction words (TMS320C4x User's Guide SPRU063, chapter 13 "Assembly
// Language Instructions": the instruction formats and each instruction's opcode figure) for the
// subset the listings in models/machine/ray_tracing_processor/c40/ use. A word outside the subset
// decodes to Op::Invalid; the simulator refuses to execute it, so a listing cannot silently use
// an instruction it does not model.
#pragma once

#include <cstdint>
#include <string>

namespace div2a::c40 {

enum class Op : std::uint8_t {
  Invalid,
  // two- and three-operand arithmetic, loads and stores
  Absf,
  Absi,
  Addf,
  Addi,
  And,
  Andn,
  Ash,
  Cmpf,
  Cmpi,
  Fix,
  Float,
  Ldf,
  Ldi,
  Lsh,
  Mpyf,
  Mpyi,
  Negf,
  Negi,
  Not,
  Or,
  Subf,
  Subi,
  Subrf,
  Subri,
  Xor,
  Rcpf,
  Rsqrf,
  Stf,
  Sti,
  Ldfcond,
  Ldicond,
  Nop,
  // program control
  Bcond,
  Br,
  Call,
  Dbcond,
  Retscond,
  Reticond,  // RETIcond: the return from an interrupt (SPRU063 13, RETIcond)
  Rpts,
  Rptb,
  Idle,
};
const char* op_name(Op op);

// Register numbers of the 5-bit register fields (SPRU063, table "CPU register address").
enum Reg : std::uint8_t {
  R0 = 0,
  R1,
  R2,
  R3,
  R4,
  R5,
  R6,
  R7,
  AR0 = 8,
  AR1,
  AR2,
  AR3,
  AR4,
  AR5,
  AR6,
  AR7,
  DP = 16,
  IR0,
  IR1,
  BK,
  SP,
  ST,
  DIE,
  IIE,
  IIF,
  RS,
  RE,
  RC,
  R8,
  R9,
  R10,
  R11
};
const char* reg_name(int reg);
inline bool is_extended(int reg) { return reg <= R7 || (reg >= R8 && reg <= R11); }
inline bool is_aux(int reg) { return reg >= AR0 && reg <= AR7; }

struct Operand {
  enum Kind : std::uint8_t { None, Register, IntImm, FloatImm, Direct, Indirect, PcRelative } kind = None;
  int reg = 0;             // Register
  std::int32_t value = 0;  // IntImm (already sign- or zero-extended), Direct (16 LSBs), PcRelative
  float fvalue = 0;        // FloatImm
  std::uint8_t mod = 0;    // Indirect: the 5-bit modification field (SPRU063 6.3, table of modes)
  std::uint8_t ar = 0;     // Indirect: ARn
  std::uint8_t disp = 1;   // Indirect: the displacement (8 bits in the general format, else 1)
  // Uses an index register (IR0 for modes 0x08-0x0f and bit-reversed 0x19, IR1 for 0x10-0x17).
  int index_reg() const { return (mod >= 0x08 && mod <= 0x0f) || mod == 0x19 ? IR0 : (mod >= 0x10 && mod <= 0x17 ? IR1 : -1); }
};

// One operation: `a` is the first source in the assembler's syntax, `b` the second (three-operand
// forms and the parallel multiply/add), `dst` the destination. Two-operand forms read `dst` as
// their second source (ADDF src,dst: dst = dst + src).
struct Unit {
  Op op = Op::Invalid;
  bool three = false;  // three-operand form
  Operand a, b, dst;
};

struct Instruction {
  std::uint32_t word = 0;
  Unit unit[2];
  int units = 1;         // 2 for a parallel pair (one word, one cycle: SPRU063 13.2)
  int cond = 0;          // condition code (Bcond, DBcond, RETScond, LDFcond, LDIcond)
  bool delayed = false;  // BcondD, BRD, DBcondD, RPTBD
  bool valid() const { return unit[0].op != Op::Invalid; }
};

Instruction decode(std::uint32_t word);

// The instruction as GNU objdump (tic4x) writes it, for the test that holds the decoding against
// the real disassembler. `pc` places PC-relative targets.
std::string disassemble(const Instruction& insn, std::uint32_t pc);

// Condition names as the assembler spells them (SPRU063, table "Condition codes and flags").
const char* cond_name(int cond);

}  // namespace div2a::c40
