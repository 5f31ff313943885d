// A bidirectional point-to-point link between ring neighbours (paper 2.3): both directions carry
// messages at the same time. Each direction is busy while a message is on it; a message arrives
// when it has fully crossed (store and forward).
#pragma once

#include <array>
#include <cstdint>

#include <systemc>

#include "machine/machine_params.hpp"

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
      sc_core::wait(d.credit_returned);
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
  sc_core::sc_time send(int direction, int bytes, const sc_core::sc_time& now) {
    Direction& d = dir_[static_cast<std::size_t>(direction)];
    const sc_core::sc_time start = now > d.busy_until ? now : d.busy_until;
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
    sc_core::sc_event credit_returned;
    Direction() = default;
    Direction(const Direction& o)
        : busy_until(o.busy_until), busy_time(o.busy_time), queued_time(o.queued_time), messages(o.messages),
          stalls(o.stalls), credits(o.credits) {}
    Direction& operator=(const Direction& o) {
      busy_until = o.busy_until;
      busy_time = o.busy_time;
      queued_time = o.queued_time;
      messages = o.messages;
      stalls = o.stalls;
      credits = o.credits;
      return *this;
    }
  };
  const Direction& direction(int d) const { return dir_[static_cast<std::size_t>(d)]; }

 private:
  LinkParams params_;
  std::array<Direction, 2> dir_{};
};

// The central bus (paper 2.3): shared, first come first served.
class CentralBus {
 public:
  explicit CentralBus(const BusParams& p) : params_(p) {}
  sc_core::sc_time transfer(int bytes, const sc_core::sc_time& now) {
    const sc_core::sc_time start = now > busy_until_ ? now : busy_until_;
    const int words = (bytes + params_.width_bytes - 1) / params_.width_bytes;
    const sc_core::sc_time t(words / params_.clock_mhz, sc_core::SC_US);
    busy_until_ = start + t;
    busy_time_ += t;
    ++transfers_;
    return busy_until_;
  }
  sc_core::sc_time busy_time() const { return busy_time_; }
  std::uint64_t transfers() const { return transfers_; }

 private:
  BusParams params_;
  sc_core::sc_time busy_until_ = sc_core::SC_ZERO_TIME, busy_time_ = sc_core::SC_ZERO_TIME;
  std::uint64_t transfers_ = 0;
};

}  // namespace div2a::machine
