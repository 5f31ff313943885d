// The messages of the machine as the bytes its sockets carry (paper 2.2; docs/machine.md "The
// ray message"): a ray message of 12 32-bit words on the ring, a final value of 5 words on the
// central bus. The ray tracing processor keeps a RayMessage in its memory; a tlm_generic_payload
// carries its words. One header for the format: the ray tracing processor encodes, the I/O
// processors read the flag word to route, the trace decodes.
#pragma once

#include <array>
#include <cstdint>
#include <cstring>

#include <tlm>

#include "common/formats.hpp"
#include "machine/machine_params.hpp"
#include "machine/payload_check.hpp"
#include "rendering/ray_software.hpp"

namespace div2a::machine {

constexpr int kRayMessageWords = 12;
constexpr int kRayMessageBytes = 4 * kRayMessageWords;
constexpr int kFinalValueWords = 5;
constexpr int kFinalValueBytes = 4 * kFinalValueWords;  // pixel address and RGBA to the frame buffer unit
static_assert(kPortFifoWords >= kRayMessageWords && kPortFifoWords < 2 * kRayMessageWords,
              "the port FIFOs hold one whole ray message (docs/machine.md)");

// The ray message of paper 2.2: the first resampling point of the segment, the increment, the
// light emission so far, the pixel, and whether the ray is still previewing. `origin` (the
// processor that sent it) and `hops` (links crossed) are the model's, for the routing check.
struct RayMessage {
  std::uint32_t pixel = 0;
  FixedPoint3 first;
  FixedPoint3 increment;
  render::RayState state;
  int destination = 0;
  int origin = 0;
  std::uint32_t hops = 0;
};
using RayWords = std::array<std::uint32_t, kRayMessageWords>;

// Words 0-2 the first point, 3-5 the increment (Q11.12 in 32 bits), 6-9 RGBA (IEEE single), 10
// the pixel address, 11 the flag word: bit 0 previewing, bit 1 terminated, bits 8-15 the
// destination processor (what the network routes by), 16-23 the links crossed, 24-31 the sender.
namespace flag {
constexpr int kDestinationShift = 8, kHopsShift = 16, kOriginShift = 24;
inline int destination(const std::uint32_t* w) { return static_cast<int>((w[11] >> kDestinationShift) & 0xFF); }
inline int hops(const std::uint32_t* w) { return static_cast<int>((w[11] >> kHopsShift) & 0xFF); }
inline int origin(const std::uint32_t* w) { return static_cast<int>((w[11] >> kOriginShift) & 0xFF); }
// One more link crossed; saturates at 255 (the routing check stops a message long before).
inline void add_hop(std::uint32_t* w) {
  if (hops(w) < 0xFF) w[11] += 1u << kHopsShift;
}
inline std::uint32_t pixel(const std::uint32_t* w) { return w[10]; }
}  // namespace flag

inline std::uint32_t float_bits(float f) {
  std::uint32_t u;
  std::memcpy(&u, &f, 4);
  return u;
}
inline float bits_float(std::uint32_t u) {
  float f;
  std::memcpy(&f, &u, 4);
  return f;
}

inline void encode(const RayMessage& m, std::uint32_t* w) {
  w[0] = static_cast<std::uint32_t>(m.first.x);
  w[1] = static_cast<std::uint32_t>(m.first.y);
  w[2] = static_cast<std::uint32_t>(m.first.z);
  w[3] = static_cast<std::uint32_t>(m.increment.x);
  w[4] = static_cast<std::uint32_t>(m.increment.y);
  w[5] = static_cast<std::uint32_t>(m.increment.z);
  w[6] = float_bits(m.state.r);
  w[7] = float_bits(m.state.g);
  w[8] = float_bits(m.state.b);
  w[9] = float_bits(m.state.a);
  w[10] = m.pixel;
  w[11] = (m.state.previewing ? 1u : 0u) | (m.state.terminated ? 2u : 0u) |
          static_cast<std::uint32_t>(m.destination & 0xFF) << flag::kDestinationShift | (m.hops & 0xFFu) << flag::kHopsShift |
          static_cast<std::uint32_t>(m.origin & 0xFF) << flag::kOriginShift;
}

inline RayMessage decode(const std::uint32_t* w) {
  RayMessage m;
  m.first = {static_cast<FixedCoord>(w[0]), static_cast<FixedCoord>(w[1]), static_cast<FixedCoord>(w[2])};
  m.increment = {static_cast<FixedCoord>(w[3]), static_cast<FixedCoord>(w[4]), static_cast<FixedCoord>(w[5])};
  m.state.r = bits_float(w[6]);
  m.state.g = bits_float(w[7]);
  m.state.b = bits_float(w[8]);
  m.state.a = bits_float(w[9]);
  m.pixel = w[10];
  m.state.previewing = w[11] & 1u;
  m.state.terminated = w[11] & 2u;
  m.destination = flag::destination(w);
  m.hops = static_cast<std::uint32_t>(flag::hops(w));
  m.origin = flag::origin(w);
  return m;
}

// A final value: word 0 the pixel address, 1-4 RGBA.
using FinalWords = std::array<std::uint32_t, kFinalValueWords>;
inline void encode_final(const RayMessage& m, std::uint32_t* w) {
  w[0] = m.pixel;
  w[1] = float_bits(m.state.r);
  w[2] = float_bits(m.state.g);
  w[3] = float_bits(m.state.b);
  w[4] = float_bits(m.state.a);
}

// A write of `bytes` bytes at `words` to `address`: a ray message's is its destination processor
// (the ring's addresses are the processors' numbers, what the network routes by), a final value's
// its pixel (the bus decodes its addresses, central_bus.hpp).
inline void write_payload(tlm::tlm_generic_payload& t, std::uint64_t address, std::uint32_t* words, int bytes) {
  t.set_command(tlm::TLM_WRITE_COMMAND);
  t.set_address(address);
  t.set_data_ptr(reinterpret_cast<unsigned char*>(words));
  t.set_data_length(static_cast<unsigned>(bytes));
  t.set_streaming_width(static_cast<unsigned>(bytes));
  t.set_byte_enable_ptr(nullptr);
  t.set_dmi_allowed(false);
  t.set_response_status(tlm::TLM_INCOMPLETE_RESPONSE);
}
inline std::uint32_t* words_of(tlm::tlm_generic_payload& t) { return reinterpret_cast<std::uint32_t*>(t.get_data_ptr()); }
inline const std::uint32_t* words_of(const tlm::tlm_generic_payload& t) {
  return reinterpret_cast<const std::uint32_t*>(t.get_data_ptr());
}

// What every ring target (a link direction, an I/O processor, a ray tracing processor) takes: a
// whole ray message written to a processor of the ring, the address its flag word names.
inline tlm::tlm_response_status check_ray_message(const tlm::tlm_generic_payload& t, int processors) {
  const tlm::tlm_response_status s =
      check(t, Accepts{tlm::TLM_WRITE_COMMAND, kRayMessageBytes, 0, static_cast<std::uint64_t>(processors)});
  if (s != tlm::TLM_OK_RESPONSE) return s;
  if (static_cast<std::uint64_t>(flag::destination(words_of(t))) != t.get_address()) return tlm::TLM_ADDRESS_ERROR_RESPONSE;
  return s;
}
inline bool accept_ray_message(tlm::tlm_generic_payload& t, int processors) {
  const tlm::tlm_response_status s = check_ray_message(t, processors);
  if (s == tlm::TLM_OK_RESPONSE) return true;
  t.set_response_status(s);
  return false;
}

}  // namespace div2a::machine
