// One port per neighbour in a whole frame (link.ports_per_neighbour=1, models/machine/ring_link/,
// docs/machine.md): the token's hand-over time is charged on the machine's own links, not only on
// the link the unit test drives alone (test_ring_link.cpp). The same frame with and without a
// hand-over time, its links' counters compared.
#include <catch2/catch.hpp>

#include <array>
#include <cstdint>
#include <string>
#include <vector>

#include "scenario/scenario.hpp"
#include "simulation/simulation.hpp"

using namespace div2a;
using sc_core::SC_NS;
using sc_core::sc_time;

namespace {

// docs/machine.md: a ray message is 48 bytes; a port moves 20 Mbyte/s (link.bytes_per_second,
// set below): 2.4 us a crossing.
const sc_time kCrossing(2400, SC_NS);

struct Direction {
  std::uint64_t messages = 0, token_transfers = 0;
  sc_time busy, busy_until;
};
struct Frame {
  simulation::RunResult r;
  std::vector<std::array<Direction, 2>> links;  // link i: up (P_i -> P_i+1), down
};

Frame half_duplex_frame(int token_ns) {
  const scenario::Scenario sc = scenario::load(DIV2A_SOURCE_DIR "/scenarios/small_test.json",
                                               {"view.pixels=20", "link.ports_per_neighbour=1", "link.bytes_per_second=20e6",
                                                "link.token_transfer_ns=" + std::to_string(token_ns)});
  Frame f;
  simulation::RunOptions o;
  o.inspect = [&](const machine::Div2aMachine& m) {
    for (int i = 0; i < m.geometry().p; ++i) {
      std::array<Direction, 2> l;
      for (int d = 0; d < 2; ++d) {
        const machine::LinkDirectionStats& s = m.link(i).direction(d);
        l[static_cast<std::size_t>(d)] = Direction{s.messages, s.token_transfers, s.busy_time, s.busy_until};
      }
      f.links.push_back(l);
    }
  };
  f.r = simulation::run(sc, o);
  return f;
}

// What holds in any one frame with hand-over time T: each direction's busy time is its crossings
// and its hand-overs, and the frame is at least as long as each port's busy time (the port carries
// one crossing or one hand-over at a time: a crossing starts after the port's last and after its
// own hand-over).
void check_one_frame(const Frame& f, int token_ns) {
  INFO("token_transfer_ns " << token_ns);
  REQUIRE(f.r.ok());
  REQUIRE(f.r.frame.complete);
  const sc_time frame = f.r.frame.frame_time, token(token_ns, SC_NS);
  const auto& links = f.r.stats["links"];
  REQUIRE(links.size() == f.links.size());
  for (std::size_t i = 0; i < f.links.size(); ++i) {
    for (std::size_t d = 0; d < 2; ++d) {
      INFO("link " << i << " direction " << d);
      const Direction& x = f.links[i][d];
      // A complete frame's last final value comes after every ray's last crossing, so the
      // frame's end cut nothing off the busy time (Div2aMachine's finish_at).
      CHECK(x.busy_until <= frame);
      CHECK(x.busy == kCrossing * static_cast<double>(x.messages) + token * static_cast<double>(x.token_transfers));
      // stats.json reports the same counters.
      const auto& s = links[i]["directions"][d];
      CHECK(s["messages"].get<std::uint64_t>() == x.messages);
      CHECK(s["token_transfers"].get<std::uint64_t>() == x.token_transfers);
      CHECK(s["busy_ms"].get<double>() == Approx(x.busy.to_seconds() * 1e3).epsilon(1e-5));
    }
    INFO("link " << i);
    CHECK(f.links[i][0].busy + f.links[i][1].busy <= frame);
  }
}

}  // namespace

TEST_CASE("one port per neighbour in a frame: each token hand-over adds its time to the link and the frame",
          "[link][token][simulation]") {
  // 100 ns: docs/machine.md's estimate of the CREQ/CACK hand-over.
  constexpr int kToken = 100;
  const Frame without = half_duplex_frame(0), with = half_duplex_frame(kToken);
  check_one_frame(without, 0);
  check_one_frame(with, kToken);
  REQUIRE(with.links.size() == without.links.size());

  // The rays' routes are the rendering's, not the timing's: every direction carries the same
  // messages in both frames, so the busy time the hand-overs add is exactly their count times T
  // (the hand-overs themselves may differ: they follow the order of the messages).
  std::uint64_t transfers = 0;
  std::size_t busiest = 0, busiest_d = 0;
  for (std::size_t i = 0; i < with.links.size(); ++i)
    for (std::size_t d = 0; d < 2; ++d) {
      INFO("link " << i << " direction " << d);
      const Direction &a = without.links[i][d], &b = with.links[i][d];
      REQUIRE(b.messages == a.messages);
      CHECK(b.busy - a.busy == sc_time(kToken, SC_NS) * static_cast<double>(b.token_transfers));
      transfers += b.token_transfers;
      if (b.busy > with.links[busiest][busiest_d].busy) {
        busiest = i;
        busiest_d = d;
      }
    }
  // The frame has hand-overs to charge, on its busiest link direction too.
  CHECK(transfers > 0);
  {
    INFO("busiest: link " << busiest << " direction " << busiest_d);
    CHECK(with.links[busiest][busiest_d].token_transfers > 0);
    CHECK(with.links[busiest][busiest_d].busy > without.links[busiest][busiest_d].busy);
  }
  // The frame's length is only an inequality: nothing in the model makes a frame longer for every
  // delay added (a later message can reorder the DSPs' work). At 100 ns this frame's links are far
  // from bounding it, and it is no shorter. The frame that must be longer is one whose hand-overs
  // alone keep a port busy for longer than the whole frame without them: a frame is at least its
  // ports' busy time (check_one_frame).
  CHECK(with.r.frame.frame_time >= without.r.frame.frame_time);
  constexpr int kLongToken = 1000000;  // 1 ms a hand-over (the counted frame without them is 14.8 ms)
  const Frame slow = half_duplex_frame(kLongToken);
  check_one_frame(slow, kLongToken);
  sc_time port_tokens;  // the most hand-over time one port carries
  for (const auto& l : slow.links) {
    const sc_time t = sc_time(kLongToken, SC_NS) * static_cast<double>(l[0].token_transfers + l[1].token_transfers);
    if (t > port_tokens) port_tokens = t;
  }
  REQUIRE(port_tokens > without.r.frame.frame_time);
  CHECK(slow.r.frame.frame_time > without.r.frame.frame_time);
}
