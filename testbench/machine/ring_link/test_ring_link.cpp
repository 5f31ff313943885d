// A ring link direction alone (models/machine/ring_link/, docs/machine.md), driven through its
// sockets by the stand-ins of testbench/machine_harness.hpp: its timing, the port it shares with
// the other direction when there is one port per neighbour, back-pressure through the protocol.
#include <catch2/catch.hpp>

#include <algorithm>
#include <map>
#include <random>
#include <set>

#include "machine/ring_link/ring_link.hpp"
#include "testbench/machine_harness.hpp"
#include "testbench/vp_harness.hpp"

using namespace div2a;
using sc_core::SC_NS;
using sc_core::SC_PS;
using sc_core::sc_time;
using sc_core::SC_US;

namespace {

// A link direction between a sender and a receiver of the harness, on a port of its own (two
// ports per neighbour) or shared with the other direction (one port).
struct OneLink {
  machine::CommPort port;
  machine::LinkDirection up, down;
  mtest::LinkReceiver rx_up, rx_down;
  OneLink(const machine::LinkParams& lp, machine::CommPort* shared)
      : up("up", lp, port, 0, 0, 1, 2), down("down", lp, shared ? port : other_, 1, 1, 0, 2), rx_up("rx_up"), rx_down("rx_down") {
    other_.token = 1;
    up.iSocket.bind(rx_up.tSocket);
    down.iSocket.bind(rx_down.tSocket);
  }
  machine::CommPort other_;
};

}  // namespace

TEST_CASE("a ring link direction: 48 bytes at 20 Mbyte/s, the latency, one message at a time, both directions at once",
          "[transactions][link]") {
  vptest::fresh_simcontext();
  machine::LinkParams lp;  // 20 Mbyte/s, 100 ns, two ports per neighbour
  OneLink l(lp, nullptr);
  std::vector<sc_time> returned;
  mtest::LinkSender a("a", [&](mtest::LinkSender& s) {
    sc_core::wait(1, SC_US);
    returned.push_back(s.send(1));
    returned.push_back(s.send(2));  // offered while the first still crosses
  });
  mtest::LinkSender b("b", [&](mtest::LinkSender& s) {
    sc_core::wait(1, SC_US);
    s.send(3, 0);
  });
  a.iSocket.bind(l.up.tSocket);
  b.iSocket.bind(l.down.tSocket);
  sc_core::sc_start();
  REQUIRE(l.rx_up.got.size() == 2);
  REQUIRE(l.rx_down.got.size() == 1);
  // 48 bytes at 20 Mbyte/s cross in 2.4 us and arrive 100 ns later; the second waits for the
  // first; the other direction carries at the same time.
  CHECK(l.rx_up.got[0].when == sc_time(3500, SC_NS));
  CHECK(l.rx_up.got[0].message.pixel == 1);
  CHECK(l.rx_up.got[1].when == sc_time(5900, SC_NS));
  CHECK(l.rx_down.got[0].when == sc_time(3500, SC_NS));
  CHECK(l.up.stats().queued_time == sc_time(2400, SC_NS));
  CHECK(l.up.stats().busy_time == sc_time(4800, SC_NS));
  CHECK(l.up.stats().messages == 2);
  CHECK(l.up.stats().delivered == 2);
  CHECK(l.down.stats().token_transfers == 0);
  // The sender's DMA carries the message: the calls return at once, the crossing is annotated.
  CHECK(returned == std::vector<sc_time>{sc_time(1, SC_US), sc_time(1, SC_US)});
}

TEST_CASE("one port per neighbour: both directions share it and the token changes hands", "[transactions][link]") {
  vptest::fresh_simcontext();
  machine::LinkParams lp;
  lp.ports_per_neighbour = 1;
  lp.token_transfer_ns = 150;
  OneLink l(lp, &l.port);
  mtest::LinkSender a("a", [&](mtest::LinkSender& s) {
    sc_core::wait(1, SC_US);
    s.send(1);
    s.send(2);
  });
  mtest::LinkSender b("b", [&](mtest::LinkSender& s) {
    sc_core::wait(1, SC_US);
    sc_core::wait(sc_core::SC_ZERO_TIME);  // after a's two
    s.send(3, 0);
    sc_core::wait(20, SC_US);
    s.send(4, 0);  // the port is free, and the token is at this end now
  });
  a.iSocket.bind(l.up.tSocket);
  b.iSocket.bind(l.down.tSocket);
  sc_core::sc_start();
  REQUIRE(l.rx_down.got.size() == 2);
  // The token starts with up: down waits for both of up's crossings, then for the token.
  CHECK(l.rx_up.got[1].when == sc_time(5900, SC_NS));
  CHECK(l.rx_down.got[0].when == sc_time(1000 + 4800 + 150 + 2400 + 100, SC_NS));
  CHECK(l.rx_down.got[1].when == sc_time(21000 + 2400 + 100, SC_NS));
  CHECK(l.down.stats().token_transfers == 1);
  CHECK(l.up.stats().token_transfers == 0);
  CHECK(l.down.stats().busy_time == sc_time(2 * 2400 + 150, SC_NS));
}

TEST_CASE(
    "a receiver without room leaves the message in the port FIFOs and the next sender waits: back-pressure through "
    "the protocol",
    "[transactions][link]") {
  vptest::fresh_simcontext();
  machine::LinkParams lp;
  OneLink l(lp, nullptr);
  l.rx_up.full = true;
  std::vector<sc_time> returned;
  mtest::LinkSender a("a", [&](mtest::LinkSender& s) {
    returned.push_back(s.send(1));  // into the FIFOs: the receiver withholds its answer
    returned.push_back(s.send(2));  // the FIFOs still hold message 1: this call waits
  });
  mtest::LinkSender freer("freer", [&](mtest::LinkSender&) {
    sc_core::wait(10, SC_US);
    CHECK(l.up.stats().holding);
    CHECK(l.up.stats().waiting == 1);
    l.rx_up.release();
  });
  a.iSocket.bind(l.up.tSocket);
  freer.iSocket.bind(l.down.tSocket);
  sc_core::sc_start();
  REQUIRE(l.rx_up.got.size() == 2);
  CHECK(returned == std::vector<sc_time>{sc_time(0, SC_NS), sc_time(10, SC_US)});
  CHECK(l.rx_up.got[0].when == sc_time(10, SC_US));            // taken when room came
  CHECK(l.rx_up.got[1].when == sc_time(10000 + 2500, SC_NS));  // crossed after it
  CHECK(l.up.stats().parked == 1);
  CHECK(l.up.stats().stalls == 1);
  CHECK_FALSE(l.up.stats().holding);
}
