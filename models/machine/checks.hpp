// What the machine's checks found (docs/faults.md): each finding is one line; a check that must
// stop the frame (the routing check, the watchdog) stops the simulation when it reports.
#pragma once

#include <string>
#include <vector>

#include <systemc>

namespace div2a::machine {

struct Checks {
  std::vector<std::string> diagnoses;
  bool stopped = false;
  // A check that stops a moving frame (the routing check) rather than one nothing moves in (the
  // watchdog): the rays still on their way then are not lost, and conservation does not name them.
  bool stopped_in_flight = false;
  void note(std::string line) { diagnoses.push_back(std::move(line)); }
  void stop(std::string line, bool in_flight = false) {
    note(std::move(line));
    if (!stopped) sc_core::sc_stop();
    stopped = true;
    stopped_in_flight = stopped_in_flight || in_flight;
  }
};

}  // namespace div2a::machine
