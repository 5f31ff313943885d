// The whole machine against the golden renderer: the same frame bit for bit, every pixel once,
// every ray started also finished.
#include <catch2/catch.hpp>

#include "golden/golden_renderer.hpp"
#include "machine/div2a_machine.hpp"
#include "testbench/vp_harness.hpp"
#include "volume/generators.hpp"

using namespace div2a;

namespace {
struct FrameCase {
  int clen, p, ilv, pixels;
  bool perspective, previewing, early;
};
void check_frame(const Volume& vol, const FrameCase& c) {
  machine::MachineParams mp;
  mp.vp.memory.clen = c.clen;
  mp.vp.memory.p = c.p;
  mp.vp.memory.ilv = c.ilv;
  mp.render.view.width = mp.render.view.height = c.pixels;
  mp.render.view.perspective = c.perspective;
  mp.render.previewing = c.previewing;
  mp.render.early_termination = c.early;
  mp.render.lut = render::default_lut();
  mp.checks.protocol = true;  // every binding through a base-protocol checker: a broken rule fails the frame
  golden::RenderStats gs;
  const Image want = golden::render(vol, mp.render, &gs);
  vptest::fresh_simcontext();
  machine::Div2aMachine m("div2a", mp, vol);
  const Image got = m.render_frame();
  const machine::FrameStats& s = m.stats();
  INFO("p " << c.p << " ilv " << c.ilv << (c.perspective ? " perspective" : " parallel") << (c.previewing ? " previewing" : "")
            << (c.early ? " early termination" : ""));
  CHECK(s.rays_started == gs.rays);
  CHECK(s.rays_finished == s.rays_started);
  CHECK(s.background == gs.background);
  CHECK(s.rays_started + s.background == s.pixels);
  CHECK(s.pixels_written_twice == 0);
  CHECK(s.messages_received == s.messages);  // no ray message lost or duplicated
  REQUIRE(got.rgba.size() == want.rgba.size());
  std::size_t differ = 0;
  for (std::size_t i = 0; i < want.rgba.size(); ++i) differ += got.rgba[i] != want.rgba[i];
  CHECK(differ == 0);
}
}  // namespace

TEST_CASE("machine frame equals the golden frame bit for bit, p 1 to 16", "[machine]") {
  const Volume head = make_head_phantom(64);
  for (int p : {1, 2, 4, 8, 16}) check_frame(head, {64, p, 1, 32, false, true, true});
}

TEST_CASE("machine frame equals the golden frame with interleaving, views and speed-ups", "[machine]") {
  const Volume head = make_head_phantom(64);
  check_frame(head, {64, 2, 2, 32, false, true, true});
  check_frame(head, {64, 4, 4, 32, true, true, true});
  check_frame(head, {64, 4, 2, 32, true, false, false});
  check_frame(head, {64, 8, 1, 32, false, false, true});
  check_frame(make_sphere_volume(32), {32, 2, 1, 24, true, true, false});
  check_frame(head, {64, 16, 1, 24, true, true, true});
  check_frame(head, {64, 8, 2, 24, false, true, true});
  check_frame(head, {64, 1, 4, 24, true, false, true});
  check_frame(head, {64, 2, 4, 24, false, true, false});
  check_frame(make_marschner_lobb(64), {64, 4, 2, 24, true, true, true});
}

TEST_CASE("machine parameters out of range are refused with the key", "[machine]") {
  const Volume head = make_head_phantom(32);
  machine::MachineParams mp;
  mp.vp.memory.clen = 32;
  mp.vp.memory.p = 2;
  mp.link.buffer_messages = -1;
  vptest::fresh_simcontext();
  CHECK_THROWS_WITH(machine::Div2aMachine("m", mp, head), Catch::StartsWith("link.buffer_messages: must be from 0"));
  mp.link.buffer_messages = 4;
  mp.bus.width_bytes = 0;
  vptest::fresh_simcontext();
  CHECK_THROWS_WITH(machine::Div2aMachine("m", mp, head), Catch::StartsWith("bus.width_bytes:"));
  mp.bus.width_bytes = 4;
  mp.vp.memory.clen = 64;
  vptest::fresh_simcontext();
  CHECK_THROWS_WITH(machine::Div2aMachine("m", mp, head), "clen: must equal the volume's edge 32 (got 64)");
}

TEST_CASE("tiny link buffers hold senders back without changing the frame", "[machine]") {
  const Volume head = make_head_phantom(64);
  machine::MachineParams mp;
  mp.vp.memory.clen = 64;
  mp.vp.memory.p = 8;
  mp.render.view.width = mp.render.view.height = 32;
  mp.render.lut = render::default_lut();
  mp.link.buffer_messages = 1;
  mp.link.bytes_per_second = 2e6;  // a slow ring, so that buffers fill
  const Image want = golden::render(head, mp.render);
  vptest::fresh_simcontext();
  machine::Div2aMachine m("div2a", mp, head);
  const Image got = m.render_frame();
  std::uint64_t stalls = 0;
  for (int i = 0; i < 8; ++i) stalls += m.link(i).direction(0).stalls + m.link(i).direction(1).stalls;
  CHECK(stalls > 0);
  CHECK(m.stats().rays_finished == m.stats().rays_started);
  CHECK(m.stats().messages_received == m.stats().messages);
  CHECK(got.rgba == want.rgba);
}

TEST_CASE("skipping idle cycles and charging empty polls at once change neither the frame nor its timing", "[machine]") {
  const Volume head = make_head_phantom(64);
  machine::MachineParams mp;
  mp.vp.memory.clen = 64;
  mp.vp.memory.p = 4;
  mp.render.view.width = mp.render.view.height = 24;
  mp.render.lut = render::default_lut();
  // The paper's FIFOs, and a one-entry result FIFO that makes the pipeline hold between reads; one
  // ray in flight (the paper's software) and four, read by polling and by interrupt (the DSP's
  // poll lookahead and its waits for several rays' records).
  struct Case {
    int depth, in_flight;
    machine::ResultReading reading;
  };
  for (const Case& c : {Case{kResultFifoDepth, 1, machine::ResultReading::Polling}, Case{1, 1, machine::ResultReading::Polling},
                        Case{kResultFifoDepth, 4, machine::ResultReading::Polling}, Case{1, 4, machine::ResultReading::Polling},
                        Case{kResultFifoDepth, 4, machine::ResultReading::Interrupt}}) {
    mp.vp.result_fifo_depth = c.depth;
    mp.dsp.rays_in_flight = c.in_flight;
    mp.dsp.result_reading = c.reading;
    // Interrupts: a DSP four times the C40, which waits for its records (the C40 itself, its
    // counted dispatch loop included, reads them slower than this voxel processor writes them).
    mp.dsp.speed_factor = c.reading == machine::ResultReading::Interrupt ? 4 : 1;
    std::vector<Image> images;
    std::vector<double> frame_ms, dsp_ms;
    std::vector<std::vector<std::uint64_t>> vp_counts;
    // 0: every cycle stepped, every poll a port access; 1: idle cycles skipped; 2: and empty polls charged at once.
    for (int mode : {0, 1, 2}) {
      vptest::fresh_simcontext();
      machine::Div2aMachine m("div2a", mp, head);
      m.set_idle_skip(mode >= 1);
      m.set_fast_polls(mode == 2);
      images.push_back(m.render_frame());
      if (c.in_flight > 1) CHECK(m.image_processor(0).stats().in_flight_peak > 1);  // several rays did overlap
      if (c.reading == machine::ResultReading::Interrupt) CHECK(m.image_processor(0).stats().interrupts > 0);
      frame_ms.push_back(m.stats().frame_time.to_seconds() * 1e3);
      dsp_ms.push_back(m.image_processor(0).stats().dsp_busy.to_seconds() * 1e3 +
                       1e3 * m.image_processor(0).stats().dsp_polling.to_seconds());
      std::vector<std::uint64_t> counts;  // every counter of every voxel processor
      for (const vp::VoxelProcessorStats& v : m.stats().vp) {
        counts.insert(counts.end(), {v.issuing, v.within_instruction, v.structural_hazard, v.result_fifo_full,
                                     v.instruction_fifo_empty, v.records});
        counts.insert(counts.end(), v.instruction_fifo_fill.begin(), v.instruction_fifo_fill.end());
        counts.insert(counts.end(), v.result_fifo_fill.begin(), v.result_fifo_fill.end());
        counts.insert(counts.end(), v.instructions.begin(), v.instructions.end());
      }
      vp_counts.push_back(counts);
    }
    INFO("result FIFO depth " << c.depth << ", " << c.in_flight << " in flight, reading " << static_cast<int>(c.reading));
    for (int mode : {1, 2}) {
      INFO("mode " << mode);
      CHECK(images[0].rgba == images[static_cast<std::size_t>(mode)].rgba);
      CHECK(frame_ms[0] == frame_ms[static_cast<std::size_t>(mode)]);
      CHECK(dsp_ms[0] == dsp_ms[static_cast<std::size_t>(mode)]);
      CHECK(vp_counts[0] == vp_counts[static_cast<std::size_t>(mode)]);
    }
  }
}
