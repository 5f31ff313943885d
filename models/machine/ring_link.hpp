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
  explicit RingLink(const LinkParams& p) : params_(p) {}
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
