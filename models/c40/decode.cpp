#include "c40/decode.hpp"

#include <cstdio>

#include "c40/float_format.hpp"

namespace div2a::c40 {

namespace {

std::uint32_t bits(std::uint32_t w, int hi, int lo) { return (w >> lo) & ((2u << (hi - lo)) - 1u); }
std::int32_t sbits(std::uint32_t w, int hi, int lo) {
  const std::uint32_t v = bits(w, hi, lo), sign = 1u << (hi - lo);
  return static_cast<std::int32_t>((v ^ sign) - sign);
}

Operand reg_operand(int r) {
  Operand o;
  o.kind = Operand::Register;
  o.reg = r;
  return o;
}

// The 8-bit indirect field of the three-operand and parallel formats: mod (bits 7-3), ARn (2-0),
// displacement 1 (SPRU063 6.3: "the displacement is 1 when omitted"; these formats hold none).
Operand short_indirect(std::uint32_t field) {
  Operand o;
  o.kind = Operand::Indirect;
  o.mod = static_cast<std::uint8_t>(bits(field, 7, 3));
  o.ar = static_cast<std::uint8_t>(bits(field, 2, 0));
  o.disp = 1;
  return o;
}

bool supported_mod(std::uint8_t mod) {
  // Displacement, index-register (IR0, IR1), circular (low bits 6 and 7: SPRU031 6.7) and plain
  // modes, and bit-reversed *ARn++(IR0)B (0x19: SPRU031 6.8); 0x1a-0x1f are reserved.
  return mod <= 0x19;
}

// The 16-bit source field of the general two-operand format, by its addressing mode G (bits 22-21).
Operand general_source(std::uint32_t w, int g, int imm_kind /*0 signed, 1 unsigned, 2 float*/) {
  Operand o;
  switch (g) {
    case 0:
      o = reg_operand(static_cast<int>(bits(w, 4, 0)));
      break;
    case 1:
      o.kind = Operand::Direct;
      o.value = static_cast<std::int32_t>(bits(w, 15, 0));
      break;
    case 2:
      o.kind = Operand::Indirect;
      o.mod = static_cast<std::uint8_t>(bits(w, 15, 11));
      o.ar = static_cast<std::uint8_t>(bits(w, 10, 8));
      o.disp = static_cast<std::uint8_t>(bits(w, 7, 0));
      break;
    default:
      if (imm_kind == 2) {
        o.kind = Operand::FloatImm;
        o.fvalue = from_c4x_short(bits(w, 15, 0));
      } else {
        o.kind = Operand::IntImm;
        o.value = imm_kind == 1 ? static_cast<std::int32_t>(bits(w, 15, 0)) : sbits(w, 15, 0);
      }
  }
  return o;
}

struct GeneralEntry {
  Op op;
  int imm;  // 0 signed integer, 1 unsigned, 2 float
  bool store;
};

bool general_entry(std::uint32_t code, GeneralEntry& e) {
  switch (code) {
    case 0x00:
      e = {Op::Absf, 2, false};
      return true;
    case 0x01:
      e = {Op::Absi, 0, false};
      return true;
    case 0x03:
      e = {Op::Addf, 2, false};
      return true;
    case 0x04:
      e = {Op::Addi, 0, false};
      return true;
    case 0x05:
      e = {Op::And, 1, false};
      return true;
    case 0x06:
      e = {Op::Andn, 1, false};
      return true;
    case 0x07:
      e = {Op::Ash, 0, false};
      return true;
    case 0x08:
      e = {Op::Cmpf, 2, false};
      return true;
    case 0x09:
      e = {Op::Cmpi, 0, false};
      return true;
    case 0x0a:
      e = {Op::Fix, 2, false};
      return true;
    case 0x0b:
      e = {Op::Float, 0, false};
      return true;
    case 0x0e:
      e = {Op::Ldf, 2, false};
      return true;
    case 0x10:
      e = {Op::Ldi, 0, false};
      return true;
    case 0x13:
      e = {Op::Lsh, 0, false};
      return true;
    case 0x14:
      e = {Op::Mpyf, 2, false};
      return true;
    case 0x15:
      e = {Op::Mpyi, 0, false};
      return true;
    case 0x17:
      e = {Op::Negf, 2, false};
      return true;
    case 0x18:
      e = {Op::Negi, 0, false};
      return true;
    case 0x19:
      e = {Op::Nop, 0, false};
      return true;
    case 0x1b:
      e = {Op::Not, 1, false};
      return true;
    case 0x20:
      e = {Op::Or, 1, false};
      return true;
    case 0x27:
      e = {Op::Rpts, 1, false};
      return true;
    case 0x28:
      e = {Op::Stf, 2, true};
      return true;
    case 0x2a:
      e = {Op::Sti, 0, true};
      return true;
    case 0x2f:
      e = {Op::Subf, 2, false};
      return true;
    case 0x30:
      e = {Op::Subi, 0, false};
      return true;
    case 0x32:
      e = {Op::Subrf, 2, false};
      return true;
    case 0x33:
      e = {Op::Subri, 0, false};
      return true;
    case 0x35:
      e = {Op::Xor, 1, false};
      return true;
    case 0x39:
      e = {Op::Rsqrf, 2, false};
      return true;
    case 0x3a:
      e = {Op::Rcpf, 2, false};
      return true;
    default:
      return false;
  }
}

Op three_operand_op(std::uint32_t code) {
  switch (code) {
    case 0x01:
      return Op::Addf;
    case 0x02:
      return Op::Addi;
    case 0x03:
      return Op::And;
    case 0x04:
      return Op::Andn;
    case 0x05:
      return Op::Ash;
    case 0x06:
      return Op::Cmpf;
    case 0x07:
      return Op::Cmpi;
    case 0x08:
      return Op::Lsh;
    case 0x09:
      return Op::Mpyf;
    case 0x0a:
      return Op::Mpyi;
    case 0x0b:
      return Op::Or;
    case 0x0d:
      return Op::Subf;
    case 0x0e:
      return Op::Subi;
    case 0x10:
      return Op::Xor;
    default:
      return Op::Invalid;
  }
}

Instruction invalid(std::uint32_t w) {
  Instruction i;
  i.word = w;
  return i;
}

bool indirects_ok(const Unit& u) {
  for (const Operand* o : {&u.a, &u.b, &u.dst})
    if (o->kind == Operand::Indirect && !supported_mod(o->mod)) return false;
  return true;
}

}  // namespace

Instruction decode(std::uint32_t w) {
  Instruction in;
  in.word = w;
  Unit& u = in.unit[0];
  const std::uint32_t top3 = bits(w, 31, 29);
  if (w == 0x06000000u) {  // IDLE: opcode 000011000 with no operand (SPRU063 13, IDLE)
    u.op = Op::Idle;
    return in;
  }
  if (top3 == 0) {  // general two-operand format (SPRU063 13.1, "general addressing modes")
    GeneralEntry e{};
    if (!general_entry(bits(w, 28, 23), e)) return invalid(w);
    const int g = static_cast<int>(bits(w, 22, 21));
    const int dst = static_cast<int>(bits(w, 20, 16));
    u.op = e.op;
    if (e.op == Op::Rpts) {
      if (dst != RC) return invalid(w);
      u.a = general_source(w, g, 1);
    } else if (e.store) {
      if (g != 1 && g != 2) return invalid(w);
      u.a = reg_operand(dst);
      u.dst = general_source(w, g, 0);
    } else if (e.op == Op::Nop) {
      // NOP's register form does nothing with its register (objdump writes "nop r0"); its
      // indirect form updates the auxiliary register (SPRU063, NOP).
      if (g != 0 && g != 2) return invalid(w);
      u.a = general_source(w, g, 0);
    } else {
      u.a = general_source(w, g, e.imm);
      u.dst = reg_operand(dst);
    }
  } else if (top3 == 1) {  // three-operand format, type 1 (SPRU063 13.1); type 2 (bit 28) is outside the subset
    if (bits(w, 28, 28)) return invalid(w);
    u.op = three_operand_op(bits(w, 27, 23));
    if (u.op == Op::Invalid) return invalid(w);
    u.three = true;
    const int t = static_cast<int>(bits(w, 22, 21));
    // Syntax "op src2, src1, dst": src2 in bits 7-0, src1 in bits 15-8 (T bit 0 = src1 indirect,
    // bit 1 = src2 indirect).
    u.a = (t & 2) ? short_indirect(bits(w, 7, 0)) : reg_operand(static_cast<int>(bits(w, 4, 0)));
    u.b = (t & 1) ? short_indirect(bits(w, 15, 8)) : reg_operand(static_cast<int>(bits(w, 12, 8)));
    if (u.op != Op::Cmpf && u.op != Op::Cmpi) u.dst = reg_operand(static_cast<int>(bits(w, 20, 16)));
  } else if (top3 == 2) {  // conditional loads LDFcond / LDIcond
    const bool is_int = bits(w, 28, 28);
    u.op = is_int ? Op::Ldicond : Op::Ldfcond;
    in.cond = static_cast<int>(bits(w, 27, 23));
    u.a = general_source(w, static_cast<int>(bits(w, 22, 21)), is_int ? 0 : 2);
    u.dst = reg_operand(static_cast<int>(bits(w, 20, 16)));
  } else if (top3 == 3) {  // program control (SPRU063 13.1, "branch instructions")
    const std::uint32_t op8 = bits(w, 31, 24);
    if (op8 == 0x60 || op8 == 0x61 || op8 == 0x62 || op8 == 0x64 || op8 == 0x65) {
      // BR, BRD, CALL, RPTB, RPTBD with a 24-bit PC-relative displacement on the C4x.
      u.op = op8 == 0x62 ? Op::Call : (op8 >= 0x64 ? Op::Rptb : Op::Br);
      in.delayed = op8 == 0x61 || op8 == 0x65;
      u.a.kind = Operand::PcRelative;
      u.a.value = sbits(w, 23, 0);
    } else if (bits(w, 31, 26) == 0x1a && bits(w, 24, 22) == 0) {  // Bcond / BcondD (no annul forms)
      u.op = Op::Bcond;
      in.delayed = bits(w, 21, 21);
      in.cond = static_cast<int>(bits(w, 20, 16));
      if (bits(w, 25, 25)) {
        u.a.kind = Operand::PcRelative;
        u.a.value = sbits(w, 15, 0);
      } else {
        if (bits(w, 15, 5) != 0) return invalid(w);
        u.a = reg_operand(static_cast<int>(bits(w, 4, 0)));
      }
    } else if (bits(w, 31, 26) == 0x1b) {  // DBcond / DBcondD
      u.op = Op::Dbcond;
      in.delayed = bits(w, 21, 21);
      in.cond = static_cast<int>(bits(w, 20, 16));
      u.b = reg_operand(AR0 + static_cast<int>(bits(w, 24, 22)));
      if (bits(w, 25, 25)) {
        u.a.kind = Operand::PcRelative;
        u.a.value = sbits(w, 15, 0);
      } else {
        u.a = reg_operand(static_cast<int>(bits(w, 4, 0)));
      }
    } else if (bits(w, 31, 21) == (0x78800000u >> 21) && bits(w, 15, 0) == 0) {  // RETScond
      u.op = Op::Retscond;
      in.cond = static_cast<int>(bits(w, 20, 16));
    } else if (bits(w, 31, 21) == (0x78000000u >> 21) && bits(w, 15, 0) == 0) {  // RETIcond
      u.op = Op::Reticond;
      in.cond = static_cast<int>(bits(w, 20, 16));
    } else {
      return invalid(w);
    }
  } else if (bits(w, 31, 30) == 2) {  // parallel multiply and add/subtract (SPRU063 13.1)
    const std::uint32_t kind = bits(w, 29, 26);
    if (kind > 3) return invalid(w);
    in.units = 2;
    Unit& m = in.unit[0];
    Unit& s = in.unit[1];
    const bool integer = kind >= 2;
    m.op = integer ? Op::Mpyi : Op::Mpyf;
    s.op = (kind & 1) ? (integer ? Op::Subi : Op::Subf) : (integer ? Op::Addi : Op::Addf);
    m.three = s.three = true;
    const int p = static_cast<int>(bits(w, 25, 24));
    const Operand src1 = reg_operand(static_cast<int>(bits(w, 21, 19)));
    const Operand src2 = reg_operand(static_cast<int>(bits(w, 18, 16)));
    const Operand src3 = short_indirect(bits(w, 15, 8));
    const Operand src4 = short_indirect(bits(w, 7, 0));
    m.dst = reg_operand(static_cast<int>(bits(w, 23, 23)));      // R0 or R1
    s.dst = reg_operand(2 + static_cast<int>(bits(w, 22, 22)));  // R2 or R3
    // The four operand arrangements P (SPRU063, MPYF3||ADDF3 "Operands"), in the assembler's order.
    switch (p) {
      case 0:
        m.a = src4;
        m.b = src3;
        s.a = src2;
        s.b = src1;
        break;
      case 1:
        m.a = src3;
        m.b = src1;
        s.a = src2;
        s.b = src4;
        break;
      case 2:
        m.a = src2;
        m.b = src1;
        s.a = src4;
        s.b = src3;
        break;
      default:
        m.a = src3;
        m.b = src1;
        s.a = src4;
        s.b = src2;
        break;
    }
  } else {  // parallel with store, parallel loads and parallel stores (bits 31-30 = 11)
    const std::uint32_t kind = bits(w, 29, 25);
    const Operand dst1 = reg_operand(static_cast<int>(bits(w, 24, 22)));
    const Operand src1 = reg_operand(static_cast<int>(bits(w, 21, 19)));
    const Operand src3 = reg_operand(static_cast<int>(bits(w, 18, 16)));
    const Operand dst2 = short_indirect(bits(w, 15, 8));
    const Operand src2 = short_indirect(bits(w, 7, 0));
    in.units = 2;
    Unit& a = in.unit[0];
    Unit& b = in.unit[1];
    const bool float_store = (kind % 2) == 0;  // the even kinds store floats (STF), the odd integers
    b.op = float_store ? Op::Stf : Op::Sti;
    b.a = src3;
    b.dst = dst2;
    switch (kind) {
      case 0:
      case 1:  // STF || STF, STI || STI: "op src2, dst2 || op src1, dst1"
        a.op = kind == 0 ? Op::Stf : Op::Sti;
        a.a = dst1;  // the register field of bits 24-22 is the first store's source
        a.dst = src2;
        break;
      case 2:
      case 3:  // LDF || LDF, LDI || LDI
        a.op = kind == 2 ? Op::Ldf : Op::Ldi;
        a.a = src2;
        a.dst = dst1;
        b.op = a.op;
        b.a = dst2;
        b.dst = reg_operand(src1.reg);
        break;
      case 4:
        a.op = Op::Absf;
        a.a = src2;
        a.dst = dst1;
        break;
      case 11:
        a.op = Op::Float;
        a.a = src2;
        a.dst = dst1;
        b.op = Op::Stf;
        break;
      case 12:
        a.op = Op::Ldf;
        a.a = src2;
        a.dst = dst1;
        break;
      case 13:
        a.op = Op::Ldi;
        a.a = src2;
        a.dst = dst1;
        break;
      case 17:
        a.op = Op::Negf;
        a.a = src2;
        a.dst = dst1;
        break;
      case 6:
      case 15:
      case 21:  // ADDF3 / MPYF3 / SUBF3 || STF: "op src1, src2, dst1" with src1 a register
        a.op = kind == 6 ? Op::Addf : (kind == 15 ? Op::Mpyf : Op::Subf);
        a.three = true;
        a.a = src1;
        a.b = src2;
        a.dst = dst1;
        b.op = Op::Stf;
        break;
      default:
        return invalid(w);
    }
    if (kind == 12) b.op = Op::Stf;
    if (kind == 13) b.op = Op::Sti;
  }
  for (int k = 0; k < in.units; ++k)
    if (!indirects_ok(in.unit[k])) return invalid(w);
  return in;
}

const char* op_name(Op op) {
  switch (op) {
    case Op::Invalid:
      return "invalid";
    case Op::Absf:
      return "absf";
    case Op::Absi:
      return "absi";
    case Op::Addf:
      return "addf";
    case Op::Addi:
      return "addi";
    case Op::And:
      return "and";
    case Op::Andn:
      return "andn";
    case Op::Ash:
      return "ash";
    case Op::Cmpf:
      return "cmpf";
    case Op::Cmpi:
      return "cmpi";
    case Op::Fix:
      return "fix";
    case Op::Float:
      return "float";
    case Op::Ldf:
      return "ldf";
    case Op::Ldi:
      return "ldi";
    case Op::Lsh:
      return "lsh";
    case Op::Mpyf:
      return "mpyf";
    case Op::Mpyi:
      return "mpyi";
    case Op::Negf:
      return "negf";
    case Op::Negi:
      return "negi";
    case Op::Not:
      return "not";
    case Op::Or:
      return "or";
    case Op::Subf:
      return "subf";
    case Op::Subi:
      return "subi";
    case Op::Subrf:
      return "subrf";
    case Op::Subri:
      return "subri";
    case Op::Xor:
      return "xor";
    case Op::Rcpf:
      return "rcpf";
    case Op::Rsqrf:
      return "rsqrf";
    case Op::Stf:
      return "stf";
    case Op::Sti:
      return "sti";
    case Op::Ldfcond:
      return "ldf";
    case Op::Ldicond:
      return "ldi";
    case Op::Nop:
      return "nop";
    case Op::Bcond:
      return "b";
    case Op::Br:
      return "br";
    case Op::Call:
      return "call";
    case Op::Dbcond:
      return "db";
    case Op::Retscond:
      return "rets";
    case Op::Reticond:
      return "reti";
    case Op::Rpts:
      return "rpts";
    case Op::Rptb:
      return "rptb";
    case Op::Idle:
      return "idle";
  }
  return "?";
}

const char* reg_name(int reg) {
  static const char* const names[32] = {"r0",  "r1",  "r2",  "r3",  "r4",  "r5", "r6",  "r7",  "ar0", "ar1", "ar2",
                                        "ar3", "ar4", "ar5", "ar6", "ar7", "dp", "ir0", "ir1", "bk",  "sp",  "st",
                                        "die", "iie", "iif", "rs",  "re",  "rc", "r8",  "r9",  "r10", "r11"};
  return reg >= 0 && reg < 32 ? names[reg] : "?";
}

const char* cond_name(int cond) {
  // The disassembler's spelling: the last name of each code in binutils' condition table.
  switch (cond) {
    case 0x00:
      return "u";
    case 0x01:
      return "lo";
    case 0x02:
      return "ls";
    case 0x03:
      return "hi";
    case 0x04:
      return "hs";
    case 0x05:
      return "eq";
    case 0x06:
      return "ne";
    case 0x07:
      return "lt";
    case 0x08:
      return "le";
    case 0x09:
      return "gt";
    case 0x0a:
      return "ge";
    case 0x0c:
      return "nv";
    case 0x0d:
      return "v";
    case 0x0e:
      return "nuf";
    case 0x0f:
      return "uf";
    case 0x10:
      return "nlv";
    case 0x11:
      return "lv";
    case 0x12:
      return "nluf";
    case 0x13:
      return "luf";
    case 0x14:
      return "zuf";
    default:
      return "?";
  }
}

namespace {

std::string indirect_text(const Operand& o, bool show_disp) {
  const std::string ar = "ar" + std::to_string(o.ar);
  if (o.mod == 0x18) return "*" + ar;
  if (o.mod == 0x19) return "*" + ar + "++(ir0)b";
  const int group = o.mod >> 3;  // 0: displacement, 1: IR0, 2: IR1
  std::string d = group == 0 ? std::to_string(o.disp) : (group == 1 ? "ir0" : "ir1");
  const std::string arg = (group == 0 && !show_disp) ? "" : "(" + d + ")";
  switch (o.mod & 7) {
    case 0:
      return "*+" + ar + arg;
    case 1:
      return "*-" + ar + arg;
    case 2:
      return "*++" + ar + arg;
    case 3:
      return "*--" + ar + arg;
    case 4:
      return "*" + ar + "++" + arg;
    case 5:
      return "*" + ar + "--" + arg;
    case 6:
      return "*" + ar + "++" + arg + "%";
    default:
      return "*" + ar + "--" + arg + "%";
  }
}

std::string float_text(float v) {
  char buf[64];
  std::snprintf(buf, sizeof buf, "%f", static_cast<double>(v));
  return buf;
}

std::string operand_text(const Operand& o, std::uint32_t pc, int pc_offset) {
  switch (o.kind) {
    case Operand::Register:
      return reg_name(o.reg);
    case Operand::IntImm:
      return std::to_string(o.value);
    case Operand::FloatImm:
      return float_text(o.fvalue);
    case Operand::Direct: {
      char buf[32];
      std::snprintf(buf, sizeof buf, "@0x%x", static_cast<unsigned>(o.value));
      return buf;
    }
    case Operand::Indirect:
      return indirect_text(o, true);
    case Operand::PcRelative: {
      char buf[32];
      // objdump writes the target in hex without 0x, then "<label>" (the test drops the label).
      std::snprintf(buf, sizeof buf, "%x", static_cast<unsigned>(pc + static_cast<std::uint32_t>(pc_offset + o.value)));
      return buf;
    }
    default:
      return "";
  }
}

std::string unit_text(const Unit& u, const Instruction& in, std::uint32_t pc, bool parallel) {
  // objdump writes the three-operand forms without their "3" (ADDF3 is "addf r1,r2,r2").
  (void)parallel;
  std::string name = op_name(u.op);
  if (u.op == Op::Ldfcond || u.op == Op::Ldicond) name += cond_name(in.cond);
  std::string args;
  auto add = [&](const std::string& s) {
    if (s.empty()) return;
    if (!args.empty()) args += ",";
    args += s;
  };
  add(operand_text(u.a, pc, 1));
  add(operand_text(u.b, pc, 1));
  add(operand_text(u.dst, pc, 1));
  return args.empty() ? name : name + " " + args;
}

}  // namespace

std::string disassemble(const Instruction& in, std::uint32_t pc) {
  if (!in.valid()) return ".word";
  const Unit& u = in.unit[0];
  const int offset = in.delayed ? 3 : 1;
  switch (u.op) {
    case Op::Bcond:
      return std::string("b") + (in.cond == 0 ? "u" : cond_name(in.cond)) + (in.delayed ? "d " : " ") +
             operand_text(u.a, pc, offset);
    case Op::Dbcond:
      return std::string("db") + (in.cond == 0 ? "u" : cond_name(in.cond)) + (in.delayed ? "d " : " ") + reg_name(u.b.reg) + "," +
             operand_text(u.a, pc, offset);
    case Op::Br:
      return std::string(in.delayed ? "brd " : "br ") + operand_text(u.a, pc, offset);
    case Op::Call:
      return "call " + operand_text(u.a, pc, 1);
    case Op::Rptb:
      return std::string(in.delayed ? "rptbd " : "rptb ") + operand_text(u.a, pc, offset);
    case Op::Retscond:
      return std::string("rets") + (in.cond == 0 ? "u" : cond_name(in.cond));
    case Op::Reticond:
      return std::string("reti") + (in.cond == 0 ? "u" : cond_name(in.cond));
    case Op::Idle:
      return "idle";
    case Op::Rpts:
      return "rpts " + operand_text(u.a, pc, 1);
    default:
      break;
  }
  std::string text = unit_text(in.unit[0], in, pc, in.units == 2);
  if (in.units == 2) text += " || " + unit_text(in.unit[1], in, pc, true);
  return text;
}

}  // namespace div2a::c40
