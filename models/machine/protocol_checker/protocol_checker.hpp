// A base-protocol checker of our own: a module put between an initiator socket and the target
// socket it is bound to (checks.protocol, and in the tests), passing every call through and
// holding each to the rules of IEEE 1666-2011 for the generic payload (clause 14) and the base
// protocol (clause 15, with the blocking and non-blocking transport interfaces of clause 11).
// A broken rule stops the simulation with one line naming the binding, the rule and the clause
// (docs/machine.md, "The base-protocol checker"). It keeps no copy of any data: only the
// attributes of each transaction in flight, to see that nobody changes them.
#pragma once

#include <cstdint>
#include <string>
#include <unordered_map>
#include <vector>

#include <tlm_utils/simple_initiator_socket.h>
#include <tlm_utils/simple_target_socket.h>
#include <systemc>
#include <tlm>

namespace div2a::machine {

class ProtocolChecker : public sc_core::sc_module {
 public:
  tlm_utils::simple_target_socket<ProtocolChecker> tSocket;     // from the initiator
  tlm_utils::simple_initiator_socket<ProtocolChecker> iSocket;  // to the target
  // `binding`: "initiator -> target", for the diagnosis.
  ProtocolChecker(sc_core::sc_module_name name, std::string binding);
  std::uint64_t blocking_calls() const { return blocking_calls_; }
  std::uint64_t nb_transactions() const { return nb_transactions_; }  // begun with BEGIN_REQ
  std::size_t in_flight() const { return nb_.size(); }

 private:
  // The attributes no target or interconnect may leave changed (clause 14: the data array of a
  // read, the response status, the DMI hint and extensions are theirs to set).
  struct Attributes {
    tlm::tlm_command command = tlm::TLM_IGNORE_COMMAND;
    std::uint64_t address = 0;
    unsigned char* data = nullptr;
    unsigned length = 0, streaming_width = 0, byte_enable_length = 0;
    unsigned char* byte_enables = nullptr;
    bool operator==(const Attributes& o) const {
      return command == o.command && address == o.address && data == o.data && length == o.length &&
             streaming_width == o.streaming_width && byte_enable_length == o.byte_enable_length && byte_enables == o.byte_enables;
    }
  };
  static Attributes attributes(const tlm::tlm_generic_payload& t);
  enum class Stage { Request, RequestEnded, Response };  // of a non-blocking transaction
  struct InFlight {
    Attributes attributes;
    Stage stage = Stage::Request;
  };

  void b_transport(tlm::tlm_generic_payload& t, sc_core::sc_time& delay);
  tlm::tlm_sync_enum nb_transport_fw(tlm::tlm_generic_payload& t, tlm::tlm_phase& phase, sc_core::sc_time& delay);
  tlm::tlm_sync_enum nb_transport_bw(tlm::tlm_generic_payload& t, tlm::tlm_phase& phase, sc_core::sc_time& delay);
  unsigned int transport_dbg(tlm::tlm_generic_payload& t);
  bool get_direct_mem_ptr(tlm::tlm_generic_payload& t, tlm::tlm_dmi& dmi);
  void invalidate_direct_mem_ptr(sc_dt::uint64 start, sc_dt::uint64 end);

  void check_request(const tlm::tlm_generic_payload& t, const char* call);  // a new transaction's attributes
  void check_ownership(const tlm::tlm_generic_payload& t, const char* call);
  void check_unchanged(const tlm::tlm_generic_payload& t, const Attributes& a, const char* when);
  void check_responded(const tlm::tlm_generic_payload& t, const char* when);
  InFlight* in_flight(const tlm::tlm_generic_payload& t, const char* call);
  void begin_response(const tlm::tlm_generic_payload& t, InFlight& f);
  bool busy(const tlm::tlm_generic_payload& t) const;  // in flight on either interface
  void end(const tlm::tlm_generic_payload& t);
  void violation(const std::string& rule, const char* clause) const;

  std::string binding_;
  std::unordered_map<const tlm::tlm_generic_payload*, InFlight> nb_;  // non-blocking transactions in flight
  std::vector<const tlm::tlm_generic_payload*> blocking_;             // inside b_transport now (nested calls)
  const tlm::tlm_generic_payload* request_ = nullptr;                 // the request in progress (no END_REQ yet)
  const tlm::tlm_generic_payload* response_ = nullptr;                // the response in progress (no END_RESP yet)
  std::uint64_t blocking_calls_ = 0, nb_transactions_ = 0;
};

}  // namespace div2a::machine
