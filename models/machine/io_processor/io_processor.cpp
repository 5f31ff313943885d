#include "machine/io_processor/io_processor.hpp"

#include <cstdlib>
#include <string>

#include "machine/ring.hpp"

namespace div2a::machine {

IOProcessor::IOProcessor(sc_core::sc_module_name name, int index, int processors, const LinkParams& link, Checks& checks)
    : sc_core::sc_module(name),
      tSocketDsp("tSocketDsp"),
      iSocketDsp("iSocketDsp"),
      iSocketUp("iSocketUp"),
      iSocketDown("iSocketDown"),
      tSocketUp("tSocketUp"),
      tSocketDown("tSocketDown"),
      index_(index),
      p_(processors),
      places_(link.buffer_messages),
      capacity_(link.buffer_messages > 0 ? link.buffer_messages : 1),
      checks_(checks) {
  tSocketDsp.register_b_transport(this, &IOProcessor::from_dsp);
  tSocketUp.register_nb_transport_fw(this, &IOProcessor::from_up);
  tSocketDown.register_nb_transport_fw(this, &IOProcessor::from_down);
  SC_THREAD(run_up);
  SC_THREAD(run_down);
}

int IOProcessor::route(int destination) const {
  const int dir = ring_distance(index_, destination, p_) > 0 ? kUp : kDown;
  return misroute_ ? 1 - dir : dir;
}

// The ray tracing processor's message: onto the port of its way round (the call returns when the
// port's FIFOs have taken it; the ray tracing processor waits meanwhile).
void IOProcessor::from_dsp(tlm::tlm_generic_payload& t, sc_core::sc_time& delay) {
  ++stats_.from_dsp;
  dsp_forwarding_ = route(flag::destination(words_of(t)));
  out_socket(dsp_forwarding_)->b_transport(t, delay);
  dsp_forwarding_ = -1;
}

bool IOProcessor::check_hops(const std::uint32_t* w, bool delivered) {
  const int hops = flag::hops(w), from = flag::origin(w), to = flag::destination(w);
  const int limit = std::abs(ring_distance(from, to, p_));
  if (hops <= limit && (!delivered || hops == limit)) return true;
  checks_.stop("routing: the ray message for pixel " + std::to_string(flag::pixel(w)) + " from P" + std::to_string(from) +
                   " to P" + std::to_string(to) + " has crossed " + std::to_string(hops) + " links at P" +
                   std::to_string(index_) + ", |ddist| is " + std::to_string(limit) +
                   (delivered ? "" : ": it was sent the wrong way round"),
               true);
  return false;
}

bool IOProcessor::take(int d, const std::uint32_t* words, const sc_core::sc_time& arrival) {
  Incoming& in = in_[static_cast<std::size_t>(d)];
  if (in.ring.size() < static_cast<std::size_t>(capacity_) && static_cast<std::size_t>(in.used) == in.ring.size()) {
    // Grow the ring (up to its capacity), keeping the order from head.
    std::vector<Slot> grown(std::min<std::size_t>(static_cast<std::size_t>(capacity_), in.ring.size() * 2 + 4));
    for (int k = 0; k < in.used; ++k)
      grown[static_cast<std::size_t>(k)] = in.ring[(in.head + static_cast<std::size_t>(k)) % in.ring.size()];
    in.ring.swap(grown);
    in.head = 0;
  }
  Slot& s = in.ring[(in.head + static_cast<std::size_t>(in.used)) % in.ring.size()];
  std::copy(words, words + kRayMessageWords, s.words.begin());
  flag::add_hop(s.words.data());  // it crossed a link to come here
  s.arrival = arrival;
  if (++in.used > static_cast<int>(stats_.buffer_peak[static_cast<std::size_t>(d)]))
    stats_.buffer_peak[static_cast<std::size_t>(d)] = static_cast<std::uint64_t>(in.used);
  if (!check_hops(s.words.data(), false)) return false;
  if (in.used == 1) in.arrived.notify(arrival - sc_core::sc_time_stamp());
  return true;
}

tlm::tlm_sync_enum IOProcessor::arrive(int d, tlm::tlm_generic_payload& t, tlm::tlm_phase& phase, sc_core::sc_time& delay) {
  if (phase != tlm::BEGIN_REQ) return tlm::TLM_ACCEPTED;
  ++stats_.received[static_cast<std::size_t>(d)];
  Incoming& in = in_[static_cast<std::size_t>(d)];
  const sc_core::sc_time arrival = sc_core::sc_time_stamp() + delay;
  t.set_response_status(tlm::TLM_OK_RESPONSE);
  if (in.used < capacity_) {
    take(d, words_of(t), arrival);
    if (places_ == 0) {  // no place in memory: worked on in the port FIFOs, which it holds till then
      in.held = &t;
      return tlm::TLM_ACCEPTED;
    }
    phase = tlm::END_RESP;
    return tlm::TLM_COMPLETED;
  }
  in.parked = &t;  // no place: it waits in the port FIFOs, END_REQ withheld
  in.parked_arrival = arrival;
  return tlm::TLM_ACCEPTED;
}

// The head message has left its place: a link's waiting request takes it.
void IOProcessor::release(int d) {
  Incoming& in = in_[static_cast<std::size_t>(d)];
  in.head = (in.head + 1) % in.ring.size();
  --in.used;
  auto respond = [&](tlm::tlm_generic_payload& t) {  // the port FIFOs are free again
    tlm::tlm_phase phase = tlm::BEGIN_RESP;
    sc_core::sc_time delay = sc_core::SC_ZERO_TIME;
    (d == 0 ? tSocketUp : tSocketDown)->nb_transport_bw(t, phase, delay);
  };
  if (in.held) {
    tlm::tlm_generic_payload& t = *in.held;
    in.held = nullptr;
    respond(t);
  }
  if (!in.parked) return;
  tlm::tlm_generic_payload& t = *in.parked;
  in.parked = nullptr;
  const sc_core::sc_time now = sc_core::sc_time_stamp();
  if (!take(d, words_of(t), in.parked_arrival > now ? in.parked_arrival : now)) return;
  if (places_ == 0)
    in.held = &t;
  else
    respond(t);
}

void IOProcessor::run(int d) {
  Incoming& in = in_[static_cast<std::size_t>(d)];
  for (;;) {
    while (in.used == 0) sc_core::wait(in.arrived);
    const Slot& s = in.ring[in.head];  // (a place taken meanwhile may grow the ring: s is not kept across a wait)
    const sc_core::sc_time now = sc_core::sc_time_stamp();
    if (s.arrival > now) {  // arrivals are in order: the head is the next due
      sc_core::wait(s.arrival - now);
      continue;
    }
    if (flag::destination(s.words.data()) == index_) {  // for this processor: into its DSP's memory
      if (!check_hops(s.words.data(), true)) return;
      ++stats_.delivered;
      in.out_words = s.words;
      write_payload(deliver_, 0, in.out_words.data(), kRayMessageBytes);
      sc_core::sc_time delay = sc_core::SC_ZERO_TIME;
      iSocketDsp->b_transport(deliver_, delay);
    } else {  // further the same way, once the next port's FIFOs take it
      ++stats_.forwarded;
      in.forwarding = route(flag::destination(s.words.data()));
      in.out_words = s.words;
      write_payload(in.out, 0, in.out_words.data(), kRayMessageBytes);
      sc_core::sc_time delay = sc_core::SC_ZERO_TIME;
      out_socket(in.forwarding)->b_transport(in.out, delay);
      in.forwarding = -1;
    }
    release(d);
  }
}

}  // namespace div2a::machine
