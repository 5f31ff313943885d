// Test support for the machine's units on their own (models/machine/): stand-ins that sit on the
// other end of a unit's sockets, so that a test drives a link, an I/O processor ring or the
// central bus through its sockets only, as the machine does.
#pragma once

#include <cstdint>
#include <functional>
#include <memory>
#include <string>
#include <vector>

#include <tlm_utils/simple_initiator_socket.h>
#include <tlm_utils/simple_target_socket.h>
#include <systemc>
#include <tlm>

#include "machine/checks.hpp"
#include "machine/io_processor/io_processor.hpp"
#include "machine/ray_message.hpp"
#include "machine/ring_link/ring_link.hpp"

namespace mtest {

using namespace div2a;
using namespace div2a::machine;

struct Arrival {
  RayMessage message;
  sc_core::sc_time when;
};

// The receiving end of a link direction (its iSocket's target): takes each request at once, or,
// while `full`, withholds the answer until release() (as an I/O processor without room does).
struct LinkReceiver : sc_core::sc_module {
  tlm_utils::simple_target_socket<LinkReceiver> tSocket;
  std::vector<Arrival> got;
  bool full = false;
  tlm::tlm_generic_payload* waiting = nullptr;
  sc_core::sc_time waiting_arrival;
  explicit LinkReceiver(sc_core::sc_module_name n) : sc_core::sc_module(n), tSocket("tSocket") {
    tSocket.register_nb_transport_fw(this, &LinkReceiver::fw);
  }
  tlm::tlm_sync_enum fw(tlm::tlm_generic_payload& t, tlm::tlm_phase& phase, sc_core::sc_time& delay) {
    if (full) {
      waiting = &t;
      waiting_arrival = sc_core::sc_time_stamp() + delay;
      return tlm::TLM_ACCEPTED;
    }
    got.push_back(Arrival{decode(words_of(t)), sc_core::sc_time_stamp() + delay});
    t.set_response_status(tlm::TLM_OK_RESPONSE);
    phase = tlm::END_RESP;
    return tlm::TLM_COMPLETED;
  }
  void release() {  // room again: the waiting message is taken now (or when it arrives)
    full = false;
    if (!waiting) return;
    tlm::tlm_generic_payload& t = *waiting;
    waiting = nullptr;
    const sc_core::sc_time now = sc_core::sc_time_stamp();
    got.push_back(Arrival{decode(words_of(t)), waiting_arrival > now ? waiting_arrival : now});
    t.set_response_status(tlm::TLM_OK_RESPONSE);
    tlm::tlm_phase phase = tlm::BEGIN_RESP;
    sc_core::sc_time d = sc_core::SC_ZERO_TIME;
    tSocket->nb_transport_bw(t, phase, d);
  }
};

// A sender on a link direction's tSocket: run(f) runs f as its process; send() is one message.
struct LinkSender : sc_core::sc_module {
  SC_HAS_PROCESS(LinkSender);
  tlm_utils::simple_initiator_socket<LinkSender> iSocket;
  std::function<void(LinkSender&)> body;
  tlm::tlm_generic_payload t;
  RayWords w{};
  LinkSender(sc_core::sc_module_name n, std::function<void(LinkSender&)> f)
      : sc_core::sc_module(n), iSocket("iSocket"), body(std::move(f)) {
    SC_THREAD(run);
  }
  void run() { body(*this); }
  // Returns the simulated time at which the call returned.
  sc_core::sc_time send(std::uint32_t pixel, int destination = 1) {
    RayMessage m;
    m.pixel = pixel;
    m.destination = destination;
    encode(m, w.data());
    write_payload(t, static_cast<std::uint64_t>(destination), w.data(), kRayMessageBytes);
    sc_core::sc_time d = sc_core::SC_ZERO_TIME;
    iSocket->b_transport(t, d);
    require_ok(t, "link sender", "a ray message");
    return sc_core::sc_time_stamp();
  }
};

// The DSP side of an I/O processor: sends through its iSocket, records what is delivered to it.
struct StubDsp : sc_core::sc_module {
  SC_HAS_PROCESS(StubDsp);
  tlm_utils::simple_initiator_socket<StubDsp> iSocket;
  tlm_utils::simple_target_socket<StubDsp> tSocket;
  std::vector<Arrival> got;
  std::vector<RayMessage> to_send;
  tlm::tlm_generic_payload t;
  RayWords w{};
  explicit StubDsp(sc_core::sc_module_name n) : sc_core::sc_module(n), iSocket("iSocket"), tSocket("tSocket") {
    tSocket.register_b_transport(this, &StubDsp::deliver);
    SC_THREAD(run);
  }
  void deliver(tlm::tlm_generic_payload& p, sc_core::sc_time& d) {
    got.push_back(Arrival{decode(words_of(p)), sc_core::sc_time_stamp() + d});
    p.set_response_status(tlm::TLM_OK_RESPONSE);
  }
  void run() {
    for (const RayMessage& m : to_send) {
      encode(m, w.data());
      write_payload(t, static_cast<std::uint64_t>(m.destination), w.data(), kRayMessageBytes);
      sc_core::sc_time d = sc_core::SC_ZERO_TIME;
      iSocket->b_transport(t, d);
      require_ok(t, "stand-in DSP", "a ray message");
    }
  }
};

// p I/O processors and p links in a ring, each I/O processor with a stand-in DSP: the ring of
// the machine without its ray tracing and voxel processors.
struct Ring {
  Checks checks;
  std::vector<std::unique_ptr<IOProcessor>> io;
  std::vector<std::unique_ptr<RingLink>> links;
  std::vector<std::unique_ptr<StubDsp>> dsp;
  Ring(int p, const LinkParams& lp, const IoParams& iop = IoParams{}) {
    for (int i = 0; i < p; ++i) {
      io.push_back(std::make_unique<IOProcessor>(("io" + std::to_string(i)).c_str(), i, p, lp, iop, checks));
      dsp.push_back(std::make_unique<StubDsp>(("dsp" + std::to_string(i)).c_str()));
      links.push_back(std::make_unique<RingLink>(("link" + std::to_string(i)).c_str(), lp, i, p));
    }
    for (int i = 0; i < p; ++i) {
      IOProcessor &here = *io[static_cast<std::size_t>(i)], &right = *io[static_cast<std::size_t>((i + 1) % p)];
      RingLink& l = *links[static_cast<std::size_t>(i)];
      dsp[static_cast<std::size_t>(i)]->iSocket.bind(here.tSocketDsp);
      here.iSocketDsp.bind(dsp[static_cast<std::size_t>(i)]->tSocket);
      here.iSocketUp.bind(l.up.tSocket);
      l.up.iSocket.bind(right.tSocketUp);
      right.iSocketDown.bind(l.down.tSocket);
      l.down.iSocket.bind(here.tSocketDown);
    }
  }
};

}  // namespace mtest
