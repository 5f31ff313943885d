#include "machine/protocol_checker/protocol_checker.hpp"

#include <algorithm>
#include <sstream>

namespace div2a::machine {

namespace {
std::string phase_name(const tlm::tlm_phase& p) {
  std::ostringstream o;
  o << p;
  return o.str();
}
}  // namespace

ProtocolChecker::ProtocolChecker(sc_core::sc_module_name name, std::string binding)
    : sc_core::sc_module(name), tSocket("tSocket"), iSocket("iSocket"), binding_(std::move(binding)) {
  tSocket.register_b_transport(this, &ProtocolChecker::b_transport);
  tSocket.register_nb_transport_fw(this, &ProtocolChecker::nb_transport_fw);
  tSocket.register_transport_dbg(this, &ProtocolChecker::transport_dbg);
  tSocket.register_get_direct_mem_ptr(this, &ProtocolChecker::get_direct_mem_ptr);
  iSocket.register_nb_transport_bw(this, &ProtocolChecker::nb_transport_bw);
  iSocket.register_invalidate_direct_mem_ptr(this, &ProtocolChecker::invalidate_direct_mem_ptr);
}

void ProtocolChecker::violation(const std::string& rule, const char* clause) const {
  SC_REPORT_ERROR("div2a/protocol", ("protocol: " + binding_ + ": " + rule + " (IEEE 1666-2011 clause " + clause + ")").c_str());
}

ProtocolChecker::Attributes ProtocolChecker::attributes(const tlm::tlm_generic_payload& t) {
  Attributes a;
  a.command = t.get_command();
  a.address = t.get_address();
  a.data = t.get_data_ptr();
  a.length = t.get_data_length();
  a.streaming_width = t.get_streaming_width();
  a.byte_enables = t.get_byte_enable_ptr();
  a.byte_enable_length = t.get_byte_enable_length();
  return a;
}

bool ProtocolChecker::busy(const tlm::tlm_generic_payload& t) const {
  return nb_.count(&t) > 0 || std::find(blocking_.begin(), blocking_.end(), &t) != blocking_.end();
}

void ProtocolChecker::check_request(const tlm::tlm_generic_payload& t, const char* call) {
  const std::string c = std::string(call) + ": ";
  if (busy(t)) violation(c + "a transaction object is not sent again while it is in flight", "14");
  if (t.get_response_status() != tlm::TLM_INCOMPLETE_RESPONSE)
    violation(c + "the initiator sets the response status to TLM_INCOMPLETE_RESPONSE before it sends a transaction (it was " +
                  t.get_response_string() + ")",
              "14");
  if (!t.get_data_ptr()) violation(c + "the data pointer is not null", "14");
  if (t.get_data_length() == 0) violation(c + "the data length is not 0", "14");
  if (t.get_streaming_width() == 0) violation(c + "the streaming width is not 0", "14");
  if (t.get_byte_enable_ptr() && t.get_byte_enable_length() == 0)
    violation(c + "with a byte enable pointer, the byte enable length is not 0", "14");
}

void ProtocolChecker::check_ownership(const tlm::tlm_generic_payload& t, const char* call) {
  if (!t.has_mm()) violation(std::string(call) + ": a transaction sent by nb_transport has a memory manager", "14");
  if (t.get_ref_count() < 1)
    violation(std::string(call) + ": a transaction in flight is held by its initiator (its reference count at least 1)", "14");
}

void ProtocolChecker::check_unchanged(const tlm::tlm_generic_payload& t, const Attributes& a, const char* when) {
  if (!(attributes(t) == a))
    violation(std::string(when) +
                  ": command, address, data pointer, data length, streaming width and byte enables are as the initiator "
                  "set them (a target or interconnect may change only the data of a read, the response status, the DMI "
                  "hint and extensions)",
              "14");
}

void ProtocolChecker::check_responded(const tlm::tlm_generic_payload& t, const char* when) {
  if (t.get_response_status() == tlm::TLM_INCOMPLETE_RESPONSE)
    violation(std::string(when) + ": the target has set the response status", "14");
}

ProtocolChecker::InFlight* ProtocolChecker::in_flight(const tlm::tlm_generic_payload& t, const char* call) {
  auto it = nb_.find(&t);
  if (it == nb_.end()) {
    violation(std::string(call) + ": a phase after BEGIN_REQ belongs to a transaction in flight", "15");
    return nullptr;
  }
  return &it->second;
}

void ProtocolChecker::end(const tlm::tlm_generic_payload& t) {
  nb_.erase(&t);
  if (request_ == &t) request_ = nullptr;
  if (response_ == &t) response_ = nullptr;
}

void ProtocolChecker::begin_response(const tlm::tlm_generic_payload& t, InFlight& f) {
  if (f.stage == Stage::Response) violation("BEGIN_RESP once per transaction", "15");
  if (response_ && response_ != &t)
    violation("BEGIN_RESP only when no other response is in progress on the socket (its END_RESP first)", "15");
  check_responded(t, "at BEGIN_RESP");
  f.stage = Stage::Response;  // a BEGIN_RESP is also the request's end
  response_ = &t;
  if (request_ == &t) request_ = nullptr;
}

void ProtocolChecker::b_transport(tlm::tlm_generic_payload& t, sc_core::sc_time& delay) {
  ++blocking_calls_;
  const sc_core::sc_process_handle me = sc_core::sc_get_current_process_handle();
  if (me.valid() && me.proc_kind() == sc_core::SC_METHOD_PROC_)
    violation("b_transport may wait: it is never called from a method process", "11");
  check_request(t, "b_transport");
  const Attributes a = attributes(t);
  blocking_.push_back(&t);
  iSocket->b_transport(t, delay);
  blocking_.erase(std::find(blocking_.begin(), blocking_.end(), &t));
  check_unchanged(t, a, "when b_transport returns");
  check_responded(t, "when b_transport returns");
}

tlm::tlm_sync_enum ProtocolChecker::nb_transport_fw(tlm::tlm_generic_payload& t, tlm::tlm_phase& phase, sc_core::sc_time& delay) {
  check_ownership(t, "nb_transport_fw");
  const tlm::tlm_phase sent = phase;
  if (sent == tlm::BEGIN_REQ) {
    check_request(t, "nb_transport_fw");
    if (request_)
      violation("BEGIN_REQ only when no request is in progress on the socket (the last one's END_REQ or BEGIN_RESP first)", "15");
    nb_[&t] = InFlight{attributes(t), Stage::Request};
    request_ = &t;
    ++nb_transactions_;
  } else if (sent == tlm::END_RESP) {
    InFlight* f = in_flight(t, "END_RESP");
    if (f && f->stage != Stage::Response) violation("END_RESP only after the transaction's BEGIN_RESP", "15");
    if (f) check_unchanged(t, f->attributes, "at END_RESP");
  } else if (sent == tlm::END_REQ || sent == tlm::BEGIN_RESP) {
    violation(phase_name(sent) + " goes on the backward path, never forward", "15");
  } else {
    violation("the base protocol has four phases; " + phase_name(sent) + " is none of them", "15");
  }
  const tlm::tlm_sync_enum r = iSocket->nb_transport_fw(t, phase, delay);
  auto it = nb_.find(&t);
  if (it == nb_.end()) return r;  // ended meanwhile on the backward path
  InFlight& f = it->second;
  if (sent == tlm::END_RESP) {
    if (r != tlm::TLM_COMPLETED) violation("the target answers END_RESP with TLM_COMPLETED", "15");
    end(t);
    return r;
  }
  switch (r) {  // the answer to BEGIN_REQ
    case tlm::TLM_ACCEPTED:
      if (phase != sent) violation("TLM_ACCEPTED leaves the phase as it was", "15");
      break;
    case tlm::TLM_UPDATED:
      if (phase == tlm::END_REQ) {
        f.stage = Stage::RequestEnded;
        request_ = nullptr;
      } else if (phase == tlm::BEGIN_RESP) {
        begin_response(t, f);
      } else {
        violation("TLM_UPDATED moves BEGIN_REQ on to END_REQ or BEGIN_RESP (it gave " + phase_name(phase) + ")", "15");
      }
      break;
    case tlm::TLM_COMPLETED:
      check_responded(t, "TLM_COMPLETED");
      end(t);
      break;
  }
  return r;
}

tlm::tlm_sync_enum ProtocolChecker::nb_transport_bw(tlm::tlm_generic_payload& t, tlm::tlm_phase& phase, sc_core::sc_time& delay) {
  check_ownership(t, "nb_transport_bw");
  const tlm::tlm_phase sent = phase;
  InFlight* f = in_flight(t, "nb_transport_bw");
  if (f) check_unchanged(t, f->attributes, "on the backward path");
  if (sent == tlm::END_REQ) {
    if (f && f->stage != Stage::Request) violation("END_REQ once per transaction, before its BEGIN_RESP", "15");
    if (f) f->stage = Stage::RequestEnded;
    if (request_ == &t) request_ = nullptr;
  } else if (sent == tlm::BEGIN_RESP) {
    if (f) begin_response(t, *f);
  } else if (sent == tlm::BEGIN_REQ || sent == tlm::END_RESP) {
    violation(phase_name(sent) + " goes on the forward path, never backward", "15");
  } else {
    violation("the base protocol has four phases; " + phase_name(sent) + " is none of them", "15");
  }
  const tlm::tlm_sync_enum r = tSocket->nb_transport_bw(t, phase, delay);
  if (!nb_.count(&t)) return r;
  if (sent == tlm::END_REQ) {
    if (r != tlm::TLM_ACCEPTED) violation("the initiator answers END_REQ with TLM_ACCEPTED", "15");
    return r;
  }
  switch (r) {  // the answer to BEGIN_RESP
    case tlm::TLM_ACCEPTED:
      if (phase != sent) violation("TLM_ACCEPTED leaves the phase as it was", "15");
      break;
    case tlm::TLM_UPDATED:
      if (phase != tlm::END_RESP)
        violation("TLM_UPDATED moves BEGIN_RESP on to END_RESP (it gave " + phase_name(phase) + ")", "15");
      end(t);
      break;
    case tlm::TLM_COMPLETED:
      end(t);
      break;
  }
  return r;
}

unsigned int ProtocolChecker::transport_dbg(tlm::tlm_generic_payload& t) { return iSocket->transport_dbg(t); }

bool ProtocolChecker::get_direct_mem_ptr(tlm::tlm_generic_payload& t, tlm::tlm_dmi& dmi) {
  return iSocket->get_direct_mem_ptr(t, dmi);
}

void ProtocolChecker::invalidate_direct_mem_ptr(sc_dt::uint64 start, sc_dt::uint64 end) {
  tSocket->invalidate_direct_mem_ptr(start, end);
}

}  // namespace div2a::machine
