// The differential test of the ray set-up listing (models/machine/ray_tracing_processor/c40/
// ray_setup.asm) against render::setup_ray, for the parallel view. The frame table is what the
// host computes once per frame: here by the C++'s own expressions (ray_software.cpp), so the
// listing and the C++ start from the same bits. Integer results: whether the ray hits and the
// increment bit for bit, the first point (Q11.12) within one unit of its last place (the listing
// multiplies by 1/d where the C++ divides: the entry point can move by a ULP, and its rounding to
// 1/4096 voxel with it).
#include <catch2/catch.hpp>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdio>
#include <random>
#include <set>

#include "machine/ray_tracing_processor/dsp_routines.hpp"
#include "rendering/ray_software.hpp"
#include "testbench/c40/c40_harness.hpp"

using namespace div2a;
using namespace div2a::c40;
using namespace div2a::c40::test;

namespace {

constexpr std::uint32_t kTable = kRam0, kRay = kRam0 + 0x40;

struct V3 {
  float x, y, z;
};
V3 operator*(V3 a, float s) { return {a.x * s, a.y * s, a.z * s}; }
float dot(V3 a, V3 b) { return a.x * b.x + a.y * b.y + a.z * b.z; }
V3 normalize(V3 a) { return a * (1.0f / std::sqrt(dot(a, a))); }
V3 cross(V3 a, V3 b) { return {a.y * b.z - a.z * b.y, a.z * b.x - a.x * b.z, a.x * b.y - a.y * b.x}; }

// The host's per-frame part of setup_ray, in the C++'s expressions.
void write_frame_table(Simulator& sim, const render::ViewParams& v, int clen) {
  const float pi = 3.14159265358979f;
  const float az = v.azimuth_deg * pi / 180.0f, el = v.elevation_deg * pi / 180.0f;
  const float c = 0.5f * static_cast<float>(clen - 1);
  const V3 towards_eye{std::cos(el) * std::cos(az), std::cos(el) * std::sin(az), std::sin(el)};
  const V3 forward = towards_eye * -1.0f;
  const V3 up0 = std::fabs(towards_eye.z) > 0.99f ? V3{0, 1, 0} : V3{0, 0, 1};
  const V3 right = normalize(cross(forward, up0));
  const V3 up = cross(right, forward);
  const float half = 0.8660254f * static_cast<float>(clen);
  auto put = [&](std::uint32_t i, float f) { sim.store_float(kTable + i, f); };
  if (v.perspective) {  // ray_setup_perspective.asm's table
    const float dist = v.eye_distance * 2.0f * half;
    const V3 origin{c + towards_eye.x * dist, c + towards_eye.y * dist, c + towards_eye.z * dist};
    put(0, 1.0f / static_cast<float>(v.width));
    put(1, 1.0f / static_cast<float>(v.height));
    put(2, half);
    put(3, c);
    const V3 vecs[3] = {right, up, origin};
    for (std::uint32_t k = 0; k < 3; ++k) {
      put(4 + 3 * k, vecs[k].x);
      put(5 + 3 * k, vecs[k].y);
      put(6 + 3 * k, vecs[k].z);
    }
    put(13, static_cast<float>(clen - 1));
    put(14, -1e30f);
    put(15, 1e30f);
    put(16, 4096.0f);
    put(17, v.step);
    put(18, 1e-12f);
    return;
  }
  const V3 te2 = towards_eye * (2.0f * half);
  const V3 inc = forward * v.step;
  put(0, 1.0f / static_cast<float>(v.width));
  put(1, 1.0f / static_cast<float>(v.height));
  put(2, half);
  put(3, c);
  const V3 vecs[4] = {right, up, te2, forward};
  for (std::uint32_t k = 0; k < 4; ++k) {
    put(4 + 3 * k, vecs[k].x);
    put(5 + 3 * k, vecs[k].y);
    put(6 + 3 * k, vecs[k].z);
  }
  const float d[3] = {forward.x, forward.y, forward.z};
  for (std::uint32_t a = 0; a < 3; ++a) put(16 + a, std::fabs(d[a]) < 1e-12f ? 0.0f : 1.0f / d[a]);
  put(19, static_cast<float>(clen - 1));
  put(20, -1e30f);
  put(21, 1e30f);
  const float incs[3] = {inc.x, inc.y, inc.z};
  for (std::uint32_t a = 0; a < 3; ++a)
    sim.word(kTable + 22 + a) =
        static_cast<std::uint32_t>(wrap_coord(static_cast<std::int64_t>(std::lround(incs[a] * kCoordOne))));
  put(25, 4096.0f);
}

// The bound on the first point, in units of its last place (1/4096 voxel). The listing's t
// differs from the C++'s by about a ULP (a multiply by 1/d against a division), and the entry point
// origin + d t adds terms of up to 2 half (about 440 voxels at clen 256), whose ULP (2^-15 there)
// is 1/8 unit: a few ULPs through the sum move the rounded point by a unit or two.
constexpr int kMaxUnits = 4;

struct View {
  render::ViewParams v;
  int clen;
};

std::vector<View> test_views(std::mt19937& rng, bool perspective) {
  std::uniform_real_distribution<float> angle(-180.0f, 180.0f), elevation(-89.0f, 89.0f);
  const int clens[3] = {64, 128, 256};
  const int sizes[4] = {32, 64, 100, 256};
  // The paper's view, axis-aligned ones (rays parallel to an axis take the side path), random.
  // Rays parallel to x need elevation +-90 and azimuth 90 (cos of a float angle is never 0, but
  // the product of two such cosines is below 1e-12).
  std::vector<std::pair<float, float>> angles = {{30, 20}, {0, 0}, {90, 0}, {0, 90}, {90, 90}, {45, 0}, {180, 35}, {90, -90}};
  for (int i = 0; i < 28; ++i) angles.emplace_back(angle(rng), elevation(rng));
  std::vector<View> out;
  for (std::size_t i = 0; i < angles.size(); ++i) {
    View w;
    w.v.perspective = perspective;
    w.v.eye_distance = perspective ? std::array<float, 4>{2.0f, 0.75f, 5.0f, 1.3f}[i % 4] : 2.0f;
    w.v.azimuth_deg = angles[i].first;
    w.v.elevation_deg = angles[i].second;
    w.clen = clens[i % 3];
    w.v.width = sizes[i % 4];
    w.v.height = sizes[(i + 1) % 4];
    // A perspective ray is parallel to an axis only when its image-plane point is on the axis
    // through the eye: u = 0 or w = 0, the middle pixel of an odd size, in the axis-aligned views.
    if (perspective && i < 8) w.v.width = w.v.height = 33;
    out.push_back(w);
  }
  return out;
}

struct Tally {
  bool ok = true;
  std::string why;
  int rays = 0, hits = 0, misses = 0, exact = 0, parallel_side = 0, worst = 0, worst_increment = 0;
  int parallel_axis[3] = {0, 0, 0};
  std::uint64_t hit_lo = ~0ull, hit_hi = 0, miss_lo = ~0ull, miss_hi = 0;
  // Hits by one and by two side paths (index: the axes the ray is parallel to).
  std::uint64_t side_hit_lo[3] = {~0ull, ~0ull, ~0ull}, side_hit_hi[3] = {0, 0, 0};
  AccessTally hit_access[3];  // fetches and data accesses of the hits by the axes they are parallel to
};

// `rays_per_view` random pixels of each view through the listing and render::setup_ray. A ray
// fails on a different hit, increment or a first point beyond kMaxUnits; the whole run also fails
// when fewer than 90 % of the first points are exact (a rounding defect hides within the bound).
Tally run_views(Simulator& sim, const Program& prog, const std::vector<View>& views, int rays_per_view, std::uint32_t seed) {
  Tally t;
  std::mt19937 rng(seed);
  try {
    for (const View& w : views) {
      write_frame_table(sim, w.v, w.clen);
      std::uniform_int_distribution<int> px(0, w.v.width - 1), py(0, w.v.height - 1);
      for (int i = 0; i < rays_per_view; ++i) {
        int x = px(rng), y = py(rng);
        // Odd sizes: the middle column and row often (the perspective view's axis-parallel rays).
        if (w.v.width % 2 == 1 && i % 4 == 0) x = w.v.width / 2;
        if (w.v.height % 2 == 1 && i % 4 == 1) y = w.v.height / 2;
        const render::Ray want = render::setup_ray(w.v, w.clen, x, y);
        sim.set_int(R0, x);
        sim.set_int(R1, y);
        sim.set_int(AR1, static_cast<std::int32_t>(kTable));
        sim.set_int(AR2, static_cast<std::int32_t>(kRay));
        const RunStats s = sim.run(prog.label(w.v.perspective ? "ray_setup_perspective" : "ray_setup"), 4000);
        const std::string where = "view " + std::to_string(w.v.azimuth_deg) + "/" + std::to_string(w.v.elevation_deg) +
                                  " pixel " + std::to_string(x) + "," + std::to_string(y);
        const bool got_hit = sim.word(kRay) != 0;
        ++t.rays;
        if (got_hit != want.hits) {
          t.ok = false;
          t.why = where + ": hit differs";
          return t;
        }
        bool side = false;
        int sides = 0;
        for (int a = 0; a < 3; ++a) {
          const bool p = sim.executions(prog.label(std::string("ray_parallel_") + "xyz"[a])) != 0;
          t.parallel_axis[a] += p ? 1 : 0;
          sides += p ? 1 : 0;
          side = side || p;
        }
        t.parallel_side += side ? 1 : 0;
        if (!want.hits) {
          ++t.misses;
          if (!side) {
            t.miss_lo = std::min(t.miss_lo, s.cycles);
            t.miss_hi = std::max(t.miss_hi, s.cycles);
          }
          continue;
        }
        ++t.hits;
        if (sides < 3) t.hit_access[sides].add(s);
        if (!side) {
          t.hit_lo = std::min(t.hit_lo, s.cycles);
          t.hit_hi = std::max(t.hit_hi, s.cycles);
        } else if (sides < 3) {
          t.side_hit_lo[sides] = std::min(t.side_hit_lo[sides], s.cycles);
          t.side_hit_hi[sides] = std::max(t.side_hit_hi[sides], s.cycles);
        }
        // The machine charges a side path for each axis the C++ finds the ray parallel to.
        if (sides != want.parallel_axes) {
          t.ok = false;
          t.why = where + ": " + std::to_string(sides) + " side paths, the C++ " + std::to_string(want.parallel_axes) +
                  " parallel axes";
          return t;
        }
        const std::int32_t want_first[3] = {want.first.x, want.first.y, want.first.z};
        const std::int32_t want_inc[3] = {want.increment.x, want.increment.y, want.increment.z};
        bool all_exact = true;
        for (std::uint32_t a = 0; a < 3; ++a) {
          const int diff = std::abs(static_cast<std::int32_t>(sim.word(kRay + 1 + a)) - want_first[a]);
          t.worst = std::max(t.worst, diff);
          all_exact = all_exact && diff == 0;
          const int inc_diff = std::abs(static_cast<std::int32_t>(sim.word(kRay + 4 + a)) - want_inc[a]);
          t.worst_increment = std::max(t.worst_increment, inc_diff);
          all_exact = all_exact && inc_diff == 0;
          // The parallel view's increment is the frame's, the same bits; the perspective view's is
          // each ray's direction, normalised by RSQRF and Newton where the C++ divides by sqrt.
          if (diff > kMaxUnits || inc_diff > (w.v.perspective ? 1 : 0)) {
            t.ok = false;
            t.why = where + ": axis " + std::to_string(a) + " first point " + std::to_string(diff) + " units off, increment " +
                    std::to_string(inc_diff);
            return t;
          }
        }
        t.exact += all_exact ? 1 : 0;
      }
    }
  } catch (const std::exception& e) {
    t.ok = false;
    t.why = e.what();
    return t;
  }
  if (t.exact < t.hits * 9 / 10) {
    t.ok = false;
    t.why = "only " + std::to_string(t.exact) + " of " + std::to_string(t.hits) + " first points exact";
  }
  return t;
}

void differential(bool perspective) {
  const std::string name = perspective ? "ray_setup_perspective" : "ray_setup";
  const Program prog = load_program(listing_dir() + "/" + name + ".words");
  Simulator sim = make_simulator();
  sim.load(prog);
  std::mt19937 rng(17);
  const auto views = test_views(rng, perspective);
#if defined(__SANITIZE_ADDRESS__)
  constexpr int kRaysPerView = 150;
#else
  constexpr int kRaysPerView = 700;
#endif
  const Tally t = run_views(sim, prog, views, kRaysPerView, 17);
  INFO(t.why);
  REQUIRE(t.ok);
  std::printf(
      "c40 %s differential: %d rays in %zu views, %d hit (%d exact: first point and increment), %d miss, "
      "%d by an axis-parallel side path; worst %d units (bound %d), increment worst %d\n",
      name.c_str(), t.rays, views.size(), t.hits, t.exact, t.misses, t.parallel_side, t.worst, kMaxUnits, t.worst_increment);
  std::printf("  %s side paths by axis: x %d, y %d, z %d\n", name.c_str(), t.parallel_axis[0], t.parallel_axis[1],
              t.parallel_axis[2]);
  std::printf("  %s hits %llu..%llu cycles, misses %llu..%llu cycles (with RETS)\n", name.c_str(),
              static_cast<unsigned long long>(t.hit_lo), static_cast<unsigned long long>(t.hit_hi),
              static_cast<unsigned long long>(t.miss_lo), static_cast<unsigned long long>(t.miss_hi));
  CHECK(t.hits > t.rays / 4);
  CHECK(t.misses > t.rays / 20);
  CHECK(t.parallel_side > 0);
  CHECK(t.hit_lo == t.hit_hi);
  CHECK(t.miss_lo == t.miss_hi);
  // The figures the machine charges (dsp_routines.hpp) are these counts.
  const int hit =
      static_cast<int>(perspective ? machine::DspPath::RaySetupPerspectiveHit : machine::DspPath::RaySetupParallelHit);
  CHECK(t.hit_lo == static_cast<std::uint64_t>(machine::info(static_cast<machine::DspPath>(hit)).counted));
  for (int k = 1; k <= 2; ++k) {
    INFO(k << " axes parallel");
    std::printf("  %s hits parallel to %d axes %llu..%llu cycles\n", name.c_str(), k,
                static_cast<unsigned long long>(t.side_hit_lo[k]), static_cast<unsigned long long>(t.side_hit_hi[k]));
    CHECK(t.side_hit_lo[k] == t.side_hit_hi[k]);
    CHECK(t.side_hit_lo[k] == static_cast<std::uint64_t>(machine::info(static_cast<machine::DspPath>(hit + k)).counted));
  }
  // And what wait states would apply to: each hit path's fetches and data accesses, one figure each.
  for (int k = 0; k <= 2; ++k) {
    INFO(k << " axes parallel: fetches and data accesses");
    const machine::DspPathInfo& in = machine::info(static_cast<machine::DspPath>(hit + k));
    CHECK_FALSE(t.hit_access[k].varied);
    CHECK(t.hit_access[k].fetches == static_cast<std::uint64_t>(in.fetches));
    CHECK(t.hit_access[k].data_accesses == static_cast<std::uint64_t>(in.data_accesses));
  }
}

// Instructions whose loss no ray can show, each named by its label and offset in the listing:
//  - the clamps of the entry point to [0, hi] (ray_clamp_a: its compare with 0, the LDFLT, the
//    LDFGT): they guard against rounding only; a hit's entry point is on the box up to a few ULPs,
//    which its rounding to 1/4096 voxel absorbs (the listings keep them, as the C++ does);
//  - perspective only: the test that the ray is parallel to x (ray_check_x: ABSF, CMPF, BLTD)
//    and the side paths' range checks (ray_parallel_a + 1, + 2 and + 4). A perspective ray is parallel
//    to an axis only through the eye at the grid's centre, so the eye is inside the slab; there the
//    reciprocal of 0 (the largest float, then infinite after the Newton step) gives t = -inf and
//    +inf, which leave t0 and t1 as they are: without the test the result is the same.
std::set<std::uint32_t> unobservable(const Program& prog, bool perspective) {
  std::set<std::uint32_t> out;
  for (const char* a : {"x", "y", "z"}) {
    const std::uint32_t c = prog.label(std::string("ray_clamp_") + a);
    out.insert({c, c + 1, c + 3});
    if (perspective) {
      const std::uint32_t side = prog.label(std::string("ray_parallel_") + a);
      out.insert({side + 1, side + 2, side + 4});
    }
  }
  if (perspective) {
    const std::uint32_t x = prog.label("ray_check_x");
    out.insert({x, x + 1, x + 2});
  }
  return out;
}

void mutants(bool perspective) {
  const std::string name = perspective ? "ray_setup_perspective" : "ray_setup";
  const Program prog = load_program(listing_dir() + "/" + name + ".words");
  std::mt19937 rng(23);
  const auto views = test_views(rng, perspective);
  const auto skip = unobservable(prog, perspective);
  int survivors = 0, tried = 0;
#if defined(__SANITIZE_ADDRESS__)
  constexpr std::uint32_t kStride = 4;  // the instrumented build drops every fourth instruction only
#else
  constexpr std::uint32_t kStride = 1;
#endif
  for (const auto& [address, word] : prog.words) {
    if (word == 0x78800000u || word == 0x0c800000u || skip.count(address)) continue;  // RETSU, NOP, the named ones
    if (address % kStride != 0) continue;
    Simulator sim = make_simulator();
    sim.load(prog);
    sim.word(address) = 0x0c800000u;  // NOP
    const bool detected = !run_views(sim, prog, views, 40, 23).ok;
    INFO("instruction at " << address << ": " << prog.objdump_text.at(address));
    CHECK(detected);
    survivors += detected ? 0 : 1;
    ++tried;
  }
  std::printf("c40 %s: %d instructions dropped one at a time, %d caught, %zu named as unobservable\n", name.c_str(), tried,
              tried - survivors, skip.size());
  CHECK(survivors == 0);
}

}  // namespace

TEST_CASE("ray set-up listing against the C++ for the parallel view", "[c40][differential]") { differential(false); }
TEST_CASE("ray set-up listing against the C++ for the perspective view", "[c40][differential]") { differential(true); }
TEST_CASE("any one instruction of ray_setup.asm dropped fails the differential test", "[c40][differential]") { mutants(false); }
TEST_CASE("any one instruction of ray_setup_perspective.asm dropped fails the differential test", "[c40][differential]") {
  mutants(true);
}
