// The differential test of the message listing (models/machine/ray_tracing_processor/c40/
// message.asm) against the C++ it is written from: render::advance, render::inside_cube and
// render::owner, and the 12-word layout of machine::encode (models/machine/ray_message.hpp: words
// 0-2 the point, 3-5 the increment, 6-9 RGBA, 10 the pixel, 11 flags: bit 0 previewing, bit 1
// terminated, bits 8-15 destination, 16-23 links crossed, 24-31 sender). Integer results: bit for
// bit. A planted defect (any one instruction turned into a NOP) must make it fail.
#include <catch2/catch.hpp>

#include <cstdio>
#include <random>

#include "machine/ray_tracing_processor/dsp_routines.hpp"
#include "rendering/ray_software.hpp"
#include "testbench/c40/c40_harness.hpp"

using namespace div2a;
using namespace div2a::c40;
using namespace div2a::c40::test;

namespace {

constexpr std::uint32_t kSegment = kRam0, kGeometry = kRam0 + 0x20, kMessage = kRam0 + 0x40;

struct Geometry {
  int clen, sclen, p;
};

void write_geometry(Simulator& sim, const Geometry& g, int index) {
  int log2_sclen = 0;
  while ((1 << log2_sclen) < g.sclen) ++log2_sclen;
  REQUIRE((1 << log2_sclen) == g.sclen);
  sim.word(kGeometry + 0) = static_cast<std::uint32_t>(g.clen);
  sim.word(kGeometry + 1) = static_cast<std::uint32_t>(-(kCoordFracBits + log2_sclen));
  sim.word(kGeometry + 2) = static_cast<std::uint32_t>(g.p - 1);
  sim.word(kGeometry + 3) = static_cast<std::uint32_t>(index);
}

struct Segment {
  FixedPoint3 first, increment;
  float rgba[4];
  std::uint32_t pixel, flags, k;
  int index;
};

Segment random_segment(std::mt19937& rng, const Geometry& g) {
  std::uniform_int_distribution<int> pct(0, 99), k_small(0, 64), k_any(0, 65535), proc(0, g.p - 1);
  std::uniform_int_distribution<std::int32_t> near(-2 * kCoordOne, (g.clen + 2) * kCoordOne), step(-kCoordOne, kCoordOne),
      any(-(1 << 22), (1 << 22) - 1);
  std::uniform_real_distribution<float> unit(0.0f, 1.0f);
  Segment s;
  const bool wild = pct(rng) < 10;  // anywhere in 23 bits: the wrap-around of the adders
  auto c = [&](auto& d) { return wild ? any(rng) : d(rng); };
  s.first = FixedPoint3{c(near), c(near), c(near)};
  s.increment = FixedPoint3{c(step), c(step), c(step)};
  for (float& f : s.rgba) f = unit(rng);
  s.pixel = static_cast<std::uint32_t>(rng() & 0xffff);
  s.flags = static_cast<std::uint32_t>(rng());  // the flag word it came in: old routing bits above bit 1
  s.k = static_cast<std::uint32_t>(wild ? k_any(rng) : k_small(rng));
  s.index = proc(rng);
  return s;
}

struct Outcome {
  bool ok = true;
  int path = 0;  // 0 leaves, 1 to the ring, 2 own subcube
  std::uint64_t cycles = 0;
  RunStats stats;
  std::string why;
};

Outcome run_segment(Simulator& sim, const Program& prog, const Segment& s, const Geometry& g) {
  Outcome o;
  write_geometry(sim, g, s.index);
  const std::int32_t ints[6] = {s.first.x, s.first.y, s.first.z, s.increment.x, s.increment.y, s.increment.z};
  for (std::uint32_t i = 0; i < 6; ++i) sim.word(kSegment + i) = static_cast<std::uint32_t>(ints[i]);
  for (std::uint32_t i = 0; i < 4; ++i) sim.store_float(kSegment + 6 + i, s.rgba[i]);
  sim.word(kSegment + 10) = s.pixel;
  sim.word(kSegment + 11) = s.flags;
  for (std::uint32_t i = 0; i < 12; ++i) sim.word(kMessage + i) = 0xdeadbeefu;
  // The C++.
  const FixedPoint3 next = render::advance(s.first, s.increment, s.k);
  const bool inside = render::inside_cube(next, g.clen);
  const int dest = inside ? render::owner(next, g.sclen, g.p) : -1;
  const int want_path = !inside ? 0 : (dest == s.index ? 2 : 1);
  try {
    sim.set_int(AR0, static_cast<std::int32_t>(kSegment));
    sim.set_int(AR1, static_cast<std::int32_t>(kGeometry));
    sim.set_int(AR2, static_cast<std::int32_t>(kMessage));
    sim.set_int(R0, static_cast<std::int32_t>(s.k));
    o.stats = sim.run(prog.label("message"), 2000);
    o.cycles = o.stats.cycles;
    o.path = sim.get_int(R1);
  } catch (const std::exception& e) {
    o.ok = false;
    o.why = e.what();
    return o;
  }
  if (o.path != want_path) {
    o.ok = false;
    o.why = "path " + std::to_string(o.path) + " against the C++'s " + std::to_string(want_path);
    return o;
  }
  if (!inside) return o;
  const std::uint32_t want[12] = {
      static_cast<std::uint32_t>(next.x),
      static_cast<std::uint32_t>(next.y),
      static_cast<std::uint32_t>(next.z),
      static_cast<std::uint32_t>(s.increment.x),
      static_cast<std::uint32_t>(s.increment.y),
      static_cast<std::uint32_t>(s.increment.z),
      0,
      0,
      0,
      0,
      s.pixel,
      (s.flags & 3u) | static_cast<std::uint32_t>(dest) << 8 | static_cast<std::uint32_t>(s.index) << 24};
  for (std::uint32_t i = 0; i < 12; ++i) {
    const bool same = (i >= 6 && i <= 9) ? sim.load_float(kMessage + i) == s.rgba[i - 6] : sim.word(kMessage + i) == want[i];
    if (!same) {
      o.ok = false;
      o.why = "word " + std::to_string(i) + " differs";
      return o;
    }
  }
  return o;
}

const Geometry kGeometries[] = {{256, 16, 16}, {128, 8, 8}, {512, 32, 16}, {64, 16, 4}, {32, 32, 1}};

}  // namespace

TEST_CASE("message listing against the C++ on random segments", "[c40][differential]") {
  const Program prog = load_program(listing_dir() + "/message.words");
  Simulator sim = make_simulator();
  sim.load(prog);
  std::mt19937 rng(31);
#if defined(__SANITIZE_ADDRESS__)
  constexpr int kPerGeometry = 4000;
#else
  constexpr int kPerGeometry = 20000;
#endif
  int count[3] = {0, 0, 0};
  std::uint64_t lo[3] = {~0ull, ~0ull, ~0ull}, hi[3] = {0, 0, 0};
  AccessTally tally[3];
  for (const Geometry& g : kGeometries) {
    for (int i = 0; i < kPerGeometry; ++i) {
      const Segment s = random_segment(rng, g);
      const Outcome o = run_segment(sim, prog, s, g);
      INFO("clen " << g.clen << " sample " << i << ": " << o.why);
      REQUIRE(o.ok);
      ++count[o.path];
      lo[o.path] = std::min(lo[o.path], o.cycles);
      hi[o.path] = std::max(hi[o.path], o.cycles);
      tally[o.path].add(o.stats);
    }
  }
  const char* names[3] = {"leaves", "to the ring", "own subcube"};
  std::printf("c40 message differential: %d segments\n", kPerGeometry * 5);
  for (int p = 0; p < 3; ++p) {
    std::printf("  message %-12s %6d segments, %llu..%llu cycles (with RETS)\n", names[p], count[p],
                static_cast<unsigned long long>(lo[p]), static_cast<unsigned long long>(hi[p]));
    CHECK(count[p] > 100);
    CHECK(lo[p] == hi[p]);
  }
  // The figures the machine charges (dsp_routines.hpp).
  CHECK(lo[0] == static_cast<std::uint64_t>(machine::info(machine::DspPath::MessageLeaves).counted));
  CHECK(lo[1] == static_cast<std::uint64_t>(machine::info(machine::DspPath::MessageToRing).counted));
  CHECK(lo[2] == static_cast<std::uint64_t>(machine::info(machine::DspPath::MessageOwnSubcube).counted));
  // And what wait states would apply to: each path's fetches and data accesses, one figure each.
  const machine::DspPath charged[3] = {machine::DspPath::MessageLeaves, machine::DspPath::MessageToRing,
                                       machine::DspPath::MessageOwnSubcube};
  for (int p = 0; p < 3; ++p) {
    INFO("message " << names[p]);
    CHECK_FALSE(tally[p].varied);
    CHECK(tally[p].fetches == static_cast<std::uint64_t>(machine::info(charged[p]).fetches));
    CHECK(tally[p].data_accesses == static_cast<std::uint64_t>(machine::info(charged[p]).data_accesses));
  }
}

TEST_CASE("any one instruction of message.asm dropped fails the differential test", "[c40][differential]") {
  const Program prog = load_program(listing_dir() + "/message.words");
  std::mt19937 rng(5);
  std::vector<std::pair<Segment, Geometry>> samples;
  for (int i = 0; i < 3000; ++i) {
    const Geometry& g = kGeometries[i % 5];
    samples.emplace_back(random_segment(rng, g), g);
  }
  int survivors = 0;
  for (const auto& [address, word] : prog.words) {
    if (word == 0x78800000u || word == 0x0c800000u) continue;  // RETSU; a NOP is its own mutant
    Simulator sim = make_simulator();
    sim.load(prog);
    sim.word(address) = 0x0c800000u;  // NOP
    bool detected = false;
    for (const auto& [s, g] : samples)
      if (!run_segment(sim, prog, s, g).ok) {
        detected = true;
        break;
      }
    INFO("instruction at " << address << ": " << prog.objdump_text.at(address));
    CHECK(detected);
    survivors += detected ? 0 : 1;
  }
  CHECK(survivors == 0);
}
