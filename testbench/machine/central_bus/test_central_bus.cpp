// The central bus alone (models/machine/central_bus/, docs/machine.md), driven through its
// sockets by stand-in masters and targets: its transfer times and its arbitration (the order it
// grants, and an independent check of every grant against the policy).
#include <catch2/catch.hpp>

#include <algorithm>
#include <map>
#include <random>
#include <set>

#include "machine/central_bus/central_bus.hpp"
#include "machine/ray_message.hpp"
#include "testbench/vp_harness.hpp"

using namespace div2a;
using sc_core::SC_NS;
using sc_core::SC_PS;
using sc_core::sc_time;
using sc_core::SC_US;

namespace {
// The central bus with p masters (threads on the image processors' sockets) and stand-ins for the
// frame buffer unit (which records what arrives, and when) and the loading targets.
struct BusBench {
  struct Master : sc_core::sc_module {
    SC_HAS_PROCESS(Master);
    tlm_utils::simple_initiator_socket<Master> iSocket;
    std::vector<std::vector<std::pair<sc_time, std::uint32_t>>> plans;  // per thread: (not before, pixel)
    std::map<std::uint32_t, sc_time> requested;                         // pixel -> request time
    Master(sc_core::sc_module_name n, std::vector<std::vector<std::pair<sc_time, std::uint32_t>>> p)
        : sc_core::sc_module(n), iSocket("iSocket"), plans(std::move(p)) {
      for (std::size_t k = 0; k < plans.size(); ++k) sc_core::sc_spawn([this, k] { run(k); });
    }
    void run(std::size_t k) {
      tlm::tlm_generic_payload t;
      machine::FinalWords w{};
      for (const auto& [at, pixel] : plans[k]) {
        if (at > sc_core::sc_time_stamp()) sc_core::wait(at - sc_core::sc_time_stamp());
        w[0] = pixel;
        machine::write_payload(t, machine::kFrameBufferBase + w[0], w.data(), machine::kFinalValueBytes);
        requested[pixel] = sc_core::sc_time_stamp();
        sc_time d = sc_core::SC_ZERO_TIME;
        iSocket->b_transport(t, d);
      }
    }
  };
  struct Sink : sc_core::sc_module {
    tlm_utils::simple_target_socket<Sink> tSocket;
    std::vector<std::pair<std::uint32_t, sc_time>> got;
    explicit Sink(sc_core::sc_module_name n) : sc_core::sc_module(n), tSocket("tSocket") {
      tSocket.register_b_transport(this, &Sink::b);
    }
    void b(tlm::tlm_generic_payload& t, sc_time&) {
      got.emplace_back(*machine::words_of(t), sc_core::sc_time_stamp());
      t.set_response_status(tlm::TLM_OK_RESPONSE);
    }
  };
  machine::CentralBus bus;
  Sink frame_buffer;
  std::vector<std::unique_ptr<Sink>> load;
  std::vector<std::unique_ptr<Master>> masters;
  struct Idle : sc_core::sc_module {
    tlm_utils::simple_initiator_socket<Idle> iSocket;
    explicit Idle(sc_core::sc_module_name n) : sc_core::sc_module(n), iSocket("iSocket") {}
  } central_processor{"central_processor"};
  BusBench(const machine::BusParams& bp, const std::vector<std::vector<std::vector<std::pair<sc_time, std::uint32_t>>>>& plans)
      : bus("bus", bp, static_cast<int>(plans.size())), frame_buffer("frame_buffer") {
    bus.iSocketFrameBuffer.bind(frame_buffer.tSocket);
    for (std::size_t m = 0; m < plans.size(); ++m) {
      load.push_back(std::make_unique<Sink>(("load" + std::to_string(m)).c_str()));
      bus.iSocketLoad[m]->bind(load.back()->tSocket);
      masters.push_back(std::make_unique<Master>(("master" + std::to_string(m)).c_str(), plans[m]));
      masters.back()->iSocket.bind(*bus.tSocket[m]);
    }
    central_processor.iSocket.bind(*bus.tSocket[plans.size()]);
  }
};
}  // namespace

TEST_CASE("central bus transfer times: ceil(bytes / width) bus clocks, also for widths that do not divide the bytes",
          "[transactions][bus]") {
  machine::BusParams bp;  // 4 bytes at 25 MHz
  using machine::CentralBus;
  CHECK(CentralBus::transfer_time(bp, machine::kFinalValueBytes) == sc_time(200, SC_NS));  // 5 words
  bp.width_bytes = 3;
  CHECK(CentralBus::transfer_time(bp, machine::kFinalValueBytes) == sc_time(280, SC_NS));  // 7 words, not 6
  bp.width_bytes = 64;
  CHECK(CentralBus::transfer_time(bp, machine::kFinalValueBytes) == sc_time(40, SC_NS));  // 1 word, not 0
  bp.width_bytes = 6;
  CHECK(CentralBus::transfer_time(bp, 4 * 256) == sc_time(171 * 40, SC_NS));  // a row of 256 voxels: 171 words
  bp.width_bytes = 1;
  bp.clock_mhz = 0.001;
  CHECK(CentralBus::transfer_time(bp, machine::kFinalValueBytes) == sc_time(20, sc_core::SC_MS));
}

TEST_CASE("central bus arbitration: first come, round robin, fixed priority, for requests made while it is busy",
          "[transactions][bus]") {
  using machine::Arbitration;
  using Plan = std::vector<std::pair<sc_time, std::uint32_t>>;
  for (Arbitration a : {Arbitration::FirstComeFirstServed, Arbitration::RoundRobin, Arbitration::FixedPriority}) {
    vptest::fresh_simcontext();
    machine::BusParams bp;
    bp.arbitration = a;
    // Master 0 takes the free bus at 0; while it transfers, 3 asks, then 1, then 2, then 3 again
    // (a second thread of master 3).
    BusBench b(bp, {{Plan{{sc_time(0, SC_PS), 0}}},
                    {Plan{{sc_time(2, SC_PS), 10}}},
                    {Plan{{sc_time(3, SC_PS), 20}}},
                    {Plan{{sc_time(1, SC_PS), 30}}, Plan{{sc_time(4, SC_PS), 31}}}});
    sc_core::sc_start();
    std::vector<std::uint32_t> order;
    for (const auto& g : b.frame_buffer.got) order.push_back(g.first);
    INFO("arbitration " << static_cast<int>(a));
    if (a == Arbitration::FirstComeFirstServed) CHECK(order == std::vector<std::uint32_t>{0, 30, 10, 20, 31});
    if (a == Arbitration::FixedPriority) CHECK(order == std::vector<std::uint32_t>{0, 10, 20, 30, 31});
    if (a == Arbitration::RoundRobin) CHECK(order == std::vector<std::uint32_t>{0, 10, 20, 30, 31});
    REQUIRE(b.frame_buffer.got.size() == 5);
    CHECK(b.frame_buffer.got.back().second == sc_time(1000, SC_NS));  // five transfers of 200 ns back to back
    CHECK(b.bus.transfers() == 5);
    CHECK(b.bus.requests() == 5);
    CHECK(b.bus.max_waiting() == 4);
  }
  for (Arbitration a : {Arbitration::FirstComeFirstServed, Arbitration::RoundRobin, Arbitration::FixedPriority}) {
    vptest::fresh_simcontext();
    machine::BusParams bp;
    bp.arbitration = a;
    // Master 1 transfers and asks again (a second thread) before master 2 asks: round robin
    // passes the bus on to master 2 first.
    BusBench b(bp, {{Plan{}}, {Plan{{sc_time(0, SC_PS), 10}}, Plan{{sc_time(1, SC_PS), 11}}}, {Plan{{sc_time(2, SC_PS), 20}}}});
    sc_core::sc_start();
    std::vector<std::uint32_t> order;
    for (const auto& g : b.frame_buffer.got) order.push_back(g.first);
    INFO("arbitration " << static_cast<int>(a));
    CHECK(order ==
          (a == Arbitration::RoundRobin ? std::vector<std::uint32_t>{10, 20, 11} : std::vector<std::uint32_t>{10, 11, 20}));
  }
}

TEST_CASE("central bus arbitration, checked independently: every grant of random traffic against the policy's definition",
          "[transactions][bus]") {
  // Each grant is held against the requests waiting at its moment, as the test sees them (the
  // masters' own request times; a transfer's start is its arrival at the frame buffer less 200
  // ns): first come first served grants the earliest, fixed priority the lowest master, round
  // robin the first waiting master after the one granted last. Not the bus's own code.
  using machine::Arbitration;
  using Plan = std::vector<std::pair<sc_time, std::uint32_t>>;
  const int masters = 5;
  for (Arbitration a : {Arbitration::FirstComeFirstServed, Arbitration::RoundRobin, Arbitration::FixedPriority}) {
    vptest::fresh_simcontext();
    std::mt19937 rng(7 + static_cast<int>(a));
    std::uniform_int_distribution<int> gap(0, 900);  // ns: the bus is busy most of the time
    std::vector<std::vector<Plan>> plans(masters);
    for (int m = 0; m < masters; ++m) {
      Plan p;
      sc_time t(0, SC_NS);
      for (int k = 0; k < 40; ++k) {
        t += sc_time(gap(rng), SC_NS) + sc_time(m + 1, SC_PS);
        p.emplace_back(t, static_cast<std::uint32_t>(1000 * m + k));
      }
      plans[static_cast<std::size_t>(m)] = {p};
    }
    machine::BusParams bp;
    bp.arbitration = a;
    BusBench b(bp, plans);
    sc_core::sc_start();
    REQUIRE(b.frame_buffer.got.size() == masters * 40u);
    std::map<std::uint32_t, sc_time> requested;
    for (const auto& m : b.masters) requested.insert(m->requested.begin(), m->requested.end());
    std::set<std::uint32_t> done;
    int last = masters;  // round robin starts after the central processor's port
    int contested = 0;
    for (const auto& [pixel, end] : b.frame_buffer.got) {
      const sc_time grant = end - sc_time(200, SC_NS);
      const int m = static_cast<int>(pixel / 1000);
      std::vector<std::pair<sc_time, int>> waiting;  // (request time, master) not yet granted
      for (const auto& [px, t] : requested)
        if (!done.count(px) && t <= grant) waiting.emplace_back(t, static_cast<int>(px / 1000));
      REQUIRE_FALSE(waiting.empty());
      contested += waiting.size() > 1;
      INFO("arbitration " << static_cast<int>(a) << ", pixel " << pixel << " granted at " << grant);
      if (a == Arbitration::FirstComeFirstServed)
        for (const auto& w : waiting) CHECK(requested[pixel] <= w.first);
      if (a == Arbitration::FixedPriority)
        for (const auto& w : waiting) CHECK(m <= w.second);
      if (a == Arbitration::RoundRobin) {
        int want = -1;
        for (int k = 1; k <= masters + 1 && want < 0; ++k)
          for (const auto& w : waiting)
            if (w.second == (last + k) % (masters + 1)) want = w.second;
        CHECK(m == want);
      }
      last = m;
      done.insert(pixel);
    }
    CHECK(contested > 50);  // the traffic did make the masters compete
  }
}
