#include "machine/ring_link/ring_link.hpp"

namespace div2a::machine {

LinkDirection::LinkDirection(sc_core::sc_module_name name, const LinkParams& params, CommPort& port, int direction, int from,
                             int to, int processors)
    : sc_core::sc_module(name),
      tSocket("tSocket"),
      iSocket("iSocket"),
      params_(params),
      port_(port),
      direction_(direction),
      from_(from),
      to_(to),
      processors_(processors),
      crossing_(kRayMessageBytes / params.bytes_per_second, sc_core::SC_SEC),
      token_(params.token_transfer_ns, sc_core::SC_NS),
      latency_(params.latency_ns, sc_core::SC_NS) {
  tSocket.register_b_transport(this, &LinkDirection::b_transport);
  iSocket.register_nb_transport_bw(this, &LinkDirection::nb_transport_bw);
  for (tlm::tlm_generic_payload& t : out_) t.set_mm(&mm_);
}

void LinkDirection::b_transport(tlm::tlm_generic_payload& t, sc_core::sc_time& delay) {
  tlm::tlm_response_status refused = check_ray_message(t, processors_);
  if (refused == tlm::TLM_OK_RESPONSE && t.get_address() == static_cast<std::uint64_t>(from_))
    refused = tlm::TLM_ADDRESS_ERROR_RESPONSE;  // a processor never sends a message to itself
  if (refused != tlm::TLM_OK_RESPONSE) {        // taken nowhere, counted nowhere: the sender reports it
    t.set_response_status(refused);
    return;
  }
  if (stats_.holding) {                    // the FIFOs still hold the last message: the sender waits for them
    if (delay != sc_core::SC_ZERO_TIME) {  // first catch up with the sender's own time
      sc_core::wait(delay);
      delay = sc_core::SC_ZERO_TIME;
    }
    ++stats_.stalls;
    ++stats_.waiting;
    while (stats_.holding) sc_core::wait(fifo_free_);
    --stats_.waiting;
  }
  const sc_core::sc_time now = sc_core::sc_time_stamp() + delay;
  ++stats_.messages;
  t.set_response_status(tlm::TLM_OK_RESPONSE);
  if (faults_.stuck && now >= faults_.stuck_at) {  // a stopped link: the message stays in its FIFOs
    stuck_now_ = true;
    stats_.holding = true;
    ++stats_.lost;
    return;
  }
  sc_core::sc_time start = now > port_.busy_until ? now : port_.busy_until;
  if (port_.token != direction_) {  // one port per neighbour: the other end holds the token
    start += token_;
    stats_.busy_time += token_;
    port_.token = direction_;
    ++stats_.token_transfers;
  }
  stats_.queued_time += start - now;
  stats_.busy_until = port_.busy_until = start + crossing_;
  stats_.busy_time += crossing_;
  arrival_ = stats_.busy_until + latency_;
  if (arrival_ > stats_.arrives_until) stats_.arrives_until = arrival_;
  const std::uint32_t* in = words_of(t);
  if (events_)
    events_->complete(from_, direction_ == 0 ? TraceRecorder::kLinkUp : TraceRecorder::kLinkDown, "ray message",
                      start.to_seconds() * 1e9, crossing_.to_seconds() * 1e9, "pixel", flag::pixel(in), "destination",
                      static_cast<std::uint64_t>(flag::destination(in)));
  if (faults_.drop == stats_.messages) {  // a dropped message: it crossed and went nowhere
    ++stats_.lost;
    return;
  }
  std::copy(in, in + kRayMessageWords, fifo_.begin());
  fifo_address_ = t.get_address();
  copy_pending_ = faults_.duplicate == stats_.messages;
  stats_.holding = true;
  offer();
}

void LinkDirection::offer() {
  tlm::tlm_generic_payload& out = out_[next_out_];
  next_out_ ^= 1;
  write_payload(out, fifo_address_, fifo_.data(), kRayMessageBytes);
  out.acquire();  // released when its transaction ends
  tlm::tlm_phase phase = tlm::BEGIN_REQ;
  const sc_core::sc_time now = sc_core::sc_time_stamp();
  sc_core::sc_time delay = arrival_ > now ? arrival_ - now : sc_core::SC_ZERO_TIME;
  const tlm::tlm_sync_enum r = iSocket->nb_transport_fw(out, phase, delay);
  if (r == tlm::TLM_COMPLETED) {
    require_ok(out, "div2a/ring_link", "a ray message offered to the receiving I/O processor");
    out.release();
    accepted();
  } else if (r == tlm::TLM_UPDATED && phase == tlm::END_REQ)
    ;  // taken when it arrives (an I/O processor with an engine): its BEGIN_RESP frees the FIFOs
  else
    ++stats_.parked;  // TLM_ACCEPTED: END_REQ withheld until the receiver has room
}

void LinkDirection::accepted() {
  ++stats_.delivered;
  if (copy_pending_) {  // the fault: the same words offered a second time, as a message of its own
    copy_pending_ = false;
    offer();
    return;
  }
  stats_.holding = false;
  fifo_free_.notify(sc_core::SC_ZERO_TIME);
}

tlm::tlm_sync_enum LinkDirection::nb_transport_bw(tlm::tlm_generic_payload& t, tlm::tlm_phase& phase, sc_core::sc_time&) {
  if (phase == tlm::BEGIN_RESP) {  // the receiver took the message out of the FIFOs
    require_ok(t, "div2a/ring_link", "a ray message offered to the receiving I/O processor");
    phase = tlm::END_RESP;
    t.release();
    accepted();
    return tlm::TLM_COMPLETED;
  }
  return tlm::TLM_ACCEPTED;  // END_REQ: the response follows
}

void LinkDirection::finish_at(const sc_core::sc_time& end) {
  // Crossings are reserved back to back from the first that runs past `end`: what lies beyond is
  // busy_until - end (with one port per neighbour, at most that: the other direction's crossings
  // may lie between).
  if (stats_.busy_until > end) {
    const sc_core::sc_time beyond = stats_.busy_until - end;
    stats_.busy_time = stats_.busy_time > beyond ? stats_.busy_time - beyond : sc_core::SC_ZERO_TIME;
    stats_.busy_until = end;
  }
}

RingLink::RingLink(sc_core::sc_module_name name, const LinkParams& params, int index, int processors)
    : sc_core::sc_module(name),
      buffer_messages_(params.buffer_messages),
      up("up", params, ports_[0], 0, index, (index + 1) % processors, processors),
      down("down", params, params.ports_per_neighbour == 1 ? ports_[0] : ports_[1], 1, (index + 1) % processors, index,
           processors) {
  ports_[1].token = 1;  // two ports: each is only ever used one way, its sender holds the token
}

}  // namespace div2a::machine
