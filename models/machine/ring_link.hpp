// A bidirectional point-to-point link between ring neighbours (paper 2.3): both directions carry
// messages at the same time. Each direction is busy while a message is on it; a message arrives
// when it has fully crossed (store and forward).
#pragma once

#include <array>
#include <cstdint>
#include <deque>
#include <functional>
#include <vector>

#include <systemc>

#include "machine/machine_params.hpp"
#include "output/trace_events.hpp"

namespace div2a::machine {

class RingLink {
 public:
  explicit RingLink(const LinkParams& p) : params_(p) {
    for (auto& d : dir_) d.credits = p.buffer_messages;
  }
  RingLink(const RingLink& o) : params_(o.params_), dir_(o.dir_) {}
  // Back-pressure: a message may start only when the receiving I/O processor has room for it.
  // The caller (an SC_THREAD) waits for a credit; the receiver returns it when it takes the
  // message out of its buffer.
  void acquire(int direction) {
    Direction& d = dir_[static_cast<std::size_t>(direction)];
    while (d.credits == 0) {
      ++d.stalls;
      ++d.waiting;
      sc_core::wait(d.credit_returned);
      --d.waiting;
    }
    --d.credits;
  }
  void release(int direction) {
    Direction& d = dir_[static_cast<std::size_t>(direction)];
    ++d.credits;
    d.credit_returned.notify(sc_core::SC_ZERO_TIME);
  }
  // A message of `bytes` offered at `now` in direction 0 (towards higher numbers) or 1: returns
  // when it has arrived at the far end.
  // `started` (optional) receives the time the message began to cross.
  sc_core::sc_time send(int direction, int bytes, const sc_core::sc_time& now, sc_core::sc_time* started = nullptr) {
    Direction& d = dir_[static_cast<std::size_t>(direction)];
    const sc_core::sc_time start = now > d.busy_until ? now : d.busy_until;
    if (started) *started = start;
    const sc_core::sc_time transfer(bytes / params_.bytes_per_second, sc_core::SC_SEC);
    d.busy_until = start + transfer;
    d.busy_time += transfer;
    d.queued_time += start - now;
    ++d.messages;
    return d.busy_until + sc_core::sc_time(params_.latency_ns, sc_core::SC_NS);
  }
  struct Direction {
    sc_core::sc_time busy_until = sc_core::SC_ZERO_TIME;
    sc_core::sc_time busy_time = sc_core::SC_ZERO_TIME;
    sc_core::sc_time queued_time = sc_core::SC_ZERO_TIME;
    std::uint64_t messages = 0;
    std::uint64_t stalls = 0;  // times a sender waited for buffer room
    int credits = 0;
    int waiting = 0;             // senders waiting for a credit now
    std::uint64_t lost = 0;      // messages a fault took off the link (dropped, or stuck on it)
    sc_core::sc_event credit_returned;
    Direction() = default;
    Direction(const Direction& o)
        : busy_until(o.busy_until), busy_time(o.busy_time), queued_time(o.queued_time), messages(o.messages),
          stalls(o.stalls), credits(o.credits), waiting(o.waiting), lost(o.lost) {}
    Direction& operator=(const Direction& o) {
      busy_until = o.busy_until;
      busy_time = o.busy_time;
      queued_time = o.queued_time;
      messages = o.messages;
      stalls = o.stalls;
      credits = o.credits;
      waiting = o.waiting;
      lost = o.lost;
      return *this;
    }
  };
  const Direction& direction(int d) const { return dir_[static_cast<std::size_t>(d)]; }
  Direction& direction(int d) { return dir_[static_cast<std::size_t>(d)]; }
  int buffer_messages() const { return params_.buffer_messages; }

 private:
  LinkParams params_;
  std::array<Direction, 2> dir_{};
};

// The central bus (paper 2.3): shared by the image processors, which post final values to the
// frame buffer unit. An arbiter process grants the bus to one waiting processor at a time, by
// the configured policy; a transfer takes ceil(bytes / width) bus clocks.
class CentralBus : public sc_core::sc_module {
 public:
  SC_HAS_PROCESS(CentralBus);
  using Deliver = std::function<void(const RayMessage&, const sc_core::sc_time&)>;
  CentralBus(sc_core::sc_module_name name, const BusParams& p, int masters, Deliver deliver)
      : sc_core::sc_module(name), params_(p), queues_(static_cast<std::size_t>(masters)), deliver_(std::move(deliver)),
        last_(masters - 1) {
    SC_THREAD(arbiter);
  }
  static sc_core::sc_time transfer_time(const BusParams& p, int bytes) {
    const int words = (bytes + p.width_bytes - 1) / p.width_bytes;
    return sc_core::sc_time(words / p.clock_mhz, sc_core::SC_US);
  }
  void request(int master, const RayMessage& m) {
    queues_[static_cast<std::size_t>(master)].push_back(Request{sc_core::sc_time_stamp(), seq_++, m});
    if (++waiting_ > max_waiting_) max_waiting_ = waiting_;
    requested_.notify(sc_core::SC_ZERO_TIME);
  }
  sc_core::sc_time busy_time() const { return busy_time_; }
  std::uint64_t transfers() const { return transfers_; }
  sc_core::sc_time waiting_time() const { return waiting_time_; }  // summed over transfers: request to grant
  std::uint64_t max_waiting() const { return max_waiting_; }        // requests waiting at once, at most
  void set_event_trace(TraceRecorder* t) { events_ = t; }

 private:
  struct Request {
    sc_core::sc_time when;
    std::uint64_t seq;
    RayMessage message;
  };
  int pick() const {
    const int n = static_cast<int>(queues_.size());
    int best = -1;
    for (int k = 0; k < n; ++k) {
      const int i = params_.arbitration == Arbitration::RoundRobin ? (last_ + 1 + k) % n : k;
      if (queues_[static_cast<std::size_t>(i)].empty()) continue;
      if (params_.arbitration != Arbitration::FirstComeFirstServed) return i;
      if (best < 0 || queues_[static_cast<std::size_t>(i)].front().seq < queues_[static_cast<std::size_t>(best)].front().seq)
        best = i;
    }
    return best;
  }
  void arbiter() {
    for (;;) {
      const int i = pick();
      if (i < 0) {
        sc_core::wait(requested_);
        continue;
      }
      const Request r = queues_[static_cast<std::size_t>(i)].front();
      queues_[static_cast<std::size_t>(i)].pop_front();
      last_ = i;
      --waiting_;
      const sc_core::sc_time t = transfer_time(params_, kFinalValueBytes);
      const sc_core::sc_time granted = sc_core::sc_time_stamp();
      waiting_time_ += granted - r.when;
      if (events_)
        events_->complete(events_->processors(), i, "final value", granted.to_seconds() * 1e9, t.to_seconds() * 1e9,
                          "pixel", r.message.pixel, "waited_ns",
                          static_cast<std::uint64_t>((granted - r.when).to_seconds() * 1e9 + 0.5));
      sc_core::wait(t);
      busy_time_ += t;
      ++transfers_;
      deliver_(r.message, sc_core::sc_time_stamp());
    }
  }
  BusParams params_;
  std::vector<std::deque<Request>> queues_;
  Deliver deliver_;
  int last_;
  std::uint64_t seq_ = 0;
  sc_core::sc_event requested_;
  sc_core::sc_time busy_time_ = sc_core::SC_ZERO_TIME;
  sc_core::sc_time waiting_time_ = sc_core::SC_ZERO_TIME;
  std::uint64_t transfers_ = 0, waiting_ = 0, max_waiting_ = 0;
  TraceRecorder* events_ = nullptr;
};

}  // namespace div2a::machine
