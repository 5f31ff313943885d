// A link of the ring (paper 2.3): the TMS320C40 communication ports between P_i and P_(i+1), as
// two LinkDirection modules (up: P_i -> P_(i+1), down: P_(i+1) -> P_i). docs/machine.md.
//
// The protocol: the sending I/O processor calls b_transport on the direction's target socket; it
// returns once the message is in the port FIFOs, which hold one 12-word message (their 16 words,
// ray_message.hpp): while they still hold the previous message, because the receiver had no
// room for it, the call blocks (back-pressure reaches the sender). The message crosses at the
// port's rate, each direction one message at a time (with one port per neighbour both directions
// share it and the token changes hands), and is offered to the receiving I/O processor as an AT
// request (nb_transport_fw BEGIN_REQ, delay = its arrival after the latency): the receiver
// completes it at once when it has room and otherwise withholds the answer until it has
// (BEGIN_RESP on the backward path), the base protocol's one request in flight per socket being
// exactly the one message the FIFOs hold. The crossing's time is annotated, never waited for:
// the sender (its DMA channel does the transfer) goes on at its own time.
#pragma once

#include <array>
#include <cstdint>

#include <tlm_utils/simple_initiator_socket.h>
#include <tlm_utils/simple_target_socket.h>
#include <systemc>
#include <tlm>

#include "machine/machine_params.hpp"
#include "machine/ray_message.hpp"
#include "output/trace_events.hpp"

namespace div2a::machine {

// What one direction of a link did and holds (docs/statistics.md); counted at its sockets.
struct LinkDirectionStats {
  std::uint64_t messages = 0;                              // taken at the target socket (crossings begun)
  std::uint64_t delivered = 0;                             // completed at the initiator socket (taken by the receiver)
  std::uint64_t parked = 0;                                // waited in the port FIFOs for room at the receiver
  std::uint64_t stalls = 0;                                // a sender found the FIFOs holding such a message and waited
  std::uint64_t lost = 0;                                  // taken off the link by a fault (dropped, or held by a stopped link)
  std::uint64_t token_transfers = 0;                       // one port per neighbour: the token handed over to send
  sc_core::sc_time busy_time = sc_core::SC_ZERO_TIME;      // crossing (and token hand-overs)
  sc_core::sc_time queued_time = sc_core::SC_ZERO_TIME;    // summed: offered to crossing begun
  sc_core::sc_time busy_until = sc_core::SC_ZERO_TIME;     // the last crossing's end
  sc_core::sc_time arrives_until = sc_core::SC_ZERO_TIME;  // the last carried message's arrival
  int waiting = 0;                                         // senders waiting for the port FIFOs now
  bool holding = false;                                    // the FIFOs hold a message the receiver has not taken
};

// A port's state shared by whoever sends on it: when it is free and which end holds the token.
struct CommPort {
  sc_core::sc_time busy_until = sc_core::SC_ZERO_TIME;
  int token = 0;  // the direction that may send without a hand-over
};

// Injected faults of one direction (docs/faults.md); 0 / false: none.
struct LinkFaults {
  std::uint64_t drop = 0, duplicate = 0;  // the n-th message (from 1)
  bool stuck = false;
  sc_core::sc_time stuck_at = sc_core::SC_ZERO_TIME;  // from then on it carries nothing
};

class LinkDirection : public sc_core::sc_module {
 public:
  tlm_utils::simple_target_socket<LinkDirection> tSocket;     // from the sending I/O processor
  tlm_utils::simple_initiator_socket<LinkDirection> iSocket;  // to the receiving I/O processor

  // `processors`: the ring's, whose numbers are the addresses a ray message may be written to.
  LinkDirection(sc_core::sc_module_name name, const LinkParams& params, CommPort& port, int direction, int from, int to,
                int processors);
  const LinkDirectionStats& stats() const { return stats_; }
  // The next frame of a sequence (sequence.frames): the counters from zero, the port's state kept.
  void reset_statistics() {
    LinkDirectionStats s;
    s.busy_until = stats_.busy_until;
    s.arrives_until = stats_.arrives_until;
    s.waiting = stats_.waiting;
    s.holding = stats_.holding;
    stats_ = s;
  }
  int direction() const { return direction_; }
  int from() const { return from_; }
  int to() const { return to_; }
  bool stuck() const { return stuck_now_; }
  void set_faults(const LinkFaults& f) { faults_ = f; }
  void set_event_trace(TraceRecorder* t) { events_ = t; }
  // Closes the statistics at the frame's end: crossings reserved beyond it are not counted busy.
  void finish_at(const sc_core::sc_time& end);

 private:
  void b_transport(tlm::tlm_generic_payload& t, sc_core::sc_time& delay);
  tlm::tlm_sync_enum nb_transport_bw(tlm::tlm_generic_payload& t, tlm::tlm_phase& phase, sc_core::sc_time& delay);
  void offer();     // the FIFOs' message to the receiver
  void accepted();  // the receiver took it

  LinkParams params_;
  CommPort& port_;
  int direction_, from_, to_, processors_;
  sc_core::sc_time crossing_, token_, latency_;
  LinkDirectionStats stats_;
  LinkFaults faults_;
  bool stuck_now_ = false, copy_pending_ = false;
  RayWords fifo_{};                 // the port FIFOs' message
  std::uint64_t fifo_address_ = 0;  // and the address it was written to (its destination)
  sc_core::sc_time arrival_ = sc_core::SC_ZERO_TIME;
  // The link's own payloads, with a memory manager as the base protocol's nb_transport asks (IEEE
  // 1666-2011 clause 14; nothing to free: a payload is reused once its transaction has ended). Two,
  // taken in turn: a duplicated message (a fault) is offered while the first one's BEGIN_RESP returns.
  struct OwnPayloads : tlm::tlm_mm_interface {
    void free(tlm::tlm_generic_payload*) override {}
  } mm_;
  std::array<tlm::tlm_generic_payload, 2> out_;
  std::size_t next_out_ = 0;
  sc_core::sc_event fifo_free_;
  TraceRecorder* events_ = nullptr;
};

// Link i joins P_i and P_(i+1): up carries P_i -> P_(i+1), down the other way. With one port
// per neighbour both directions share one CommPort (half duplex), with two each has its own.
class RingLink : public sc_core::sc_module {
 public:
  RingLink(sc_core::sc_module_name name, const LinkParams& params, int index, int processors);
  LinkDirection& direction_module(int d) { return d == 0 ? up : down; }
  const LinkDirection& direction_module(int d) const { return d == 0 ? up : down; }
  const LinkDirectionStats& direction(int d) const { return direction_module(d).stats(); }
  int buffer_messages() const { return buffer_messages_; }

 private:
  std::array<CommPort, 2> ports_;
  int buffer_messages_;

 public:
  LinkDirection up, down;
};

}  // namespace div2a::machine
