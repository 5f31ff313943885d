// What a target of the machine accepts, checked before it acts on a transaction, and what an
// initiator does with the answer (docs/machine.md, "Sockets and their checks").
//
// IEEE 1666-2011 14.17: a target that cannot execute a transaction sets the response status that
// names why (an address outside its range, a command it does not support, a length or streaming
// width it cannot take, byte enables it cannot honour) and does nothing else; an initiator must
// look at the response. Every transaction of the machine is a whole message written at once, so
// a target names exactly one command, one length and one address range.
#pragma once

#include <cstdint>
#include <string>

#include <systemc>
#include <tlm>

namespace div2a::machine {

struct Accepts {
  tlm::tlm_command command = tlm::TLM_WRITE_COMMAND;
  unsigned bytes = 0;                                // data length and streaming width
  std::uint64_t first_address = 0, end_address = 0;  // [first, end)
};

// The response a target gives a transaction it cannot take, or TLM_OK_RESPONSE when it can.
inline tlm::tlm_response_status check(const tlm::tlm_generic_payload& t, const Accepts& a) {
  if (t.get_address() < a.first_address || t.get_address() >= a.end_address) return tlm::TLM_ADDRESS_ERROR_RESPONSE;
  if (t.get_command() != a.command) return tlm::TLM_COMMAND_ERROR_RESPONSE;
  if (!t.get_data_ptr() || t.get_data_length() != a.bytes || t.get_streaming_width() != a.bytes)
    return tlm::TLM_BURST_ERROR_RESPONSE;
  if (t.get_byte_enable_ptr()) return tlm::TLM_BYTE_ENABLE_ERROR_RESPONSE;
  return tlm::TLM_OK_RESPONSE;
}

// Sets the error response and returns false when the target cannot take `t`.
inline bool accept(tlm::tlm_generic_payload& t, const Accepts& a) {
  const tlm::tlm_response_status s = check(t, a);
  if (s == tlm::TLM_OK_RESPONSE) return true;
  t.set_response_status(s);
  return false;
}

// An initiator's look at the answer: a transaction of the machine refused is a fault of the
// model (every unit sends only what its receiver takes), reported with what was refused and why;
// the simulation stops (SC_REPORT_ERROR), so nothing is lost without a word.
inline void require_ok(const tlm::tlm_generic_payload& t, const char* unit, const char* what) {
  if (t.is_response_ok()) return;
  SC_REPORT_ERROR(
      unit,
      (std::string(what) + " refused at address " + std::to_string(t.get_address()) + ": " + t.get_response_string()).c_str());
}

}  // namespace div2a::machine
