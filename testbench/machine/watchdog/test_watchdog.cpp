// The progress watchdog alone (models/machine/watchdog/, docs/faults.md): it observes one image
// processor that never starts its software, the central bus and the frame buffer unit, while a
// stand-in for the central processor writes final values through the bus at times the test
// chooses: the only progress there is. The watchdog stops the frame once nothing has progressed
// for a whole period, and only then; off with a period of zero; quiet when the frame is done.
#include <catch2/catch.hpp>

#include <cstdint>
#include <string>
#include <vector>

#include <tlm_utils/simple_initiator_socket.h>
#include <tlm_utils/simple_target_socket.h>

#include "machine/central_bus/central_bus.hpp"
#include "machine/central_processor/central_processor.hpp"
#include "machine/image_processor/image_processor.hpp"
#include "machine/watchdog/watchdog.hpp"
#include "testbench/vp_harness.hpp"

using namespace div2a;
using sc_core::sc_time;
using sc_core::SC_US;

namespace {

// The rest of a one-processor machine around the observed units: the I/O processor's link
// sockets (no ring), and the central processor's bus port, which writes a final value for pixel
// k at writes[k] and then notifies `done` if asked.
struct Around : sc_core::sc_module {
  SC_HAS_PROCESS(Around);
  tlm_utils::simple_target_socket<Around> tUp, tDown;
  tlm_utils::simple_initiator_socket<Around> iUp, iDown, iBus;
  std::vector<sc_time> writes;
  bool notify_done = false;
  sc_core::sc_event start, done, never;
  machine::FinalWords w{};
  tlm::tlm_generic_payload t;
  explicit Around(sc_core::sc_module_name n)
      : sc_core::sc_module(n), tUp("tUp"), tDown("tDown"), iUp("iUp"), iDown("iDown"), iBus("iBus") {
    tUp.register_b_transport(this, &Around::refuse);
    tDown.register_b_transport(this, &Around::refuse);
    SC_THREAD(run);
  }
  void refuse(tlm::tlm_generic_payload& p, sc_core::sc_time&) { p.set_response_status(tlm::TLM_GENERIC_ERROR_RESPONSE); }
  void run() {
    start.notify(sc_core::SC_ZERO_TIME);
    for (std::size_t k = 0; k < writes.size(); ++k) {
      sc_core::wait(writes[k] - sc_core::sc_time_stamp());
      w[0] = static_cast<std::uint32_t>(k);
      machine::write_payload(t, machine::kFrameBufferBase + w[0], w.data(), machine::kFinalValueBytes);
      sc_time d = sc_core::SC_ZERO_TIME;
      iBus->b_transport(t, d);
    }
    if (notify_done) done.notify(sc_core::SC_ZERO_TIME);
  }
};

struct Bench {
  machine::Checks checks;
  machine::Netlist netlist;
  machine::MachineParams mp;
  Around around{"around"};
  std::vector<std::uint64_t> frame_start_cycle{0};
  sc_time origin = sc_core::SC_ZERO_TIME;
  std::unique_ptr<machine::ImageProcessor> ip;
  std::unique_ptr<machine::CentralBus> bus;
  std::unique_ptr<machine::FrameBufferUnit> fbu;
  std::unique_ptr<machine::Watchdog> watchdog;
  Bench(const sc_time& period, std::vector<sc_time> writes, std::uint64_t pixels, bool done = false) {
    mp.vp.memory.clen = 32;
    mp.vp.memory.p = 1;
    const Geometry g = make_geometry(mp.vp.memory);
    around.writes = std::move(writes);
    around.notify_done = done;
    // The ray tracing processor waits for an event nobody notifies: it makes no progress.
    ip = std::make_unique<machine::ImageProcessor>("ip0", 0, mp, g, around.never, checks, netlist);
    bus = std::make_unique<machine::CentralBus>("bus", mp.bus, 1);
    fbu = std::make_unique<machine::FrameBufferUnit>("fbu", 8, 8);
    ip->io_processor().iSocketUp.bind(around.tUp);
    ip->io_processor().iSocketDown.bind(around.tDown);
    around.iUp.bind(ip->io_processor().tSocketUp);
    around.iDown.bind(ip->io_processor().tSocketDown);
    ip->ray_tracing_processor().iSocketBus.bind(*bus->tSocket[0]);
    around.iBus.bind(*bus->tSocket[1]);
    bus->iSocketFrameBuffer.bind(fbu->tSocket);
    bus->iSocketLoad[0]->bind(ip->tSocketLoad);
    machine::Watchdog::Observed o;
    o.image_processors = {ip.get()};
    o.bus = bus.get();
    o.frame_buffer_unit = fbu.get();
    o.frame_start_cycle = &frame_start_cycle;
    o.frame_origin = &origin;
    o.pixels = pixels;
    watchdog = std::make_unique<machine::Watchdog>("watchdog", period, o, checks, around.start, around.done);
  }
};

std::vector<sc_time> every(double from_us, double step_us, int count) {
  std::vector<sc_time> v;
  for (int k = 0; k < count; ++k) v.emplace_back(from_us + step_us * k, SC_US);
  return v;
}

}  // namespace

TEST_CASE("watchdog: progress more often than once a period never stops the frame, a period without any stops it",
          "[machine][watchdog]") {
  vptest::fresh_simcontext();
  // A final value every 60 us from 0 to 960 us, the period 100 us, 64 pixels: 17 written.
  Bench b(sc_time(100, SC_US), every(0, 60, 17), 64);
  sc_core::sc_start();
  REQUIRE(b.checks.stopped);
  REQUIRE(b.fbu->finals() == 17u);
  // The last progress at 960 us (and its bus transfer just after): the stop comes a whole period
  // later, at the check where the period has passed, so within (1060, 1160] us.
  const double at = sc_core::sc_time_stamp().to_seconds() * 1e6;
  CHECK(at > 1060);
  CHECK(at <= 1160 + 1);
  REQUIRE(b.checks.diagnoses.size() >= 2);
  CHECK(b.checks.diagnoses.front().rfind("watchdog: no progress for ", 0) == 0);
  CHECK(b.checks.diagnoses.front().find("0 rays outstanding") != std::string::npos);
  CHECK(b.checks.diagnoses.back().rfind("watchdog: the frame stopped at ", 0) == 0);
  // Nothing waits on anything: the diagnosis says so, and names no deadlock.
  bool nothing = false, deadlock = false;
  for (const std::string& d : b.checks.diagnoses) {
    nothing = nothing || d.find("nothing is in flight") != std::string::npos;
    deadlock = deadlock || d.find("deadlock") != std::string::npos;
  }
  CHECK(nothing);
  CHECK_FALSE(deadlock);
}

TEST_CASE("watchdog: with no progress at all it stops the frame one period after its start, and not before",
          "[machine][watchdog]") {
  vptest::fresh_simcontext();
  Bench b(sc_time(250, SC_US), {}, 64);
  sc_core::sc_start();
  REQUIRE(b.checks.stopped);
  CHECK(sc_core::sc_time_stamp() == sc_time(250, SC_US));
  CHECK(b.checks.diagnoses.front() == "watchdog: no progress for 250 us of simulated time at 250 us, 0 rays outstanding");
  CHECK(b.watchdog->checks_made() == 1u);
}

TEST_CASE("watchdog: off with a period of zero, and quiet once every pixel is done", "[machine][watchdog]") {
  {
    vptest::fresh_simcontext();
    Bench b(sc_core::SC_ZERO_TIME, {}, 64);  // off: the simulation runs out of events, nothing stopped
    sc_core::sc_start(sc_time(10, sc_core::SC_MS));
    CHECK_FALSE(b.checks.stopped);
    CHECK(b.watchdog->checks_made() == 0u);
  }
  {
    vptest::fresh_simcontext();
    // Every pixel of a 4-pixel frame written, 50 us apart with a 100 us period: done, not stopped.
    Bench b(sc_time(100, SC_US), every(0, 50, 4), 4, true);
    sc_core::sc_start();
    CHECK_FALSE(b.checks.stopped);
    CHECK(b.checks.diagnoses.empty());
  }
}
