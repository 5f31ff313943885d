// Ports P0 and P1 as TLM-2.0 target sockets (docs/register-map.md): a DSP-like initiator writes
// operands and opcodes through P0 and reads results through P1; the records equal the golden's.
#include <catch2/catch.hpp>

#include <tlm_utils/simple_initiator_socket.h>

#include "golden/voxel_processor_golden.hpp"
#include "testbench/vp_harness.hpp"
#include "volume/generators.hpp"
#include "voxel_processor/processor_interface/register_map.hpp"

using namespace div2a;
namespace regs = div2a::vp::regs;

namespace {
struct Dsp : sc_core::sc_module {
  tlm_utils::simple_initiator_socket<Dsp> iSocketP0, iSocketP1;
  sc_core::sc_time bus_cycle{25, sc_core::SC_NS};
  tlm::tlm_response_status last = tlm::TLM_OK_RESPONSE;
  sc_core::sc_time last_delay;
  explicit Dsp(sc_core::sc_module_name n) : sc_core::sc_module(n), iSocketP0("iSocketP0"), iSocketP1("iSocketP1") {}

  std::uint32_t access(tlm_utils::simple_initiator_socket<Dsp>& port, bool write, std::uint32_t address, std::uint32_t data) {
    tlm::tlm_generic_payload t;
    regs::word_payload(t, write, address, &data);
    sc_core::sc_time delay = sc_core::SC_ZERO_TIME;
    port->b_transport(t, delay);
    last = t.get_response_status();
    last_delay = delay;
    sc_core::wait(delay + bus_cycle);  // one DSP bus cycle per access
    return data;
  }
  void write(std::uint32_t a, std::uint32_t d) { access(iSocketP0, true, a, d); }
  std::uint32_t read(std::uint32_t a) { return access(iSocketP1, false, a, 0); }
  void issue(const Instruction& in) {
    write(regs::kX, static_cast<std::uint32_t>(in.point.x) & 0x7FFFFF);
    write(regs::kY, static_cast<std::uint32_t>(in.point.y) & 0x7FFFFF);
    write(regs::kZ, static_cast<std::uint32_t>(in.point.z) & 0x7FFFFF);
    write(regs::kDX, static_cast<std::uint32_t>(in.increment.x) & 0x7FFFFF);
    write(regs::kDY, static_cast<std::uint32_t>(in.increment.y) & 0x7FFFFF);
    write(regs::kDZ, static_cast<std::uint32_t>(in.increment.z) & 0x7FFFFF);
    write(regs::kData, in.value | static_cast<std::uint32_t>(in.segment) << 12);
    write(regs::kLutIndex, in.lut_index);
    write(regs::kLutEntry, in.lut.r | in.lut.g << 8 | in.lut.b << 16 | static_cast<std::uint32_t>(in.lut.opacity) << 24);
    write(regs::kLutHighlight, in.lut.highlight);
    write(regs::kOpcode, static_cast<std::uint32_t>(in.op));
  }
  ResultRecord read_record() {
    ResultRecord r;
    const std::uint32_t v = read(regs::kResultValue);
    r.value = static_cast<VoxelValue>(v & 0xFFF);
    r.flags = static_cast<std::uint8_t>((v >> 16) & 0x1F);
    const std::uint32_t xy = read(regs::kResultNormalXY), zl = read(regs::kResultNormalZLength);
    r.normal = {regs::decode_normal(xy & 0xFFFF), regs::decode_normal(xy >> 16), regs::decode_normal(zl & 0xFFFF)};
    r.length = static_cast<std::uint16_t>(zl >> 16);
    const std::uint32_t cs = read(regs::kResultCountSegment);
    r.count = static_cast<std::uint16_t>(cs & 0xFFFF);
    r.segment = static_cast<SegmentNumber>(cs >> 16);
    const std::uint32_t l = read(regs::kResultLut);
    r.lut = LutEntry{static_cast<std::uint8_t>(l), static_cast<std::uint8_t>(l >> 8), static_cast<std::uint8_t>(l >> 16),
                     static_cast<std::uint8_t>(l >> 24), static_cast<std::uint8_t>(read(regs::kResultHighlight))};
    write(regs::kFlush, 0);
    return r;
  }
};

struct Fixture {
  vp::VoxelProcessor model;
  Dsp dsp;
  static vp::VoxelProcessorParams params() {
    vp::VoxelProcessorParams p;
    p.memory.clen = 32;
    p.memory.p = 2;
    p.memory.ilv = 1;
    p.processor = 1;
    return p;
  }
  Fixture() : model("vp", params()), dsp("dsp") {
    dsp.iSocketP0.bind(model.tSocketP0);
    dsp.iSocketP1.bind(model.tSocketP1);
  }
};
}  // namespace

TEST_CASE("ports: instructions through P0, results through P1, equal to the golden records", "[vp][ports]") {
  vptest::fresh_simcontext();
  Fixture f;
  golden::GoldenVoxelProcessor gold(Fixture::params().memory, 1);
  const Volume vol = make_smooth_volume(32, 21);
  std::vector<Instruction> program;
  // A few stores through the registers, the rest of the volume through the direct interface.
  const auto load = vptest::load_program(vol);
  const auto mixed = vptest::random_program(f.model.geometry(), 8, 300);
  std::vector<ResultRecord> got, want;
  for (const Instruction& in : load) gold.execute(in, want);
  for (const Instruction& in : mixed) gold.execute(in, want);
  std::uint32_t status_empty = 0, empty_value = 1, status_after = 0;
  vptest::ThreadRunner runner("runner", [&] {
    status_empty = f.dsp.read(regs::kStatus);
    empty_value = f.dsp.read(regs::kResultValue);
    f.dsp.write(regs::kStatus, 0xFFFFFFFFu);  // clear the sticky bits
    for (std::size_t i = 0; i < load.size(); ++i) {
      if (i < 50)
        f.dsp.issue(load[i]);
      else
        while (!f.model.push(load[i])) f.model.step();
    }
    for (const Instruction& in : mixed) {
      f.dsp.issue(in);
      while (f.dsp.read(regs::kStatus) & regs::kStatusResultValid) got.push_back(f.dsp.read_record());
    }
    for (int k = 0; k < 100000 && (f.dsp.read(regs::kStatus) & (regs::kStatusBusy | regs::kStatusResultValid)); ++k)
      while (f.dsp.read(regs::kStatus) & regs::kStatusResultValid) got.push_back(f.dsp.read_record());
    f.dsp.write(regs::kFlush, 0);  // nothing left: underflow
    status_after = f.dsp.read(regs::kStatus);
    f.dsp.write(regs::kOpcode, 15);  // not an opcode
    sc_core::sc_stop();
  });
  sc_core::sc_start();
  CHECK((status_empty & regs::kStatusResultValid) == 0);
  CHECK((status_empty & 0x3FF) == 0);
  CHECK(empty_value == 0);  // an empty FIFO reads 0, valid bit clear
  CHECK((status_after & regs::kStickyUnderflow));
  CHECK(f.dsp.last == tlm::TLM_GENERIC_ERROR_RESPONSE);
  REQUIRE(got.size() == want.size());
  CHECK(got == want);
}

TEST_CASE("ports: a full instruction FIFO makes the OPCODE write wait in simulated time", "[vp][ports]") {
  vptest::fresh_simcontext();
  Fixture f;
  std::vector<sc_core::sc_time> delays;
  vptest::ThreadRunner runner("runner", [&] {
    // A trace2 of many points, then 9 resamples written back to back: the ninth must wait.
    Instruction t;
    t.op = Opcode::Trace2;
    t.point = FixedPoint3{make_coord(16, 0), make_coord(1, 0), make_coord(1, 0)};  // subcube (1,0,0): P1
    t.increment = FixedPoint3{0, 0, kCoordOne / 64};                               // 64 points per voxel
    f.dsp.issue(t);
    f.dsp.write(regs::kOpcode, static_cast<std::uint32_t>(Opcode::Resample));
    for (int i = 0; i < 8; ++i) {  // each access costs one bus cycle, plus any wait states
      const sc_core::sc_time before = sc_core::sc_time_stamp();
      f.dsp.write(regs::kOpcode, static_cast<std::uint32_t>(Opcode::Resample));
      delays.push_back(sc_core::sc_time_stamp() - before - f.dsp.bus_cycle);
    }
    sc_core::sc_stop();
  });
  sc_core::sc_start();
  REQUIRE(delays.size() == 8);
  for (int i = 0; i < 7; ++i) CHECK(delays[static_cast<std::size_t>(i)] == sc_core::SC_ZERO_TIME);
  CHECK(delays[7] > sc_core::SC_ZERO_TIME);  // waited for the trace to free stage 1
}

TEST_CASE("ports: results read through P1 while P0 waits on a full instruction FIFO", "[vp][ports]") {
  // The DSP's two buses at once: a writer thread keeps the instruction FIFO full while a reader
  // thread drains the results; no write is refused and every record arrives.
  vptest::fresh_simcontext();
  Fixture f;
  std::size_t read = 0;
  bool refused = false, writer_done = false;
  vptest::ThreadRunner runner(
      "runner",
      [&] {
        Instruction t;
        t.op = Opcode::Trace2;
        t.point = FixedPoint3{make_coord(16, 0), make_coord(1, 0), make_coord(1, 0)};
        t.increment = FixedPoint3{0, 0, kCoordOne / 64};
        f.dsp.issue(t);
        for (int i = 0; i < 40; ++i) {
          f.dsp.write(regs::kOpcode, static_cast<std::uint32_t>(Opcode::Resample));
          refused |= f.dsp.last != tlm::TLM_OK_RESPONSE;
        }
        writer_done = true;
      },
      [&] {
        while (!writer_done || (f.dsp.read(regs::kStatus) & (regs::kStatusBusy | regs::kStatusResultValid)))
          if (f.dsp.read(regs::kResultValue) & regs::kResultValidBit) {
            f.dsp.write(regs::kFlush, 0);
            ++read;
          }
        sc_core::sc_stop();
      });
  sc_core::sc_start();
  CHECK_FALSE(refused);
  CHECK(read == 1u + 64u * 15u + 40u);  // trace2: points from z = 1 to 15.98 and the end record, then 40 resamples
}

TEST_CASE("ports: sticky bits for an empty read and a bad opcode, cleared by writing STATUS", "[vp][ports]") {
  vptest::fresh_simcontext();
  Fixture f;
  std::uint32_t after_errors = 0, after_clear = 0, opcode_read = 1;
  tlm::tlm_response_status bad_opcode = tlm::TLM_OK_RESPONSE, read_only = tlm::TLM_OK_RESPONSE;
  vptest::ThreadRunner runner("runner", [&] {
    f.dsp.read(regs::kResultLut);    // empty: reads 0, sets "empty read"
    f.dsp.write(regs::kOpcode, 14);  // not an opcode
    bad_opcode = f.dsp.last;
    f.dsp.write(regs::kResultValue, 1);  // read-only
    read_only = f.dsp.last;
    opcode_read = f.dsp.read(regs::kOpcode);
    after_errors = f.dsp.read(regs::kStatus);
    f.dsp.write(regs::kStatus, regs::kStickyEmptyRead | regs::kStickyBadOpcode);
    after_clear = f.dsp.read(regs::kStatus);
    sc_core::sc_stop();
  });
  sc_core::sc_start();
  CHECK((after_errors & regs::kStickyEmptyRead));
  CHECK((after_errors & regs::kStickyBadOpcode));
  CHECK(bad_opcode == tlm::TLM_GENERIC_ERROR_RESPONSE);
  CHECK(read_only == tlm::TLM_GENERIC_ERROR_RESPONSE);
  CHECK(opcode_read == 0);
  CHECK((after_clear & (regs::kStickyEmptyRead | regs::kStickyBadOpcode)) == 0);
}

TEST_CASE("ports: an access in the model's past is refused, direct-interface cycles take no simulated time",
          "[vp][ports][evaluation]") {
  // No simulation runs here: the refusal is a throw, and under AddressSanitizer one after a
  // SystemC run trips a false stack-buffer-overflow (google/sanitizers#189).
  vptest::fresh_simcontext();
  Fixture f;
  vp::VoxelProcessor& m = f.model;
  const double period = Fixture::params().clock_period_ns;
  const auto at = [&](std::uint64_t cycle) { return sc_core::sc_time(static_cast<double>(cycle) * period, sc_core::SC_NS); };
  // Direct-interface cycles, then an access at time 0: it sees the pipeline as they left it, and
  // the clock's origin moves with them.
  m.run(25);
  REQUIRE(m.cycle() == 25);
  m.catch_up_access(sc_core::SC_ZERO_TIME);
  CHECK(m.cycle() == 25);
  CHECK(m.cycle_at(sc_core::SC_ZERO_TIME) == 25);
  m.end_access();
  m.catch_up_access(at(10));  // ten cycles later than that access
  CHECK(m.cycle() == 35);
  m.end_access();
  // The poll lookahead runs the pipeline ahead of the accesses' time; an access behind it is refused.
  for (const Instruction& in : vptest::random_program(m.geometry(), 3, 40))
    if (!m.push(in)) break;
  REQUIRE(m.run_until_result(100000));
  const std::uint64_t reached = m.cycle();
  REQUIRE(reached > 36);
  CHECK_THROWS_WITH(m.catch_up_access(at(11)),
                    Catch::Contains("a port access at cycle 36, behind cycle " + std::to_string(reached)) &&
                        Catch::Contains("an access in the model's past"));
  CHECK(m.cycle() == reached);
  // At or after the cycle reached, accesses go on.
  m.catch_up_access(at(reached - 25));
  CHECK(m.cycle() == reached);
  m.catch_up_access(at(reached - 25 + 3));
  CHECK(m.cycle() == reached + 3);
}
