// Every target socket of the machine checks what it is given (models/machine/payload_check.hpp,
// docs/machine.md "Sockets and their checks"): a transaction it cannot take gets the response
// that names why and changes nothing; an initiator given an error response reports it.
#include <catch2/catch.hpp>

#include <functional>
#include <string>

#include "machine/central_bus/central_bus.hpp"
#include "machine/central_processor/central_processor.hpp"
#include "machine/div2a_machine.hpp"
#include "testbench/machine_harness.hpp"
#include "testbench/vp_harness.hpp"
#include "volume/generators.hpp"

using namespace div2a;
using namespace div2a::machine;

namespace {

// A target socket's forward interface, called as its initiator would (a target socket's own
// operator-> is its backward path).
template <class Socket>
tlm::tlm_fw_transport_if<>& fw(Socket& s) {
  return *static_cast<sc_core::sc_export<tlm::tlm_fw_transport_if<>>&>(s).operator->();
}

// One way a transaction can be wrong, and the response IEEE 1666-2011 14.17 gives it.
struct Fault {
  const char* what;
  std::function<void(tlm::tlm_generic_payload&)> spoil;
  tlm::tlm_response_status response;
};

unsigned char kAllBytes[4] = {TLM_BYTE_ENABLED, TLM_BYTE_ENABLED, TLM_BYTE_ENABLED, TLM_BYTE_ENABLED};

std::vector<Fault> common_faults() {
  return {
      {"a read", [](tlm::tlm_generic_payload& t) { t.set_command(tlm::TLM_READ_COMMAND); }, tlm::TLM_COMMAND_ERROR_RESPONSE},
      {"an ignore command", [](tlm::tlm_generic_payload& t) { t.set_command(tlm::TLM_IGNORE_COMMAND); },
       tlm::TLM_COMMAND_ERROR_RESPONSE},
      {"a word short", [](tlm::tlm_generic_payload& t) { t.set_data_length(t.get_data_length() - 4); },
       tlm::TLM_BURST_ERROR_RESPONSE},
      {"a streaming width of one word", [](tlm::tlm_generic_payload& t) { t.set_streaming_width(4); },
       tlm::TLM_BURST_ERROR_RESPONSE},
      {"no data", [](tlm::tlm_generic_payload& t) { t.set_data_ptr(nullptr); }, tlm::TLM_BURST_ERROR_RESPONSE},
      {"byte enables, even all of them",
       [](tlm::tlm_generic_payload& t) {
         t.set_byte_enable_ptr(kAllBytes);
         t.set_byte_enable_length(4);
       },
       tlm::TLM_BYTE_ENABLE_ERROR_RESPONSE},
  };
}

// A ray message for `destination` written to `address`.
struct RayProbe {
  RayWords w{};
  tlm::tlm_generic_payload t;
  RayProbe(int destination, std::uint64_t address) {
    RayMessage m;
    m.pixel = 7;
    m.destination = destination;
    encode(m, w.data());
    write_payload(t, address, w.data(), kRayMessageBytes);
  }
};

// Runs `send` on a good ray message for `destination` spoiled by each fault, and on messages with
// a wrong address: an address beyond the ring's p, one that is not the flag word's destination,
// and `own` (the address the target must refuse as its own, or -1).
void refuses_bad_ray_messages(const std::function<void(tlm::tlm_generic_payload&)>& send, int p, int destination, int own,
                              const std::function<void()>& unchanged) {
  for (const Fault& f : common_faults()) {
    INFO(f.what);
    RayProbe r(destination, static_cast<std::uint64_t>(destination));
    f.spoil(r.t);
    send(r.t);
    CHECK(r.t.get_response_status() == f.response);
    unchanged();
  }
  {
    INFO("an address beyond the ring");
    RayProbe r(destination, static_cast<std::uint64_t>(p));
    send(r.t);
    CHECK(r.t.get_response_status() == tlm::TLM_ADDRESS_ERROR_RESPONSE);
    unchanged();
  }
  {
    INFO("an address that is not the message's destination");
    RayProbe r(destination,
               static_cast<std::uint64_t>((destination + 1) % p == own ? (destination + 2) % p : (destination + 1) % p));
    send(r.t);
    CHECK(r.t.get_response_status() == tlm::TLM_ADDRESS_ERROR_RESPONSE);
    unchanged();
  }
  if (own >= 0) {
    INFO("the target's own processor as the destination");
    RayProbe r(own, static_cast<std::uint64_t>(own));
    send(r.t);
    CHECK(r.t.get_response_status() == tlm::TLM_ADDRESS_ERROR_RESPONSE);
    unchanged();
  }
}

MachineParams small_params() {
  MachineParams mp;
  mp.vp.memory.clen = 32;
  mp.vp.memory.p = 4;
  mp.vp.memory.ilv = 2;
  mp.render.view.width = mp.render.view.height = 8;
  mp.render.lut = render::default_lut();
  return mp;
}

}  // namespace

TEST_CASE("targets: a link direction refuses what is not a whole ray message written to its destination, and carries nothing",
          "[transactions][targets]") {
  vptest::fresh_simcontext();
  mtest::Ring ring(4, LinkParams{});
  LinkDirection& up = ring.links[1]->up;  // P1 -> P2
  refuses_bad_ray_messages(
      [&](tlm::tlm_generic_payload& t) {
        sc_core::sc_time d = sc_core::SC_ZERO_TIME;
        fw(up.tSocket).b_transport(t, d);
      },
      4, 2, 1, [&] { CHECK(up.stats().messages == 0); });
}

TEST_CASE("targets: an I/O processor refuses bad ray messages from its DSP and from either link, and takes none",
          "[transactions][targets]") {
  vptest::fresh_simcontext();
  mtest::Ring ring(4, LinkParams{});
  IOProcessor& io = *ring.io[1];
  const auto unchanged = [&] {
    CHECK(io.stats().from_dsp == 0);
    CHECK(io.stats().received[0] + io.stats().received[1] == 0);
  };
  refuses_bad_ray_messages(
      [&](tlm::tlm_generic_payload& t) {
        sc_core::sc_time d = sc_core::SC_ZERO_TIME;
        fw(io.tSocketDsp).b_transport(t, d);
      },
      4, 3, 1, unchanged);
  for (int d = 0; d < 2; ++d) {
    INFO((d == 0 ? "from the link below" : "from the link above"));
    refuses_bad_ray_messages(
        [&](tlm::tlm_generic_payload& t) {
          tlm::tlm_phase phase = tlm::BEGIN_REQ;
          sc_core::sc_time delay = sc_core::SC_ZERO_TIME;
          CHECK(fw(d == 0 ? io.tSocketUp : io.tSocketDown).nb_transport_fw(t, phase, delay) == tlm::TLM_COMPLETED);
        },
        4, 3, -1, unchanged);
  }
}

TEST_CASE(
    "targets: a ray tracing processor takes only ray messages for itself, the frame buffer unit only final values "
    "for their pixel, an image processor only the volume's rows in order",
    "[transactions][targets]") {
  const Volume vol = make_head_phantom(32);
  vptest::fresh_simcontext();
  Div2aMachine m("div2a", small_params(), vol);
  RayTracingProcessor& rtp = m.image_processor(2).ray_tracing_processor();
  refuses_bad_ray_messages(
      [&](tlm::tlm_generic_payload& t) {
        sc_core::sc_time d = sc_core::SC_ZERO_TIME;
        fw(rtp.tSocketRing).b_transport(t, d);
      },
      4, 2, -1, [&] { CHECK(rtp.inbox_size() == 0); });
  {
    INFO("a message for another processor");
    RayProbe r(1, 1);
    sc_core::sc_time d = sc_core::SC_ZERO_TIME;
    fw(rtp.tSocketRing).b_transport(r.t, d);
    CHECK(r.t.get_response_status() == tlm::TLM_ADDRESS_ERROR_RESPONSE);
    CHECK(rtp.inbox_size() == 0);
  }
  {
    INFO("a good one is taken");
    RayProbe r(2, 2);
    sc_core::sc_time d = sc_core::SC_ZERO_TIME;
    fw(rtp.tSocketRing).b_transport(r.t, d);
    CHECK(r.t.get_response_status() == tlm::TLM_OK_RESPONSE);
    CHECK(rtp.inbox_size() == 1);
  }

  ImageProcessor& ip = m.image_processor(0);
  std::vector<std::uint32_t> row(32, 0);
  VolumeBurst burst;
  burst.clen = 32;
  burst.rows = 32 * 32;
  const auto load = [&](std::uint64_t r, std::uint64_t address, unsigned words) {
    tlm::tlm_generic_payload t;
    burst.row = r;
    t.set_extension(&burst);
    write_payload(t, address, row.data(), static_cast<int>(4 * words));
    sc_core::sc_time d = sc_core::SC_ZERO_TIME;
    fw(ip.tSocketLoad).b_transport(t, d);
    t.clear_extension(&burst);
    return t.get_response_status();
  };
  CHECK(load(1, kBroadcastBase + 4 * 32, 32) == tlm::TLM_ADDRESS_ERROR_RESPONSE);  // row 1 before row 0
  CHECK(load(0, kBroadcastBase + 4, 32) == tlm::TLM_ADDRESS_ERROR_RESPONSE);       // not row 0's address
  CHECK(load(0, kBroadcastBase, 31) == tlm::TLM_BURST_ERROR_RESPONSE);             // a voxel short
  CHECK(ip.bursts_received() == 0);
  CHECK(load(0, kBroadcastBase, 32) == tlm::TLM_OK_RESPONSE);
  CHECK(ip.bursts_received() == 1);
  {
    INFO("a write to the loading's socket that is not a burst of the volume");
    tlm::tlm_generic_payload t;
    write_payload(t, kBroadcastBase + 4 * 32, row.data(), 4 * 32);
    sc_core::sc_time d = sc_core::SC_ZERO_TIME;
    fw(ip.tSocketLoad).b_transport(t, d);
    CHECK(t.get_response_status() == tlm::TLM_GENERIC_ERROR_RESPONSE);
    CHECK(ip.bursts_received() == 1);
  }
}

TEST_CASE("targets: the frame buffer unit writes a final value at its address's pixel and refuses any other",
          "[transactions][targets]") {
  vptest::fresh_simcontext();
  FrameBufferUnit fb("frame_buffer_unit", 4, 3);
  FinalWords w{};
  tlm::tlm_generic_payload t;
  const auto write = [&](std::uint64_t address, std::uint32_t pixel,
                         const std::function<void(tlm::tlm_generic_payload&)>& spoil) {
    w = FinalWords{pixel, float_bits(0.25f), float_bits(0.5f), float_bits(0.75f), float_bits(1.0f)};
    write_payload(t, address, w.data(), kFinalValueBytes);
    if (spoil) spoil(t);
    sc_core::sc_time d = sc_core::SC_ZERO_TIME;
    fw(fb.tSocket).b_transport(t, d);
    return t.get_response_status();
  };
  for (const Fault& f : common_faults()) {
    INFO(f.what);
    CHECK(write(kFrameBufferBase + 5, 5, f.spoil) == f.response);
  }
  CHECK(write(kFrameBufferBase + 12, 12, nullptr) == tlm::TLM_ADDRESS_ERROR_RESPONSE);  // 12 pixels: 0 to 11
  CHECK(write(kFrameBufferBase + 5, 6, nullptr) == tlm::TLM_ADDRESS_ERROR_RESPONSE);    // the words name another pixel
  CHECK(fb.finals() == 0);
  CHECK(write(kFrameBufferBase + 6, 6, nullptr) == tlm::TLM_OK_RESPONSE);
  CHECK(fb.finals() == 1);
  CHECK(fb.frame().pixel(2, 1)[1] == 0.5f);  // pixel 6 of a 4-wide frame: (2, 1)
}

TEST_CASE(
    "targets: the central bus refuses a write to the frame buffer's range that is not a final value before it "
    "takes the bus",
    "[transactions][targets]") {
  vptest::fresh_simcontext();
  CentralBus bus("bus", BusParams{}, 2);
  FinalWords w{};
  for (const Fault& f : common_faults()) {
    INFO(f.what);
    tlm::tlm_generic_payload t;
    write_payload(t, kFrameBufferBase + 3, w.data(), kFinalValueBytes);
    f.spoil(t);
    sc_core::sc_time d = sc_core::SC_ZERO_TIME;
    fw(*bus.tSocket[0]).b_transport(t, d);
    CHECK(t.get_response_status() == f.response);
  }
}

TEST_CASE("initiators: a ray message its receiver refuses is reported, not lost", "[transactions][targets]") {
  vptest::fresh_simcontext();
  struct Refuser : sc_core::sc_module {
    tlm_utils::simple_target_socket<Refuser> tSocket;
    explicit Refuser(sc_core::sc_module_name n) : sc_core::sc_module(n), tSocket("tSocket") {
      tSocket.register_nb_transport_fw(this, &Refuser::fw);
    }
    tlm::tlm_sync_enum fw(tlm::tlm_generic_payload& t, tlm::tlm_phase&, sc_core::sc_time&) {
      t.set_response_status(tlm::TLM_GENERIC_ERROR_RESPONSE);
      return tlm::TLM_COMPLETED;
    }
  };
  CommPort port;
  LinkDirection up("up", LinkParams{}, port, 0, 0, 1, 2);
  Refuser rx("rx");
  up.iSocket.bind(rx.tSocket);
  mtest::LinkSender a("a", [](mtest::LinkSender& s) { s.send(1); });
  a.iSocket.bind(up.tSocket);
  CHECK_THROWS_WITH(sc_core::sc_start(),
                    Catch::Contains("a ray message offered to the receiving I/O processor refused at address 1") &&
                        Catch::Contains("TLM_GENERIC_ERROR_RESPONSE"));
}
