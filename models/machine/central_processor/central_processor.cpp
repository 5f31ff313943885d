#include "machine/central_processor/central_processor.hpp"

#include <cstring>

#include "machine/central_bus/central_bus.hpp"
#include "machine/ray_message.hpp"

namespace div2a::machine {

FrameBufferUnit::FrameBufferUnit(sc_core::sc_module_name name, int width, int height)
    : sc_core::sc_module(name), tSocket("tSocket"), frame_(width, height), written_(static_cast<std::size_t>(width) * height, 0) {
  tSocket.register_b_transport(this, &FrameBufferUnit::b_transport);
}

// A final value is written to its pixel's address (one address a pixel); its first word, the
// pixel address the ray carried (paper 2.2), must name the same pixel.
void FrameBufferUnit::b_transport(tlm::tlm_generic_payload& t, sc_core::sc_time& delay) {
  if (!accept(t, Accepts{tlm::TLM_WRITE_COMMAND, kFinalValueBytes, kFrameBufferBase, kFrameBufferBase + written_.size()})) return;
  const std::uint32_t* w = words_of(t);
  const std::uint32_t pixel = static_cast<std::uint32_t>(t.get_address() - kFrameBufferBase);
  if (w[0] != pixel) {
    t.set_response_status(tlm::TLM_ADDRESS_ERROR_RESPONSE);
    return;
  }
  const sc_core::sc_time when = sc_core::sc_time_stamp() + delay;
  if (when > last_write_) last_write_ = when;
  if (written_[pixel]++) ++written_twice_;
  float* px = frame_.pixel(static_cast<int>(pixel % static_cast<std::uint32_t>(frame_.width)),
                           static_cast<int>(pixel / static_cast<std::uint32_t>(frame_.width)));
  for (int c = 0; c < 4; ++c) px[c] = bits_float(w[1 + c]);
  ++finals_;
  t.set_response_status(tlm::TLM_OK_RESPONSE);
  if (on_write) on_write();
}

CentralProcessor::CentralProcessor(sc_core::sc_module_name name, int width, int height)
    : sc_core::sc_module(name), iSocketBus("iSocketBus"), frame_buffer_unit("frame_buffer_unit", width, height) {}

sc_core::sc_time CentralProcessor::broadcast(const Volume& volume, const std::function<bool()>& stop, bool* stopped) {
  const int clen = volume.clen;
  std::vector<std::uint32_t> row(static_cast<std::size_t>(clen));
  tlm::tlm_generic_payload t;
  VolumeBurst burst;
  burst.clen = clen;
  burst.rows = static_cast<std::uint64_t>(clen) * static_cast<std::uint64_t>(clen);
  t.set_extension(&burst);
  // The extension is this frame's, not the payload's to free: taken off however the broadcast
  // ends (a refused burst or a check's report unwinds through here).
  struct Detach {
    tlm::tlm_generic_payload& t;
    VolumeBurst& b;
    ~Detach() { t.clear_extension(&b); }
  } detach{t, burst};
  sc_core::sc_time delay = sc_core::SC_ZERO_TIME;
  for (std::uint64_t r = 0; r < burst.rows; ++r) {
    if (stop && r % 256 == 0 && stop()) {  // about 10 ms of a paper-sized loading between asks
      if (stopped) *stopped = true;
      break;
    }
    const std::size_t first = static_cast<std::size_t>(r) * static_cast<std::size_t>(clen);
    for (int x = 0; x < clen; ++x)
      row[static_cast<std::size_t>(x)] =
          volume_word(volume.value[first + static_cast<std::size_t>(x)], volume.segment[first + static_cast<std::size_t>(x)]);
    burst.row = r;
    write_payload(t, kBroadcastBase + 4 * first, row.data(), 4 * clen);
    iSocketBus->b_transport(t, delay);
    require_ok(t, "div2a/central_processor", "a burst of the volume's broadcast");
  }
  return delay;
}

}  // namespace div2a::machine
