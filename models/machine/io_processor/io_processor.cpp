#include "machine/io_processor/io_processor.hpp"

#include <cstdlib>
#include <string>

#include "machine/ring.hpp"

namespace div2a::machine {

IOProcessor::IOProcessor(sc_core::sc_module_name name, int index, int processors, const LinkParams& link, const IoParams& io,
                         Checks& checks)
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
      checks_(checks),
      engine_(io.kind != IoKind::Free),
      route_time_(engine_ ? io.engine().cycle_ns * io.engine().route_cycles : 0.0, sc_core::SC_NS),
      word_time_(engine_ ? io.engine().cycle_ns * io.engine().word_cycles : 0.0, sc_core::SC_NS),
      peq_up_(this, &IOProcessor::arrived_up),
      peq_down_(this, &IOProcessor::arrived_down) {
  tSocketDsp.register_b_transport(this, &IOProcessor::from_dsp);
  tSocketUp.register_nb_transport_fw(this, &IOProcessor::from_up);
  tSocketDown.register_nb_transport_fw(this, &IOProcessor::from_down);
  SC_THREAD(run_up);
  SC_THREAD(run_down);
  if (engine_) {
    SC_THREAD(receive_up);
    SC_THREAD(receive_down);
    SC_THREAD(run_dsp);
  }
}

// The engine's work of `cost` from now or when it is done with what it does: the calling thread
// waits for it (simulated time, first come first served).
void IOProcessor::work(const sc_core::sc_time& cost, int words, bool decision) {
  const sc_core::sc_time now = sc_core::sc_time_stamp();
  engine_free_ = (engine_free_ > now ? engine_free_ : now) + cost;
  stats_.busy_time += cost;
  stats_.words_moved += static_cast<std::uint64_t>(words);
  if (decision) ++stats_.decisions;
  if (engine_free_ > now) sc_core::wait(engine_free_ - now);
}

void IOProcessor::finish_at(const sc_core::sc_time& end) {
  if (engine_free_ <= end) return;  // work is reserved from now on, so what runs past `end` is the tail
  const sc_core::sc_time beyond = engine_free_ - end;
  stats_.busy_time = stats_.busy_time > beyond ? stats_.busy_time - beyond : sc_core::SC_ZERO_TIME;
}

int IOProcessor::route(int destination) const {
  const int dir = ring_distance(index_, destination, p_) > 0 ? kUp : kDown;
  return misroute_ ? 1 - dir : dir;
}

// The ray tracing processor's message: onto the port of its way round (the call returns when the
// port's FIFOs have taken it; the ray tracing processor waits meanwhile).
void IOProcessor::from_dsp(tlm::tlm_generic_payload& t, sc_core::sc_time& delay) {
  tlm::tlm_response_status refused = check_ray_message(t, p_);
  if (refused == tlm::TLM_OK_RESPONSE && t.get_address() == static_cast<std::uint64_t>(index_))
    refused = tlm::TLM_ADDRESS_ERROR_RESPONSE;  // the DSP keeps a message for its own subcubes
  if (refused != tlm::TLM_OK_RESPONSE) {
    t.set_response_status(refused);
    return;
  }
  ++stats_.from_dsp;
  if (!engine_) {  // the DSP's payload goes on as it is, to the port of its way round
    dsp_forwarding_ = route(static_cast<int>(t.get_address()));
    out_socket(dsp_forwarding_)->b_transport(t, delay);
    dsp_forwarding_ = -1;
    return;
  }
  // With an engine the DSP leaves the message in the memory they share and goes on; it waits only
  // while that memory's places are all taken.
  if (delay != sc_core::SC_ZERO_TIME) {
    sc_core::wait(delay);
    delay = sc_core::SC_ZERO_TIME;
  }
  Incoming& q = from_dsp_;
  while (q.used >= capacity_) {
    dsp_blocked_ = true;
    sc_core::wait(from_dsp_freed_);
  }
  dsp_blocked_ = false;
  Slot& s = next_place(q);
  std::copy(words_of(t), words_of(t) + kRayMessageWords, s.words.begin());
  s.arrival = sc_core::sc_time_stamp();
  if (++q.used > static_cast<int>(stats_.from_dsp_peak)) stats_.from_dsp_peak = static_cast<std::uint64_t>(q.used);
  if (q.used == 1) q.arrived.notify(sc_core::SC_ZERO_TIME);
  t.set_response_status(tlm::TLM_OK_RESPONSE);
}

// The DSP's messages: a routing decision and the words' move to the port, then onto the link.
void IOProcessor::run_dsp() {
  Incoming& q = from_dsp_;
  for (;;) {
    while (q.used == 0) sc_core::wait(q.arrived);
    work(route_time_ + word_time_ * kRayMessageWords, kRayMessageWords, true);
    const Slot& s = q.ring[q.head];
    const int to = flag::destination(s.words.data());  // the address it was written to (checked equal)
    const int dir = route(to);
    q.out_words = s.words;
    write_payload(q.out, static_cast<std::uint64_t>(to), q.out_words.data(), kRayMessageBytes);
    sc_core::sc_time delay = sc_core::SC_ZERO_TIME;
    q.forwarding = dir;
    if (dsp_blocked_) dsp_forwarding_ = dir;
    out_socket(dir)->b_transport(q.out, delay);
    require_ok(q.out, "div2a/io_processor", "a ray message from the DSP, onto the ring,");
    q.forwarding = -1;
    dsp_forwarding_ = -1;
    pop_head(q);
    from_dsp_freed_.notify(sc_core::SC_ZERO_TIME);
  }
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

// The place after the last one taken, the ring grown (up to its capacity, keeping the order from
// head) when every place it has is taken; the caller fills it and counts it in `used`.
IOProcessor::Slot& IOProcessor::next_place(Incoming& q) {
  if (q.ring.size() < static_cast<std::size_t>(capacity_) && static_cast<std::size_t>(q.used) == q.ring.size()) {
    std::vector<Slot> grown(std::min<std::size_t>(static_cast<std::size_t>(capacity_), q.ring.size() * 2 + 4));
    for (int k = 0; k < q.used; ++k)
      grown[static_cast<std::size_t>(k)] = q.ring[(q.head + static_cast<std::size_t>(k)) % q.ring.size()];
    q.ring.swap(grown);
    q.head = 0;
  }
  return q.ring[(q.head + static_cast<std::size_t>(q.used)) % q.ring.size()];
}

void IOProcessor::pop_head(Incoming& q) {
  q.head = (q.head + 1) % q.ring.size();
  --q.used;
}

bool IOProcessor::take(int d, const std::uint32_t* words, const sc_core::sc_time& arrival) {
  Incoming& in = in_[static_cast<std::size_t>(d)];
  Slot& s = next_place(in);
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
  if (!accept_ray_message(t, p_)) return tlm::TLM_COMPLETED;  // refused at once: the link reports it
  ++stats_.received[static_cast<std::size_t>(d)];
  if (engine_) {  // taken when it has arrived: the payload event queue calls arrived() then
    t.set_response_status(tlm::TLM_OK_RESPONSE);
    t.acquire();  // kept until its BEGIN_RESP (IEEE 1666-2011 clause 14: a target that keeps a transaction holds it)
    (d == 0 ? peq_up_ : peq_down_).notify(t, phase, delay);
    phase = tlm::END_REQ;  // the words are across at the arrival; BEGIN_RESP frees the FIFOs
    return tlm::TLM_UPDATED;
  }
  Incoming& in = in_[static_cast<std::size_t>(d)];
  const sc_core::sc_time arrival = sc_core::sc_time_stamp() + delay;
  t.set_response_status(tlm::TLM_OK_RESPONSE);
  if (in.used < capacity_) {
    take(d, words_of(t), arrival);
    if (places_ == 0) {  // no place in memory: worked on in the port FIFOs, which it holds till then
      in.held = &t;
      t.acquire();  // until its BEGIN_RESP
      return tlm::TLM_ACCEPTED;
    }
    phase = tlm::END_RESP;
    return tlm::TLM_COMPLETED;
  }
  in.parked = &t;  // no place: it waits in the port FIFOs, END_REQ withheld
  in.parked_arrival = arrival;
  t.acquire();  // until its BEGIN_RESP
  return tlm::TLM_ACCEPTED;
}

// A message that has arrived (at its arrival time): the receiving process moves it.
void IOProcessor::arrived(int d, tlm::tlm_generic_payload& t) {
  pending_[static_cast<std::size_t>(d)].push_back(&t);
  pending_event_[static_cast<std::size_t>(d)].notify(sc_core::SC_ZERO_TIME);
}

// An incoming direction's arrivals in order: each waits for a place, is moved into it (the port
// FIFOs are free then) and becomes the routing process's. With no places, it is worked on in the
// FIFOs, which it holds till its forward has been taken.
void IOProcessor::receive(int d) {
  Incoming& in = in_[static_cast<std::size_t>(d)];
  std::deque<tlm::tlm_generic_payload*>& pending = pending_[static_cast<std::size_t>(d)];
  for (;;) {
    while (pending.empty()) sc_core::wait(pending_event_[static_cast<std::size_t>(d)]);
    tlm::tlm_generic_payload& t = *pending.front();
    if (in.used >= capacity_) {
      in.parked = &t;  // (for the watchdog: a request waiting for a place)
      ++stats_.waits_for_place[static_cast<std::size_t>(d)];
      while (in.used >= capacity_) sc_core::wait(place_freed_[static_cast<std::size_t>(d)]);
      in.parked = nullptr;
    }
    if (places_ > 0) work(word_time_ * kRayMessageWords, kRayMessageWords, false);
    pending.pop_front();
    if (!take(d, words_of(t), sc_core::sc_time_stamp())) return;
    if (places_ == 0) {
      in.held = &t;
      continue;
    }
    tlm::tlm_phase phase = tlm::BEGIN_RESP;
    sc_core::sc_time delay = sc_core::SC_ZERO_TIME;
    (d == 0 ? tSocketUp : tSocketDown)->nb_transport_bw(t, phase, delay);
    t.release();
  }
}

// The head message has left its place: a link's waiting request takes it.
void IOProcessor::release(int d) {
  Incoming& in = in_[static_cast<std::size_t>(d)];
  pop_head(in);
  auto respond = [&](tlm::tlm_generic_payload& t) {  // the port FIFOs are free again
    tlm::tlm_phase phase = tlm::BEGIN_RESP;
    sc_core::sc_time delay = sc_core::SC_ZERO_TIME;
    (d == 0 ? tSocketUp : tSocketDown)->nb_transport_bw(t, phase, delay);
    t.release();
  };
  if (in.held) {
    tlm::tlm_generic_payload& t = *in.held;
    in.held = nullptr;
    respond(t);
  }
  if (engine_) {
    place_freed_[static_cast<std::size_t>(d)].notify(sc_core::SC_ZERO_TIME);
    return;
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
    const sc_core::sc_time now = sc_core::sc_time_stamp();
    if (in.ring[in.head].arrival > now) {  // arrivals are in order: the head is the next due
      sc_core::wait(in.ring[in.head].arrival - now);
      continue;
    }
    if (engine_) work(route_time_ + word_time_ * kRayMessageWords, kRayMessageWords, true);
    const Slot& s = in.ring[in.head];  // (a place taken meanwhile may grow the ring: s is not kept across a wait)
    if (flag::destination(s.words.data()) == index_) {  // for this processor: into its DSP's memory
      if (!check_hops(s.words.data(), true)) return;
      ++stats_.delivered;
      in.out_words = s.words;
      write_payload(deliver_, static_cast<std::uint64_t>(index_), in.out_words.data(), kRayMessageBytes);
      sc_core::sc_time delay = sc_core::SC_ZERO_TIME;
      iSocketDsp->b_transport(deliver_, delay);
      require_ok(deliver_, "div2a/io_processor", "a ray message delivered to the DSP");
    } else {  // further the same way, once the next port's FIFOs take it
      ++stats_.forwarded;
      const int to = flag::destination(s.words.data());  // the address it came with (checked equal)
      in.forwarding = route(to);
      in.out_words = s.words;
      write_payload(in.out, static_cast<std::uint64_t>(to), in.out_words.data(), kRayMessageBytes);
      sc_core::sc_time delay = sc_core::SC_ZERO_TIME;
      out_socket(in.forwarding)->b_transport(in.out, delay);
      require_ok(in.out, "div2a/io_processor", "a ray message forwarded");
      in.forwarding = -1;
    }
    release(d);
  }
}

}  // namespace div2a::machine
