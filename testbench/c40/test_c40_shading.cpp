// The differential test of the shading and compositing listings (models/machine/
// ray_tracing_processor/c40/shade.asm, composite.asm) against the C++ software they are written
// from (render::shade_and_composite): on random records and rays, the listing run on the
// simulator takes the same path and gives the same ray within the stated bound, and each path's
// cycles are reported. A planted defect (any one instruction of shade.asm turned into a NOP)
// must make it fail.
#include <catch2/catch.hpp>

#include <cmath>
#include <cstdio>
#include <map>
#include <random>

#include "machine/ray_tracing_processor/dsp_routines.hpp"
#include "rendering/ray_software.hpp"
#include "testbench/c40/shading_harness.hpp"

using namespace div2a;
using namespace div2a::c40;
using namespace div2a::c40::test;

namespace {

enum class Path { Transparent, Unlit, Diffuse, Specular };
const char* path_name(Path p) {
  switch (p) {
    case Path::Transparent:
      return "transparent";
    case Path::Unlit:
      return "unlit";
    case Path::Diffuse:
      return "diffuse only";
    default:
      return "specular";
  }
}

// The path the C++ takes, from its own expressions (ray_software.cpp): alpha <= 0 returns early,
// ndotl > 0 lights the point, and the specular term is non-zero only with a highlight.
Path reference_path(const ResultRecord& rec, const render::RenderParams& p, float& ndotl) {
  const float n[3] = {rec.normal[0] / 32767.0f, rec.normal[1] / 32767.0f, rec.normal[2] / 32767.0f};
  const auto& l = p.shading.light;
  ndotl = -(n[0] * l[0] + n[1] * l[1] + n[2] * l[2]);
  if (static_cast<float>(rec.lut.opacity) / 255.0f <= 0.0f) return Path::Transparent;
  if (!(ndotl > 0)) return Path::Unlit;
  return rec.lut.highlight == 0 ? Path::Diffuse : Path::Specular;
}

Path listing_path(const Simulator& sim, const Program& shade) {
  if (sim.executions(shade.label("shade_transparent"))) return Path::Transparent;
  if (sim.executions(shade.label("shade_unlit"))) return Path::Unlit;
  if (sim.executions(shade.label("shade_specular"))) return Path::Specular;
  return Path::Diffuse;
}

// Distance in units in the last place of the reference, with values below 2^-8 measured in the
// ULPs of 2^-8 (an absolute bound of 2^-31 there: colours are stored as 8 or 16 bits).
double ulps(float got, float want) {
  const float scale = std::max(std::fabs(want), 1.0f / 256.0f);
  int e = 0;
  std::frexp(scale, &e);
  const double ulp = std::ldexp(1.0, e - 24);
  return std::fabs(static_cast<double>(got) - static_cast<double>(want)) / ulp;
}

struct Sample {
  ResultRecord rec;
  render::RayState ray;
};

Sample random_sample(std::mt19937& rng) {
  std::uniform_int_distribution<int> byte(0, 255), normal(-32767, 32767), length(0, 1200), pct(0, 99);
  std::uniform_real_distribution<float> unit(0.0f, 1.0f), opacity(0.0f, 0.94f);
  Sample s;
  s.rec.value = static_cast<VoxelValue>(byte(rng) * 16);
  for (auto& n : s.rec.normal) n = static_cast<std::int16_t>(normal(rng));
  s.rec.length = static_cast<std::uint16_t>(length(rng));
  s.rec.lut = LutEntry{static_cast<std::uint8_t>(byte(rng)), static_cast<std::uint8_t>(byte(rng)),
                       static_cast<std::uint8_t>(byte(rng)), static_cast<std::uint8_t>(pct(rng) < 15 ? 0 : byte(rng)),
                       static_cast<std::uint8_t>(pct(rng) < 30 ? 0 : byte(rng))};
  s.ray.r = unit(rng);
  s.ray.g = unit(rng);
  s.ray.b = unit(rng);
  s.ray.a = opacity(rng);
  return s;
}

// The bounds: the listing multiplies by 1/255 and -l/32767 where the C++ divides (about half a
// ULP each, a few ULP through the sums); on the specular path the power n.l^16 multiplies the
// difference in n.l by 16 (d(x^16) = 16 x^15 dx), and the squarings differ from std::pow.
double ulp_bound(Path p) { return p == Path::Specular ? 128 : 8; }

struct Outcome {
  bool ok = true;
  Path path = Path::Transparent;
  std::uint64_t shade_cycles = 0, composite_cycles = 0;
  RunStats shade_stats, composite_stats;
  double max_ulps = 0;
  std::string why;
};

// One sample through the listings on `sim` (table written, programs loaded) and through the C++.
Outcome run_sample(Simulator& sim, const Program& shade, const Program& composite, std::uint32_t composite_base, const Sample& s,
                   const render::RenderParams& params) {
  Outcome o;
  put_point(sim, s.rec, s.ray);
  render::RayState want = s.ray;
  render::shade_and_composite(want, s.rec, params);
  float ndotl = 0;
  const Path ref = reference_path(s.rec, params, ndotl);
  try {
    sim.set_int(AR0, static_cast<std::int32_t>(kRecord));
    sim.set_int(AR1, static_cast<std::int32_t>(kTable));
    sim.set_int(AR2, static_cast<std::int32_t>(kOut));
    o.shade_stats = sim.run(shade.label("shade"), 2000);
    o.shade_cycles = o.shade_stats.cycles;
    o.path = listing_path(sim, shade);
    if (o.path != ref) {
      o.ok = false;
      o.why = std::string("path ") + path_name(o.path) + " against the C++'s " + path_name(ref) + " (ndotl " +
              std::to_string(ndotl) + ")";
      return o;
    }
    if (o.path != Path::Transparent) {
      sim.set_int(AR2, static_cast<std::int32_t>(kOut));
      sim.set_int(AR3, static_cast<std::int32_t>(kRay));
      o.composite_stats = sim.run(composite_base + composite.label("composite"), 2000);
      o.composite_cycles = o.composite_stats.cycles;
    }
  } catch (const std::exception& e) {
    o.ok = false;
    o.why = e.what();
    return o;
  }
  const float got[4] = {sim.load_float(kRay), sim.load_float(kRay + 1), sim.load_float(kRay + 2), sim.load_float(kRay + 3)};
  const float exp[4] = {want.r, want.g, want.b, want.a};
  for (int c = 0; c < 4; ++c) o.max_ulps = std::max(o.max_ulps, ulps(got[c], exp[c]));
  const bool terminated = sim.word(kRay + 4) != 0;
  if (o.max_ulps > ulp_bound(o.path)) {
    o.ok = false;
    o.why = "colour or opacity " + std::to_string(o.max_ulps) + " ULP from the C++";
  } else if (terminated != want.terminated) {
    o.ok = false;
    o.why = "termination differs";
  }
  return o;
}

}  // namespace

TEST_CASE("shading and compositing listings against the C++ on random points", "[c40][differential]") {
  const Listings l;
  Simulator sim = make_simulator();
  l.load(sim);
  render::RenderParams params;
  params.lut = render::default_lut();
  write_table(sim, params);
  std::mt19937 rng(2024);
#if defined(__SANITIZE_ADDRESS__)
  constexpr int kSamples = 20000;  // the instrumented build runs the same code, about 6 times slower
#else
  constexpr int kSamples = 100000;
#endif
  std::map<Path, int> count;
  std::map<Path, std::pair<std::uint64_t, std::uint64_t>> cycles;  // min, max shade cycles
  std::uint64_t composite_min = ~0ull, composite_max = 0;
  std::map<Path, double> worst;
  std::map<Path, AccessTally> tally;
  AccessTally composite_tally;
  int terminated = 0;
  for (int i = 0; i < kSamples; ++i) {
    const Sample s = random_sample(rng);
    const Outcome o = run_sample(sim, l.shade, l.composite, l.composite_base, s, params);
    INFO("sample " << i << ": " << o.why);
    REQUIRE(o.ok);
    ++count[o.path];
    auto& c = cycles.try_emplace(o.path, ~0ull, 0ull).first->second;
    c.first = std::min(c.first, o.shade_cycles);
    c.second = std::max(c.second, o.shade_cycles);
    tally[o.path].add(o.shade_stats);
    if (o.path != Path::Transparent) {
      composite_tally.add(o.composite_stats);
      composite_min = std::min(composite_min, o.composite_cycles);
      composite_max = std::max(composite_max, o.composite_cycles);
      terminated += sim.word(kRay + 4) != 0;
    }
    worst[o.path] = std::max(worst[o.path], o.max_ulps);
  }
  // Every path taken often enough to count, and the termination test both ways.
  for (Path p : {Path::Transparent, Path::Unlit, Path::Diffuse, Path::Specular}) CHECK(count[p] > kSamples / 50);
  CHECK(terminated > 100);
  CHECK(terminated < kSamples / 2);
  std::printf("c40 differential: %d samples\n", kSamples);
  for (const auto& [p, c] : cycles)
    std::printf("  shade %-12s %6d samples, %llu..%llu cycles (with RETS), worst %.1f ULP (bound %.0f)\n", path_name(p), count[p],
                static_cast<unsigned long long>(c.first), static_cast<unsigned long long>(c.second), worst[p], ulp_bound(p));
  std::printf("  composite %llu..%llu cycles (with RETS)\n", static_cast<unsigned long long>(composite_min),
              static_cast<unsigned long long>(composite_max));
  // Each path's cycles are one figure: no data-dependent loop in these routines.
  for (const auto& [p, c] : cycles) CHECK(c.first == c.second);
  CHECK(composite_min == composite_max);
  // The figures the machine charges (dsp_routines.hpp).
  const std::map<Path, machine::DspPath> charged = {{Path::Transparent, machine::DspPath::ShadeTransparent},
                                                    {Path::Unlit, machine::DspPath::ShadeUnlit},
                                                    {Path::Diffuse, machine::DspPath::ShadeDiffuse},
                                                    {Path::Specular, machine::DspPath::ShadeSpecular}};
  for (const auto& [p, c] : cycles) CHECK(c.first == static_cast<std::uint64_t>(machine::info(charged.at(p)).counted));
  CHECK(composite_min == static_cast<std::uint64_t>(machine::info(machine::DspPath::Composite).counted));
  // And what wait states would apply to: each path's fetches and data accesses, one figure each.
  for (const auto& [p, t] : tally) {
    INFO("shade " << path_name(p));
    CHECK_FALSE(t.varied);
    CHECK(t.fetches == static_cast<std::uint64_t>(machine::info(charged.at(p)).fetches));
    CHECK(t.data_accesses == static_cast<std::uint64_t>(machine::info(charged.at(p)).data_accesses));
  }
  CHECK_FALSE(composite_tally.varied);
  CHECK(composite_tally.fetches == static_cast<std::uint64_t>(machine::info(machine::DspPath::Composite).fetches));
  CHECK(composite_tally.data_accesses == static_cast<std::uint64_t>(machine::info(machine::DspPath::Composite).data_accesses));
}

TEST_CASE("any one instruction of shade.asm dropped fails the differential test", "[c40][differential]") {
  const Listings l;
  render::RenderParams params;
  params.lut = render::default_lut();
  std::vector<Sample> samples;
  std::mt19937 rng(99);
  for (int i = 0; i < 3000; ++i) samples.push_back(random_sample(rng));
  const std::uint32_t nop = 0x0c800000;  // NOP (its register form), the assembler's "nop"
  int survivors = 0;
  for (const auto& [address, word] : l.shade.words) {
    if (word == 0x78800000u || word == 0x0c800000u) continue;  // RETSU runs into the next routine; a NOP is its own mutant
    Simulator sim = make_simulator();
    l.load(sim);
    write_table(sim, params);
    sim.word(address) = nop;
    bool detected = false;
    for (const Sample& s : samples) {
      if (!run_sample(sim, l.shade, l.composite, l.composite_base, s, params).ok) {
        detected = true;
        break;
      }
    }
    INFO("instruction at " << address << ": " << l.shade.objdump_text.at(address));
    CHECK(detected);
    survivors += detected ? 0 : 1;
  }
  CHECK(survivors == 0);
}
