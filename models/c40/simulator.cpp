#include "c40/simulator.hpp"

#include <cmath>
#include <fstream>
#include <limits>
#include <sstream>
#include <stdexcept>

#include "c40/float_format.hpp"

namespace div2a::c40 {

namespace {

// Status register bits (SPRU063, "Status register"): C, V, Z, N, UF, LV, LUF.
constexpr std::uint32_t kC = 1u << 0, kV = 1u << 1, kZ = 1u << 2, kN = 1u << 3, kUF = 1u << 4, kLV = 1u << 5, kLUF = 1u << 6;

// Register-conflict groups (SPRU063 8.2.2): 0 none, 1 AR0-AR7/IR0/IR1/BK, 2 DP, 3 SP.
int conflict_group(int reg) {
  if ((reg >= AR0 && reg <= AR7) || reg == IR0 || reg == IR1 || reg == BK) return 1;
  if (reg == DP) return 2;
  if (reg == SP) return 3;
  return 0;
}

std::uint32_t bit_reverse(std::uint32_t v) {
  std::uint32_t r = 0;
  for (int i = 0; i < 32; ++i, v >>= 1) r = (r << 1) | (v & 1u);
  return r;
}

float flush(float v) {
  return std::fpclassify(v) == FP_SUBNORMAL ? 0.0f : v;  // the C4x has no subnormals: underflow gives 0
}

}  // namespace

std::uint32_t Program::label(const std::string& name) const {
  const auto it = labels.find(name);
  if (it == labels.end()) throw std::runtime_error("c40: no label " + name);
  return it->second;
}

Program load_program(const std::string& path) {
  std::ifstream in(path);
  if (!in) throw std::runtime_error("c40: cannot read " + path);
  Program p;
  std::string line;
  while (std::getline(in, line)) {
    if (line.empty() || line[0] == '#') continue;
    std::istringstream s(line);
    std::string kind;
    s >> kind;
    if (kind == "label") {
      std::string name, addr;
      s >> name >> addr;
      p.labels[name] = static_cast<std::uint32_t>(std::stoul(addr, nullptr, 16));
    } else if (kind == "word") {
      std::string addr, word;
      s >> addr >> word;
      const auto a = static_cast<std::uint32_t>(std::stoul(addr, nullptr, 16));
      p.words.emplace_back(a, static_cast<std::uint32_t>(std::stoul(word, nullptr, 16)));
      std::string rest;
      std::getline(s, rest);
      const auto first = rest.find_first_not_of(" \t");
      p.objdump_text[a] = first == std::string::npos ? "" : rest.substr(first);
    } else {
      throw std::runtime_error("c40: bad line in " + path + ": " + line);
    }
  }
  return p;
}

void Simulator::add_region(const std::string& name, std::uint32_t base, std::uint32_t words, int wait_states) {
  regions_.push_back(MemoryRegion{name, base, std::vector<std::uint32_t>(words, 0), wait_states});
}

void Simulator::load(const Program& program) {
  for (const auto& [address, w] : program.words) word(address) = w;
  decoded_.clear();
}

void Simulator::add_input_fifo(std::uint32_t address) { fifos_[address]; }
void Simulator::push_input(std::uint32_t address, std::uint32_t value) { fifos_.at(address).push_back(value); }
std::size_t Simulator::input_left(std::uint32_t address) const { return fifos_.at(address).size(); }

bool Simulator::pop_input(std::uint32_t address, std::uint32_t& value) {
  const auto it = fifos_.find(address);
  if (it == fifos_.end()) return false;
  if (it->second.empty()) throw std::runtime_error("c40: read of an empty input FIFO");
  value = it->second.front();
  it->second.pop_front();
  return true;
}

MemoryRegion* Simulator::region_of(std::uint32_t address) {
  for (auto& r : regions_)
    if (address >= r.base && address - r.base < r.words.size()) return &r;
  return nullptr;
}

void Simulator::data_access(std::uint32_t address) {
  MemoryRegion* r = region_of(address);
  if (!r) return;  // word() refuses it
  data_wait_ += r->wait_states;
  ++counts_[static_cast<std::size_t>(r - regions_.data())].data_accesses;
  ++stats_->data_accesses;
}

std::uint32_t& Simulator::word(std::uint32_t address) {
  MemoryRegion* r = region_of(address);
  if (!r) {
    std::ostringstream s;
    s << "c40: access to unmapped address 0x" << std::hex << address;
    throw std::out_of_range(s.str());
  }
  return r->words[address - r->base];
}

void Simulator::store_float(std::uint32_t address, float value) { word(address) = to_c4x_single(value); }
float Simulator::load_float(std::uint32_t address) { return from_c4x_single(word(address)); }

void Simulator::set_int(int reg, std::int32_t value) { write_raw(reg, static_cast<std::uint32_t>(value)); }
void Simulator::set_float(int reg, float value) {
  if (!is_extended(reg)) throw std::runtime_error(std::string("c40: float into ") + reg_name(reg));
  ext_[reg] = ExtendedReg{0, flush(value), true};
}
std::int32_t Simulator::get_int(int reg) const {
  if (is_extended(reg) && ext_[reg].is_float)
    throw std::runtime_error(std::string("c40: ") + reg_name(reg) + " holds a float, read as an integer");
  return static_cast<std::int32_t>(reg_raw(reg));
}
float Simulator::get_float(int reg) const {
  if (!is_extended(reg) || !ext_[reg].is_float)
    throw std::runtime_error(std::string("c40: ") + reg_name(reg) + " holds an integer, read as a float");
  return ext_[reg].f;
}

std::uint32_t Simulator::reg_raw(int reg) const {
  if (is_extended(reg)) return static_cast<std::uint32_t>(ext_[reg].i);
  if (reg == ST) return st_;
  return other_[reg];
}

void Simulator::write_raw(int reg, std::uint32_t value) {
  if (is_extended(reg)) {
    ext_[reg] = ExtendedReg{static_cast<std::int32_t>(value), 0, false};
  } else if (reg == ST) {
    st_ = value;
  } else {
    other_[reg] = value;
  }
}

std::uint64_t Simulator::executions(std::uint32_t address) const {
  const auto it = executions_.find(address);
  return it == executions_.end() ? 0 : it->second;
}

const Instruction& Simulator::fetch(std::uint32_t address) {
  auto it = decoded_.find(address);
  if (it == decoded_.end()) it = decoded_.emplace(address, decode(word(address))).first;
  return it->second;
}

// The address an operand names, with the auxiliary register arithmetic of its mode done (in the
// decode phase: SPRU063 6.3, 8.1). Direct addresses are DP:16 bits (SPRU063 6.2).
std::uint32_t Simulator::effective_address(const Operand& o) {
  if (o.kind == Operand::Direct) return (other_[DP] << 16) | static_cast<std::uint32_t>(o.value);
  if (o.kind != Operand::Indirect) return 0;
  std::uint32_t& ar = other_[AR0 + o.ar];
  if (o.mod == 0x18) return ar;
  if (o.mod == 0x19) {
    // *ARn++(IR0)B: IR0 added with the carry propagated from the MSB towards the LSB, that is
    // added in bit-reversed order (SPRU031 6.8; SPRU063 6.9, whose largest index is 0008 0000h).
    if (other_[IR0] > 0x00080000u) throw std::runtime_error("c40: bit-reversed index IR0 above 0008 0000h (SPRU063 6.9)");
    const std::uint32_t a = ar;
    ar = bit_reverse(bit_reverse(ar) + bit_reverse(other_[IR0]));
    return a;
  }
  const int group = o.mod >> 3;
  const std::uint32_t step = group == 0 ? o.disp : other_[group == 1 ? IR0 : IR1];
  if ((o.mod & 7) >= 6) {
    // Circular post-modify (SPRU031 6.7, the C3x's; SPRU063's section was not at hand): the
    // buffer of BK words starts on a 2^K boundary with 2^K > BK; the K LSBs of ARn are the index,
    // moved by the step (unsigned, at most BK) and brought back into [0, BK) by adding or
    // subtracting BK.
    const std::uint32_t bk = other_[BK];
    int k = 0;
    while (k < 32 && (bk >> k) != 0) ++k;  // the least K with 2^K > BK
    const std::uint32_t mask = k >= 32 ? ~0u : (1u << k) - 1u;
    const std::int64_t index = ar & mask;
    if (bk == 0 || step > bk || index >= bk) {
      std::ostringstream s;
      s << "c40: circular addressing with AR" << int(o.ar) << " = 0x" << std::hex << ar << ", BK = " << std::dec << bk
        << " and step " << step << " (SPRU031 6.7: step at most BK, ARn inside the buffer)";
      throw std::runtime_error(s.str());
    }
    std::int64_t next = (o.mod & 7) == 6 ? index + step : index - static_cast<std::int64_t>(step);
    if (next >= static_cast<std::int64_t>(bk)) next -= bk;
    if (next < 0) next += bk;
    const std::uint32_t a = ar;
    ar = (ar & ~mask) | static_cast<std::uint32_t>(next);
    return a;
  }
  switch (o.mod & 7) {
    case 0:
      return ar + step;
    case 1:
      return ar - step;
    case 2:
      ar += step;
      return ar;
    case 3:
      ar -= step;
      return ar;
    case 4: {
      const std::uint32_t a = ar;
      ar += step;
      return a;
    }
    default: {
      const std::uint32_t a = ar;
      ar -= step;
      return a;
    }
  }
}

bool Simulator::condition(int cond) const {
  const bool c = st_ & kC, v = st_ & kV, z = st_ & kZ, n = st_ & kN, uf = st_ & kUF, lv = st_ & kLV, luf = st_ & kLUF;
  switch (cond) {  // SPRU063, table "Condition codes and flags"
    case 0x00:
      return true;
    case 0x01:
      return c;
    case 0x02:
      return c || z;
    case 0x03:
      return !c && !z;
    case 0x04:
      return !c;
    case 0x05:
      return z;
    case 0x06:
      return !z;
    case 0x07:
      return n;
    case 0x08:
      return n || z;
    case 0x09:
      return !n && !z;
    case 0x0a:
      return !n;
    case 0x0c:
      return !v;
    case 0x0d:
      return v;
    case 0x0e:
      return !uf;
    case 0x0f:
      return uf;
    case 0x10:
      return !lv;
    case 0x11:
      return lv;
    case 0x12:
      return !luf;
    case 0x13:
      return luf;
    case 0x14:
      return z || uf;
    default:
      throw std::runtime_error("c40: unknown condition code");
  }
}

void Simulator::set_flags_float(float v) {
  st_ &= ~(kN | kZ | kV | kUF);
  if (v == 0.0f) st_ |= kZ;
  if (std::signbit(v) && v != 0.0f) st_ |= kN;
}

void Simulator::set_flags_int(std::int64_t v, bool carry, bool overflow) {
  st_ &= ~(kN | kZ | kV | kC | kUF);
  const auto r = static_cast<std::int32_t>(static_cast<std::uint32_t>(v));
  if (r == 0) st_ |= kZ;
  if (r < 0) st_ |= kN;
  if (carry) st_ |= kC;
  if (overflow) st_ |= kV | kLV;
}

float Simulator::read_float(const Operand& o, std::uint32_t address) {
  switch (o.kind) {
    case Operand::Register:
      return get_float(o.reg);
    case Operand::FloatImm:
      return o.fvalue;
    case Operand::Direct:
    case Operand::Indirect: {
      data_access(address);
      std::uint32_t v = 0;
      if (pop_input(address, v)) return from_c4x_single(v);
      return from_c4x_single(word(address));
    }
    default:
      throw std::runtime_error("c40: no float operand");
  }
}

std::int32_t Simulator::read_int(const Operand& o, std::uint32_t address) {
  switch (o.kind) {
    case Operand::Register:
      return get_int(o.reg);
    case Operand::IntImm:
      return o.value;
    case Operand::Direct:
    case Operand::Indirect: {
      data_access(address);
      std::uint32_t v = 0;
      if (pop_input(address, v)) return static_cast<std::int32_t>(v);
      return static_cast<std::int32_t>(word(address));
    }
    default:
      throw std::runtime_error("c40: no integer operand");
  }
}

RunStats Simulator::run(std::uint32_t entry, std::uint64_t max_instructions) {
  RunStats stats;
  stats_ = &stats;
  counts_.assign(regions_.size(), RegionCounts{});
  executions_.clear();
  std::uint32_t pc = entry;
  int call_depth = 0;
  // Delayed control transfer: instructions still to run before it takes effect.
  int delay_slots = 0;
  bool delayed_taken = false;
  std::uint32_t delayed_target = 0;
  // RPTS: the repeated instruction's address and the executions left.
  std::uint64_t rpts_left = 0;
  std::uint32_t rpts_address = 0;
  bool rpts_first = false;
  // RPTB: the block's start and end (RS, RE) and counter RC in the registers; active flag.
  bool block_active = false;
  // Execute cycle of the last write to each register-conflict group (SPRU063 8.2.2).
  constexpr std::int64_t kLongAgo = -1000;
  std::int64_t group_write[4] = {kLongAgo, kLongAgo, kLongAgo, kLongAgo};
  std::int64_t t = 0;  // the execute cycle of the last instruction

  for (;;) {
    if (stats.instructions >= max_instructions) throw std::runtime_error("c40: instruction limit reached");
    const Instruction& in = fetch(pc);
    if (!in.valid()) {
      std::ostringstream s;
      s << "c40: word 0x" << std::hex << in.word << " at 0x" << pc << " is outside the simulated subset";
      throw std::runtime_error(s.str());
    }
    ++executions_[pc];
    ++stats.instructions;
    const bool repeating = rpts_left > 0 && pc == rpts_address;
    std::int64_t cost = 1;
    // Instruction fetch wait states (an RPTS-repeated instruction is fetched once: SPRU063 7.1).
    if (!repeating || rpts_first) {
      if (MemoryRegion* r = region_of(pc)) {
        cost += r->wait_states;
        stats.wait_state_cycles += static_cast<std::uint64_t>(r->wait_states);
        ++counts_[static_cast<std::size_t>(r - regions_.data())].fetches;
        ++stats.fetches;
      }
    }
    // Register conflicts: a group used for addressing in this instruction's decode phase must
    // have been written at least 3 cycles before this instruction's execute (SPRU063 8.2.2).
    std::int64_t ready = 0;
    auto needs = [&](int group) {
      if (group > 0) ready = std::max(ready, group_write[group] + 3);
    };
    for (int k = 0; k < in.units; ++k) {
      const Unit& u = in.unit[k];
      for (const Operand* o : {&u.a, &u.b, &u.dst}) {
        if (o->kind == Operand::Indirect) {
          needs(1);
        } else if (o->kind == Operand::Direct) {
          needs(2);
        }
      }
    }
    if (in.unit[0].op == Op::Call || in.unit[0].op == Op::Retscond || in.unit[0].op == Op::Reticond) needs(3);
    if (in.unit[0].op == Op::Dbcond) needs(1);  // DBcond decrements its AR in the decode phase
    const std::int64_t stall = std::max<std::int64_t>(0, ready - (t + 1));
    stats.conflict_stalls += static_cast<std::uint64_t>(stall);
    cost += stall;

    std::uint32_t next_pc = pc + 1;
    data_wait_ = 0;  // CALL's and RETS's stack accesses below add to it too
    bool stop = false;
    int control_extra = 0;  // cycles beyond one (standard branches, calls, returns, repeats)
    const Unit& u0 = in.unit[0];
    switch (u0.op) {
      case Op::Bcond:
      case Op::Br: {
        const bool taken = u0.op == Op::Br || condition(in.cond);
        std::uint32_t target;
        if (u0.a.kind == Operand::PcRelative)
          target = pc + (in.delayed ? 3u : 1u) + static_cast<std::uint32_t>(u0.a.value);
        else
          target = static_cast<std::uint32_t>(get_int(u0.a.reg));
        if (in.delayed) {
          delay_slots = 3;
          delayed_taken = taken;
          delayed_target = target;
        } else {
          control_extra = 3;  // a standard branch: 4 cycles (SPRU063 8.2.1, BcondD/Bcond "Cycles")
          if (taken) next_pc = target;
        }
        break;
      }
      case Op::Dbcond: {
        std::uint32_t& ar = other_[u0.b.reg];
        ar -= 1;
        const bool taken = static_cast<std::int32_t>(ar) >= 0 && condition(in.cond);
        const std::uint32_t target = pc + (in.delayed ? 3u : 1u) + static_cast<std::uint32_t>(u0.a.value);
        if (in.delayed) {
          delay_slots = 3;
          delayed_taken = taken;
          delayed_target = target;
        } else {
          control_extra = 3;
          if (taken) next_pc = target;
        }
        break;
      }
      case Op::Call: {
        other_[SP] += 1;  // *++SP = PC + 1: one data write (SPRU063, CALL)
        data_access(other_[SP]);
        word(other_[SP]) = pc + 1;
        next_pc = pc + 1 + static_cast<std::uint32_t>(u0.a.value);
        control_extra = 3;
        ++call_depth;
        group_write[3] = t + 1 + stall;
        break;
      }
      case Op::Retscond:
      case Op::Reticond: {
        // RETScond and RETIcond: 4 cycles (SPRU063, their "Cycles"). RETScond pops PC = *SP--, a
        // data read, the caller's too; RETIcond sets the global interrupt enable again (ST's GIE,
        // bit 13; SPRU063 13, RETIcond). With no CALL open either ends the run: the routine's or
        // the handler's return.
        control_extra = 3;
        if (condition(in.cond)) {
          if (u0.op == Op::Retscond)
            data_access(other_[SP]);
          else
            st_ |= 1u << 13;
          if (call_depth == 0) {
            stop = true;
          } else {
            next_pc = word(other_[SP]);
            other_[SP] -= 1;
            --call_depth;
            group_write[3] = t + 1 + stall;
          }
        }
        break;
      }
      case Op::Idle:
        stop = true;
        break;
      case Op::Rpts: {
        const std::uint32_t n = static_cast<std::uint32_t>(read_int(u0.a, effective_address(u0.a)));
        other_[RC] = n;
        rpts_left = static_cast<std::uint64_t>(n) + 1;
        rpts_address = pc + 1;
        rpts_first = true;
        control_extra = 3;  // RPTS: 4 cycles (SPRU063 7.1)
        break;
      }
      case Op::Rptb: {
        other_[RS] = pc + (in.delayed ? 4u : 1u);
        other_[RE] = pc + (in.delayed ? 3u : 1u) + static_cast<std::uint32_t>(u0.a.value);
        block_active = true;
        if (!in.delayed) control_extra = 3;  // RPTB 4 cycles, RPTBD 1 (SPRU063 7.1)
        break;
      }
      default: {
        // Data operations: addresses first (decode), then every source read (read), then every
        // result written (execute): the two halves of a parallel pair see each other's old values.
        std::uint32_t addr[2][3] = {};
        for (int k = 0; k < in.units; ++k) {
          const Unit& u = in.unit[k];
          addr[k][0] = effective_address(u.a);
          addr[k][1] = effective_address(u.b);
          addr[k][2] = effective_address(u.dst);
        }
        struct Result {
          bool write = false, is_float = false, to_memory = false, flags = false, cmp = false;
          float f = 0;
          std::int64_t i = 0;
          bool carry = false, overflow = false;
        } res[2];
        for (int k = 0; k < in.units; ++k) {
          const Unit& u = in.unit[k];
          Result& r = res[k];
          const std::uint32_t* a = addr[k];
          // The second source: the three-operand forms' `b`, the two-operand forms' destination.
          auto second_f = [&]() { return u.three ? read_float(u.b, a[1]) : read_float(u.dst, a[2]); };
          auto second_i = [&]() { return u.three ? read_int(u.b, a[1]) : read_int(u.dst, a[2]); };
          r.write = true;
          r.flags = true;
          switch (u.op) {
            case Op::Nop:
              if (u.a.kind == Operand::Indirect) (void)read_int(u.a, a[0]);
              r.write = false;
              r.flags = false;
              break;
            case Op::Ldf:
              r.is_float = true;
              r.f = read_float(u.a, a[0]);
              break;
            case Op::Ldi:
              r.i = read_int(u.a, a[0]);
              break;
            case Op::Ldfcond:
              r.flags = false;
              r.is_float = true;
              r.write = condition(in.cond);
              r.f = read_float(u.a, a[0]);
              break;
            case Op::Ldicond:
              r.flags = false;
              r.write = condition(in.cond);
              r.i = read_int(u.a, a[0]);
              break;
            case Op::Stf:
              r.to_memory = true;
              r.is_float = true;
              r.flags = false;
              r.f = get_float(u.a.reg);
              break;
            case Op::Sti:
              r.to_memory = true;
              r.flags = false;
              r.i = get_int(u.a.reg);
              break;
            case Op::Float:
              r.is_float = true;
              r.f = static_cast<float>(read_int(u.a, a[0]));
              break;
            case Op::Fix: {
              const float v = read_float(u.a, a[0]);  // FIX is the floor (SPRU063, FIX)
              const double fl = std::floor(static_cast<double>(v));
              r.overflow = fl > 2147483647.0 || fl < -2147483648.0;
              r.i = r.overflow ? (v > 0 ? 0x7fffffff : std::numeric_limits<std::int32_t>::min()) : static_cast<std::int64_t>(fl);
              break;
            }
            case Op::Absf:
              r.is_float = true;
              r.f = std::fabs(read_float(u.a, a[0]));
              break;
            case Op::Negf:
              r.is_float = true;
              r.f = -read_float(u.a, a[0]);
              break;
            case Op::Addf:
              r.is_float = true;
              r.f = second_f() + read_float(u.a, a[0]);
              break;
            case Op::Subf:
              r.is_float = true;
              r.f = second_f() - read_float(u.a, a[0]);
              break;
            case Op::Subrf:
              r.is_float = true;
              r.f = read_float(u.a, a[0]) - second_f();
              break;
            case Op::Mpyf:
              r.is_float = true;
              r.f = second_f() * read_float(u.a, a[0]);
              break;
            case Op::Cmpf:
              r.cmp = true;
              r.is_float = true;
              r.write = false;
              r.f = second_f() - read_float(u.a, a[0]);
              break;
            case Op::Rcpf:
            case Op::Rsqrf: {
              // The C4x's seeds (SPRU063, RCPF and RSQRF): modelled as 1/x and 1/sqrt(x) with
              // their mantissas cut to 8 fraction bits, the accuracy the listings' two Newton
              // steps assume. Of 0: the largest float (our reading of the overflow the User's Guide
              // gives; no listing uses it); RSQRF of a negative number is a listing error.
              const float v = read_float(u.a, a[0]);
              r.is_float = true;
              if (v == 0.0f) {
                r.f = std::numeric_limits<float>::max();
                break;
              }
              if (u.op == Op::Rsqrf && v < 0.0f) throw std::runtime_error("c40: RSQRF of a negative number");
              int e = 0;
              const float m = std::frexp(u.op == Op::Rcpf ? 1.0f / v : 1.0f / std::sqrt(v), &e);
              r.f = std::ldexp(std::trunc(m * 512.0f) / 512.0f, e);
              break;
            }
            case Op::Addi:
            case Op::Subi:
            case Op::Subri:
            case Op::Cmpi: {
              const std::int64_t x = read_int(u.a, a[0]), y = second_i();
              const std::int64_t v = u.op == Op::Addi ? y + x : (u.op == Op::Subri ? x - y : y - x);
              r.i = v;
              r.overflow = v > std::numeric_limits<std::int32_t>::max() || v < std::numeric_limits<std::int32_t>::min();
              const std::uint64_t ux = static_cast<std::uint32_t>(x), uy = static_cast<std::uint32_t>(y);
              r.carry = u.op == Op::Addi ? ((ux + uy) >> 32) != 0 : (u.op == Op::Subri ? ux < uy : uy < ux);
              if (u.op == Op::Cmpi) {
                r.cmp = true;
                r.write = false;
              }
              break;
            }
            case Op::Mpyi: {
              // MPYI multiplies the 24 LSBs of its operands, signed, and keeps 32 bits (SPRU063, MPYI).
              auto low24 = [](std::int32_t v) { return static_cast<std::int64_t>((static_cast<std::uint32_t>(v) << 8)); };
              const std::int64_t x = static_cast<std::int32_t>(low24(read_int(u.a, a[0]))) >> 8;
              const std::int64_t y = static_cast<std::int32_t>(low24(second_i())) >> 8;
              r.i = static_cast<std::int32_t>(static_cast<std::uint32_t>(x * y));
              break;
            }
            case Op::And:
              r.i = second_i() & read_int(u.a, a[0]);
              break;
            case Op::Andn:
              r.i = second_i() & ~read_int(u.a, a[0]);
              break;
            case Op::Or:
              r.i = second_i() | read_int(u.a, a[0]);
              break;
            case Op::Xor:
              r.i = second_i() ^ read_int(u.a, a[0]);
              break;
            case Op::Not:
              r.i = ~read_int(u.a, a[0]);
              break;
            case Op::Absi: {
              const std::int64_t v = read_int(u.a, a[0]);
              r.i = v < 0 ? -v : v;
              break;
            }
            case Op::Negi:
              r.i = -static_cast<std::int64_t>(read_int(u.a, a[0]));
              break;
            case Op::Lsh:
            case Op::Ash: {
              // The count is the 7 LSBs, signed: positive left, negative right (SPRU063, ASH/LSH).
              std::int32_t count = read_int(u.a, a[0]) & 0x7f;
              if (count >= 64) count -= 128;
              const std::int32_t v = second_i();
              std::uint32_t out;
              if (count >= 32 || count <= -32)
                out = (u.op == Op::Ash && count < 0 && v < 0) ? 0xffffffffu : 0u;
              else if (count >= 0)
                out = static_cast<std::uint32_t>(v) << count;
              else if (u.op == Op::Ash)
                out = static_cast<std::uint32_t>(v >> -count);
              else
                out = static_cast<std::uint32_t>(v) >> -count;
              r.i = static_cast<std::int32_t>(out);
              break;
            }
            default:
              throw std::runtime_error(std::string("c40: cannot execute ") + op_name(u.op));
          }
        }
        for (int k = 0; k < in.units; ++k) {
          const Unit& u = in.unit[k];
          Result& r = res[k];
          if (r.is_float) r.f = flush(r.f);
          if (r.cmp) {
            if (r.is_float)
              set_flags_float(r.f);
            else
              set_flags_int(r.i, r.carry, r.overflow);
            continue;
          }
          if (!r.write) continue;
          if (r.to_memory) {
            const std::uint32_t address = addr[k][2];
            data_access(address);
            word(address) = r.is_float ? to_c4x_single(r.f) : static_cast<std::uint32_t>(r.i);
            continue;
          }
          const int d = u.dst.reg;
          if (r.is_float) {
            if (!is_extended(d)) throw std::runtime_error("c40: float result into a non-extended register");
            ext_[d] = ExtendedReg{0, r.f, true};
          } else {
            write_raw(d, static_cast<std::uint32_t>(r.i));
          }
          // Condition flags follow a write to R0-R11 only (SPRU063, "Status register").
          if (r.flags && is_extended(d)) {
            if (r.is_float)
              set_flags_float(r.f);
            else
              set_flags_int(r.i, r.carry, r.overflow);
          }
          const int g = conflict_group(d);
          if (g) group_write[g] = t + cost + data_wait_;  // written in this instruction's execute
        }
        break;
      }
    }
    cost += data_wait_ + control_extra;
    stats.wait_state_cycles += static_cast<std::uint64_t>(data_wait_);
    stats.branch_cycles += static_cast<std::uint64_t>(control_extra);
    t += cost;

    // Program counter: RPTS repeats, then RPTB's end of block, then a delayed transfer's last slot.
    if (repeating) {
      rpts_first = false;
      if (--rpts_left > 0) next_pc = pc;
    }
    if (block_active && pc == other_[RE] && next_pc == pc + 1) {
      if (other_[RC] > 0 && static_cast<std::int32_t>(other_[RC]) > 0) {
        other_[RC] -= 1;
        next_pc = other_[RS];
      } else {
        block_active = false;
      }
    }
    if (delay_slots > 0 && !(u0.op == Op::Bcond || u0.op == Op::Br || u0.op == Op::Dbcond)) {
      if (--delay_slots == 0 && delayed_taken) next_pc = delayed_target;
    } else if (delay_slots > 0 && (u0.op == Op::Bcond || u0.op == Op::Br || u0.op == Op::Dbcond) && !in.delayed) {
      throw std::runtime_error("c40: a branch in a delayed branch's slots");
    }
    if (stop) break;
    pc = next_pc;
  }
  stats.cycles = static_cast<std::uint64_t>(t);
  for (std::size_t i = 0; i < regions_.size(); ++i)
    if (counts_[i].fetches || counts_[i].data_accesses) stats.regions[regions_[i].name] = counts_[i];
  stats_ = nullptr;
  return stats;
}

}  // namespace div2a::c40
