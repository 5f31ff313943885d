// The base-protocol checker (models/machine/protocol_checker/): the base protocol's legal
// sequences pass it, each broken rule of the generic payload and the base protocol stops the
// simulation with that rule, and the machine with a checker on every binding breaks none and
// runs the same frame as without them.
#include <catch2/catch.hpp>

#include <functional>
#include <string>
#include <vector>

#include "machine/protocol_checker/protocol_checker.hpp"
#include "scenario/scenario.hpp"
#include "simulation/simulation.hpp"
#include "testbench/vp_harness.hpp"

using namespace div2a;
using namespace div2a::machine;
using tlm::tlm_phase;
using tlm::tlm_sync_enum;

namespace {

// An initiator and a target with a checker between them; what each answers is the test's.
struct Ends : sc_core::sc_module {
  tlm_utils::simple_initiator_socket<Ends> iSocket;
  tlm_utils::simple_target_socket<Ends> tSocket;
  ProtocolChecker checker;
  std::function<tlm_sync_enum(tlm::tlm_generic_payload&, tlm_phase&)> target_fw, initiator_bw;
  std::function<void(tlm::tlm_generic_payload&)> target_b;
  explicit Ends(sc_core::sc_module_name n)
      : sc_core::sc_module(n), iSocket("iSocket"), tSocket("tSocket"), checker("checker", "initiator -> target") {
    iSocket.register_nb_transport_bw(this, &Ends::bw);
    tSocket.register_nb_transport_fw(this, &Ends::fw);
    tSocket.register_b_transport(this, &Ends::b);
    iSocket.bind(checker.tSocket);
    checker.iSocket.bind(tSocket);
  }
  tlm_sync_enum fw(tlm::tlm_generic_payload& t, tlm_phase& p, sc_core::sc_time&) { return target_fw(t, p); }
  tlm_sync_enum bw(tlm::tlm_generic_payload& t, tlm_phase& p, sc_core::sc_time&) { return initiator_bw(t, p); }
  void b(tlm::tlm_generic_payload& t, sc_core::sc_time&) { target_b(t); }
  // Calls as the initiator and as the target would.
  tlm_sync_enum send(tlm::tlm_generic_payload& t, tlm_phase p) {
    sc_core::sc_time d = sc_core::SC_ZERO_TIME;
    return iSocket->nb_transport_fw(t, p, d);
  }
  tlm_sync_enum answer(tlm::tlm_generic_payload& t, tlm_phase p) {
    sc_core::sc_time d = sc_core::SC_ZERO_TIME;
    return tSocket->nb_transport_bw(t, p, d);
  }
  void blocking(tlm::tlm_generic_payload& t) {
    sc_core::sc_time d = sc_core::SC_ZERO_TIME;
    iSocket->b_transport(t, d);
  }
};

struct NoFree : tlm::tlm_mm_interface {
  void free(tlm::tlm_generic_payload*) override {}
};

// A one-word write with a memory manager, held by its initiator.
struct Txn {
  NoFree mm;
  tlm::tlm_generic_payload t;
  unsigned char data[4]{};
  Txn() {
    t.set_mm(&mm);
    t.set_command(tlm::TLM_WRITE_COMMAND);
    t.set_address(0x40);
    t.set_data_ptr(data);
    t.set_data_length(4);
    t.set_streaming_width(4);
    t.set_response_status(tlm::TLM_INCOMPLETE_RESPONSE);
    t.acquire();
  }
};

tlm_sync_enum accept_all(tlm::tlm_generic_payload&, tlm_phase&) { return tlm::TLM_ACCEPTED; }

// Runs `body` in a thread of a fresh simulation with the two ends set up by `arrange`.
void simulate(const std::function<void(Ends&)>& arrange, const std::function<void(Ends&)>& body) {
  vptest::fresh_simcontext();
  Ends e("ends");
  e.target_fw = accept_all;
  e.initiator_bw = accept_all;
  e.target_b = [](tlm::tlm_generic_payload& t) { t.set_response_status(tlm::TLM_OK_RESPONSE); };
  arrange(e);
  vptest::ThreadRunner r("runner", [&] { body(e); });
  sc_core::sc_start();
  CHECK(e.checker.in_flight() == 0);
}

}  // namespace

TEST_CASE("protocol checker: the base protocol's sequences pass it", "[protocol_checker]") {
  simulate([](Ends&) {},
           [](Ends& e) {
             Txn a, b, c, d, f;
             // All four phases: BEGIN_REQ accepted, END_REQ and BEGIN_RESP on the backward path, END_RESP.
             CHECK(e.send(a.t, tlm::BEGIN_REQ) == tlm::TLM_ACCEPTED);
             CHECK(e.answer(a.t, tlm::END_REQ) == tlm::TLM_ACCEPTED);
             a.t.set_response_status(tlm::TLM_OK_RESPONSE);
             CHECK(e.answer(a.t, tlm::BEGIN_RESP) == tlm::TLM_ACCEPTED);
             e.target_fw = [](tlm::tlm_generic_payload&, tlm_phase&) { return tlm::TLM_COMPLETED; };
             CHECK(e.send(a.t, tlm::END_RESP) == tlm::TLM_COMPLETED);
             // Completed at once.
             e.target_fw = [](tlm::tlm_generic_payload& t, tlm_phase&) {
               t.set_response_status(tlm::TLM_OK_RESPONSE);
               return tlm::TLM_COMPLETED;
             };
             CHECK(e.send(b.t, tlm::BEGIN_REQ) == tlm::TLM_COMPLETED);
             // END_REQ on the return path, BEGIN_RESP later answered with TLM_COMPLETED (as the
             // ring's links answer an I/O processor).
             e.target_fw = [](tlm::tlm_generic_payload&, tlm_phase& p) {
               p = tlm::END_REQ;
               return tlm::TLM_UPDATED;
             };
             CHECK(e.send(c.t, tlm::BEGIN_REQ) == tlm::TLM_UPDATED);
             e.initiator_bw = [](tlm::tlm_generic_payload&, tlm_phase& p) {
               p = tlm::END_RESP;
               return tlm::TLM_COMPLETED;
             };
             c.t.set_response_status(tlm::TLM_OK_RESPONSE);
             CHECK(e.answer(c.t, tlm::BEGIN_RESP) == tlm::TLM_COMPLETED);
             // BEGIN_RESP straight after BEGIN_REQ (the request's end implied): a new request may follow.
             e.target_fw = accept_all;
             CHECK(e.send(d.t, tlm::BEGIN_REQ) == tlm::TLM_ACCEPTED);
             d.t.set_response_status(tlm::TLM_OK_RESPONSE);
             CHECK(e.answer(d.t, tlm::BEGIN_RESP) == tlm::TLM_COMPLETED);
             // b_transport.
             e.blocking(f.t);
             CHECK(f.t.is_response_ok());
             CHECK(e.checker.nb_transactions() == 4);
             CHECK(e.checker.blocking_calls() == 1);
           });
}

TEST_CASE("protocol checker: each broken rule stops the simulation, naming the binding and the rule", "[protocol_checker]") {
  struct Case {
    const char* rule;
    std::function<void(Ends&)> arrange, body;
  };
  const auto none = [](Ends&) {};
  const std::vector<Case> cases = {
      {"the initiator sets the response status to TLM_INCOMPLETE_RESPONSE", none,
       [](Ends& e) {
         Txn a;
         a.t.set_response_status(tlm::TLM_OK_RESPONSE);
         e.send(a.t, tlm::BEGIN_REQ);
       }},
      {"the data length is not 0", none,
       [](Ends& e) {
         Txn a;
         a.t.set_data_length(0);
         e.blocking(a.t);
       }},
      {"the streaming width is not 0", none,
       [](Ends& e) {
         Txn a;
         a.t.set_streaming_width(0);
         e.blocking(a.t);
       }},
      {"the data pointer is not null", none,
       [](Ends& e) {
         Txn a;
         a.t.set_data_ptr(nullptr);
         e.blocking(a.t);
       }},
      {"with a byte enable pointer, the byte enable length is not 0", none,
       [](Ends& e) {
         Txn a;
         unsigned char be[4] = {0xff, 0xff, 0xff, 0xff};
         a.t.set_byte_enable_ptr(be);
         a.t.set_byte_enable_length(0);
         e.blocking(a.t);
       }},
      {"a transaction sent by nb_transport has a memory manager", none,
       [](Ends& e) {
         Txn a;
         a.t.release();
         a.t.set_mm(nullptr);
         e.send(a.t, tlm::BEGIN_REQ);
       }},
      {"its reference count at least 1", none,
       [](Ends& e) {
         Txn a;
         a.t.release();
         e.send(a.t, tlm::BEGIN_REQ);
       }},
      {"BEGIN_REQ only when no request is in progress", none,
       [](Ends& e) {
         Txn a, b;
         e.send(a.t, tlm::BEGIN_REQ);
         e.send(b.t, tlm::BEGIN_REQ);  // before a's END_REQ
       }},
      {"a transaction object is not sent again while it is in flight", none,
       [](Ends& e) {
         Txn a;
         e.send(a.t, tlm::BEGIN_REQ);
         e.answer(a.t, tlm::END_REQ);
         e.send(a.t, tlm::BEGIN_REQ);
       }},
      {"END_REQ goes on the backward path, never forward", none,
       [](Ends& e) {
         Txn a;
         e.send(a.t, tlm::BEGIN_REQ);
         e.send(a.t, tlm::END_REQ);
       }},
      {"BEGIN_REQ goes on the forward path, never backward", none,
       [](Ends& e) {
         Txn a;
         e.send(a.t, tlm::BEGIN_REQ);
         e.answer(a.t, tlm::BEGIN_REQ);
       }},
      {"a phase after BEGIN_REQ belongs to a transaction in flight", none,
       [](Ends& e) {
         Txn a;
         a.t.set_response_status(tlm::TLM_OK_RESPONSE);
         e.answer(a.t, tlm::BEGIN_RESP);
       }},
      {"END_RESP only after the transaction's BEGIN_RESP", none,
       [](Ends& e) {
         Txn a;
         e.send(a.t, tlm::BEGIN_REQ);
         e.send(a.t, tlm::END_RESP);
       }},
      {"END_REQ once per transaction, before its BEGIN_RESP", none,
       [](Ends& e) {
         Txn a;
         e.send(a.t, tlm::BEGIN_REQ);
         e.answer(a.t, tlm::END_REQ);
         e.answer(a.t, tlm::END_REQ);
       }},
      {"BEGIN_RESP only when no other response is in progress", none,
       [](Ends& e) {
         Txn a, b;
         e.send(a.t, tlm::BEGIN_REQ);
         e.answer(a.t, tlm::END_REQ);
         e.send(b.t, tlm::BEGIN_REQ);
         e.answer(b.t, tlm::END_REQ);
         a.t.set_response_status(tlm::TLM_OK_RESPONSE);
         b.t.set_response_status(tlm::TLM_OK_RESPONSE);
         e.answer(a.t, tlm::BEGIN_RESP);  // accepted: its END_RESP is still to come
         e.answer(b.t, tlm::BEGIN_RESP);
       }},
      {"at BEGIN_RESP: the target has set the response status", none,
       [](Ends& e) {
         Txn a;
         e.send(a.t, tlm::BEGIN_REQ);
         e.answer(a.t, tlm::BEGIN_RESP);
       }},
      {"the target answers END_RESP with TLM_COMPLETED", none,
       [](Ends& e) {
         Txn a;
         e.send(a.t, tlm::BEGIN_REQ);
         a.t.set_response_status(tlm::TLM_OK_RESPONSE);
         e.answer(a.t, tlm::BEGIN_RESP);
         e.send(a.t, tlm::END_RESP);  // the target accepts it
       }},
      {"the initiator answers END_REQ with TLM_ACCEPTED",
       [](Ends& e) { e.initiator_bw = [](tlm::tlm_generic_payload&, tlm_phase&) { return tlm::TLM_COMPLETED; }; },
       [](Ends& e) {
         Txn a;
         e.send(a.t, tlm::BEGIN_REQ);
         e.answer(a.t, tlm::END_REQ);
       }},
      {"TLM_ACCEPTED leaves the phase as it was",
       [](Ends& e) {
         e.target_fw = [](tlm::tlm_generic_payload&, tlm_phase& p) {
           p = tlm::END_REQ;
           return tlm::TLM_ACCEPTED;
         };
       },
       [](Ends& e) {
         Txn a;
         e.send(a.t, tlm::BEGIN_REQ);
       }},
      {"TLM_UPDATED moves BEGIN_REQ on to END_REQ or BEGIN_RESP",
       [](Ends& e) { e.target_fw = [](tlm::tlm_generic_payload&, tlm_phase&) { return tlm::TLM_UPDATED; }; },
       [](Ends& e) {
         Txn a;
         e.send(a.t, tlm::BEGIN_REQ);
       }},
      {"TLM_COMPLETED: the target has set the response status",
       [](Ends& e) { e.target_fw = [](tlm::tlm_generic_payload&, tlm_phase&) { return tlm::TLM_COMPLETED; }; },
       [](Ends& e) {
         Txn a;
         e.send(a.t, tlm::BEGIN_REQ);
       }},
      {"when b_transport returns: the target has set the response status",
       [](Ends& e) { e.target_b = [](tlm::tlm_generic_payload&) {}; },
       [](Ends& e) {
         Txn a;
         e.blocking(a.t);
       }},
      {"when b_transport returns: command, address, data pointer",
       [](Ends& e) {
         e.target_b = [](tlm::tlm_generic_payload& t) {
           t.set_address(t.get_address() + 4);
           t.set_response_status(tlm::TLM_OK_RESPONSE);
         };
       },
       [](Ends& e) {
         Txn a;
         e.blocking(a.t);
       }},
      {"the base protocol has four phases", none,
       [](Ends& e) {
         Txn a;
         e.send(a.t, tlm::UNINITIALIZED_PHASE);
       }},
  };
  for (const Case& c : cases) {
    INFO(c.rule);
    vptest::fresh_simcontext();
    Ends e("ends");
    e.target_fw = accept_all;
    e.initiator_bw = accept_all;
    e.target_b = [](tlm::tlm_generic_payload& t) { t.set_response_status(tlm::TLM_OK_RESPONSE); };
    c.arrange(e);
    vptest::ThreadRunner r("runner", [&] { c.body(e); });
    CHECK_THROWS_WITH(sc_core::sc_start(), Catch::Contains("protocol: initiator -> target: ") && Catch::Contains(c.rule) &&
                                               Catch::Contains("(IEEE 1666-2011 clause 1"));
  }
}

TEST_CASE("protocol checker: b_transport from a method process is refused", "[protocol_checker]") {
  vptest::fresh_simcontext();
  Ends e("ends");
  e.target_b = [](tlm::tlm_generic_payload& t) { t.set_response_status(tlm::TLM_OK_RESPONSE); };
  Txn a;
  sc_core::sc_spawn_options o;
  o.spawn_method();
  sc_core::sc_spawn([&] { e.blocking(a.t); }, "method", &o);
  CHECK_THROWS_WITH(sc_core::sc_start(), Catch::Contains("b_transport may wait: it is never called from a method process"));
}

// Configurations that take every path of the machine's sockets: the three I/O processors, one
// port per neighbour (the token), buffers of no place (messages worked on in the port FIFOs) and
// one place (back-pressure), several rays in flight, interrupt and DMA, a sequence of frames.
TEST_CASE("protocol checker: the machine with a checker on every binding breaks no rule and runs the same frame",
          "[protocol_checker][machine]") {
  const std::string small = DIV2A_SOURCE_DIR "/scenarios/small_test.json";
  const std::vector<std::vector<std::string>> configurations = {
      {},
      {"io.kind=\"router\""},
      {"io.kind=\"c40\"", "link.buffer_messages=1"},
      {"link.buffer_messages=0"},
      {"link.ports_per_neighbour=1"},
      {"dsp.rays_in_flight=4", "dsp.result_reading=\"interrupt\""},
      {"dsp.result_reading=\"dma\""},
      {"sequence.frames=2"},
  };
  for (const auto& set : configurations) {
    std::string what;
    for (const auto& s : set) what += s + " ";
    INFO(what);
    auto on = set;
    on.push_back("checks.protocol=true");
    const simulation::RunResult without = simulation::run(scenario::load(small, set));
    const simulation::RunResult with = simulation::run(scenario::load(small, on));
    REQUIRE(with.ok());
    CHECK(with.check.bit_identical);
    CHECK(with.stats.dump() == without.stats.dump());
  }
}
