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
  mp.memory.clen = c.clen;
  mp.memory.p = c.p;
  mp.memory.ilv = c.ilv;
  mp.render.view.width = mp.render.view.height = c.pixels;
  mp.render.view.perspective = c.perspective;
  mp.render.previewing = c.previewing;
  mp.render.early_termination = c.early;
  mp.render.lut = render::default_lut();
  golden::RenderStats gs;
  const Image want = golden::render(vol, mp.render, &gs);
  vptest::fresh_simcontext();
  machine::Div2aMachine m("div2a", mp, vol);
  const Image got = m.render_frame();
  const machine::FrameStats& s = m.stats();
  INFO("p " << c.p << " ilv " << c.ilv << (c.perspective ? " perspective" : " parallel")
            << (c.previewing ? " previewing" : "") << (c.early ? " early termination" : ""));
  CHECK(s.rays_started == gs.rays);
  CHECK(s.rays_finished == s.rays_started);
  CHECK(s.background == gs.background);
  CHECK(s.rays_started + s.background == s.pixels);
  CHECK(s.pixels_written_twice == 0);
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
}
