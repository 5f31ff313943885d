#include "machine/central_bus/central_bus.hpp"

#include "machine/ray_message.hpp"

#include <string>

namespace div2a::machine {

CentralBus::CentralBus(sc_core::sc_module_name name, const BusParams& params, int image_processors)
    : sc_core::sc_module(name),
      iSocketFrameBuffer("iSocketFrameBuffer"),
      params_(params),
      queues_(static_cast<std::size_t>(image_processors) + 1),
      grant_(new sc_core::sc_event[static_cast<std::size_t>(image_processors) + 1]),
      last_(image_processors) {
  for (int m = 0; m <= image_processors; ++m) {
    const std::string n = m < image_processors ? "tSocket_P" + std::to_string(m) : std::string("tSocket_central_processor");
    tSocket.push_back(std::make_unique<tlm_utils::simple_target_socket_tagged<CentralBus>>(n.c_str()));
    tSocket.back()->register_b_transport(this, &CentralBus::b_transport, m);
  }
  for (int i = 0; i < image_processors; ++i)
    iSocketLoad.push_back(
        std::make_unique<tlm_utils::simple_initiator_socket<CentralBus>>(("iSocketLoad_P" + std::to_string(i)).c_str()));
  SC_METHOD(arbitrate);
  sensitive << arbitrate_;
  dont_initialize();
}

void CentralBus::b_transport(int master, tlm::tlm_generic_payload& t, sc_core::sc_time& delay) {
  if (t.get_address() >= kBroadcastBase) {
    broadcast(t, delay);
    return;
  }
  // The frame buffer unit's range takes final values only; one that is not is refused before it
  // takes the bus (the frame buffer unit checks its pixel).
  if (!accept(t, Accepts{tlm::TLM_WRITE_COMMAND, kFinalValueBytes, kFrameBufferBase, kBroadcastBase})) return;
  ++requests_;
  if (delay != sc_core::SC_ZERO_TIME) {  // the initiator's own time first: it competes from then
    sc_core::wait(delay);
    delay = sc_core::SC_ZERO_TIME;
  }
  Request r{master, seq_++, sc_core::sc_time_stamp(), false};
  queues_[static_cast<std::size_t>(master)].push_back(&r);
  if (++waiting_ > max_waiting_) max_waiting_ = waiting_;
  if (!busy_) arbitrate_.notify(sc_core::SC_ZERO_TIME);
  while (!r.granted) sc_core::wait(grant_[static_cast<std::size_t>(master)]);
  const sc_core::sc_time tt = transfer_time(params_, static_cast<int>(t.get_data_length()));
  const sc_core::sc_time start = sc_core::sc_time_stamp();
  waiting_time_ += start - r.when;
  busy_until_ = start + tt;
  if (events_)
    events_->complete(events_->processors(), master, "final value", start.to_seconds() * 1e9, tt.to_seconds() * 1e9, "pixel",
                      *reinterpret_cast<const std::uint32_t*>(t.get_data_ptr()), "waited_ns",
                      static_cast<std::uint64_t>((start - r.when).to_seconds() * 1e9 + 0.5));
  sc_core::wait(tt);
  busy_time_ += tt;
  ++transfers_;
  sc_core::sc_time d = sc_core::SC_ZERO_TIME;
  iSocketFrameBuffer->b_transport(t, d);  // the frame buffer unit writes it now
  busy_ = false;
  granted_ = -1;
  arbitrate_.notify(sc_core::SC_ZERO_TIME);
}

// Loading: the burst to every image processor at once, its time annotated (it ends `tt` after
// the central processor's local time).
void CentralBus::broadcast(tlm::tlm_generic_payload& t, sc_core::sc_time& delay) {
  const sc_core::sc_time tt = transfer_time(params_, static_cast<int>(t.get_data_length()));
  delay += tt;
  broadcast_time_ += tt;
  ++bursts_;
  for (auto& s : iSocketLoad) {
    sc_core::sc_time d = delay;
    t.set_response_status(tlm::TLM_INCOMPLETE_RESPONSE);  // each image processor's answer its own
    (*s)->b_transport(t, d);
    if (t.get_response_status() != tlm::TLM_OK_RESPONSE) return;
  }
}

int CentralBus::pick() const {
  const int n = static_cast<int>(queues_.size());
  int best = -1;
  for (int k = 0; k < n; ++k) {
    const int i = params_.arbitration == Arbitration::RoundRobin ? (last_ + 1 + k) % n : k;
    if (queues_[static_cast<std::size_t>(i)].empty()) continue;
    if (params_.arbitration != Arbitration::FirstComeFirstServed) return i;
    if (best < 0 || queues_[static_cast<std::size_t>(i)].front()->seq < queues_[static_cast<std::size_t>(best)].front()->seq)
      best = i;
  }
  return best;
}

void CentralBus::arbitrate() {
  if (busy_) return;
  const int i = pick();
  if (i < 0) return;
  Request* r = queues_[static_cast<std::size_t>(i)].front();
  queues_[static_cast<std::size_t>(i)].pop_front();
  --waiting_;
  last_ = i;
  busy_ = true;
  granted_ = i;
  r->granted = true;
  grant_[static_cast<std::size_t>(i)].notify();  // the granted caller runs in this evaluation phase
}

}  // namespace div2a::machine
