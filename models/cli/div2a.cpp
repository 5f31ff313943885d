// div2a: the main job. Until the SystemC machine exists (issues 3 and 4) it runs the golden
// voxel processor of one image processor on a generated volume: loads it through store
// instructions, casts rays with search (previewing) and trace1 (shading) and prints what it
// computed and the cycles the paper's formulas give for it.
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <random>
#include <stdexcept>
#include <string>

#include "golden/addressing.hpp"
#include "golden/instruction_timing.hpp"
#include "golden/voxel_processor_golden.hpp"
#include "volume/generators.hpp"

using namespace div2a;

namespace {

struct Options {
  VoxelProcessorConfig config;
  int processor = 0;
  int rays = 4096;
  std::uint32_t seed = 1;
  std::string volume = "sphere";
  VoxelValue threshold = 1024;
};

[[noreturn]] void usage_error(const std::string& message) {
  std::fprintf(stderr, "div2a: %s\n", message.c_str());
  std::exit(2);
}

long parse_int(const char* key, const char* text, long lo, long hi) {
  char* end = nullptr;
  errno = 0;
  const long v = std::strtol(text, &end, 10);
  if (errno != 0 || end == text || *end != '\0' || v < lo || v > hi) {
    usage_error(std::string(key) + ": must be an integer from " + std::to_string(lo) + " to " +
                std::to_string(hi) + " (got '" + text + "')");
  }
  return v;
}

void print_help() {
  std::printf(
      "usage: div2a [--clen N] [--p P] [--ilv I] [--proc K] [--rays R] [--seed S]\n"
      "             [--volume sphere|smooth|random] [--threshold T]\n"
      "Runs the golden voxel processor of image processor K on a generated volume: loads it with\n"
      "store instructions, casts R rays (search, then trace1 from where the threshold is\n"
      "exceeded) and prints the results and the blocking cycles of section 3.8.\n");
}

Options parse(int argc, char** argv) {
  Options o;
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    if (a == "--help" || a == "-h") {
      print_help();
      std::exit(0);
    }
    if (i + 1 >= argc) usage_error(a + ": needs a value (see --help)");
    const char* v = argv[++i];
    if (a == "--clen") o.config.clen = static_cast<int>(parse_int("--clen", v, 1, 1 << 20));
    else if (a == "--p") o.config.p = static_cast<int>(parse_int("--p", v, 1, 1 << 20));
    else if (a == "--ilv") o.config.ilv = static_cast<int>(parse_int("--ilv", v, 1, 1 << 20));
    else if (a == "--proc") o.processor = static_cast<int>(parse_int("--proc", v, 0, 1 << 20));
    else if (a == "--rays") o.rays = static_cast<int>(parse_int("--rays", v, 1, 1 << 24));
    else if (a == "--seed") o.seed = static_cast<std::uint32_t>(parse_int("--seed", v, 0, 0x7fffffff));
    else if (a == "--threshold") o.threshold = static_cast<VoxelValue>(parse_int("--threshold", v, 0, kValueMax));
    else if (a == "--volume") {
      o.volume = v;
      if (o.volume != "sphere" && o.volume != "smooth" && o.volume != "random")
        usage_error("--volume: must be sphere, smooth or random (got '" + o.volume + "')");
    } else {
      usage_error("unknown option '" + a + "' (see --help)");
    }
  }
  return o;
}

}  // namespace

int main(int argc, char** argv) {
  const Options o = parse(argc, argv);
  try {
    const Geometry g = make_geometry(o.config);
    golden::GoldenVoxelProcessor vp(o.config, o.processor);
    const Volume volume = o.volume == "sphere"   ? make_sphere_volume(g.clen)
                          : o.volume == "smooth" ? make_smooth_volume(g.clen, o.seed)
                                                 : make_random_volume(g.clen, o.seed);

    std::printf("DIV2A golden voxel processor: clen %d, p %d, ilv %d, sclen %d, processor %d\n", g.clen, g.p,
                g.ilv, g.sclen, o.processor);
    std::printf("  memory: %u own subcubes, bank depth %u words (%d address bits): own %u + replicated %u words per bank\n",
                g.own_subcubes, g.bank_depth, g.address_bits, g.own_words, g.replicated_words);

    const auto t0 = std::chrono::steady_clock::now();
    const std::uint64_t kept = vp.load(volume);
    const std::uint64_t presented = static_cast<std::uint64_t>(g.clen) * g.clen * g.clen;
    std::printf("  load: %llu voxels presented, %llu stored (%.1f%% of the volume), %llu store cycles\n",
                static_cast<unsigned long long>(presented), static_cast<unsigned long long>(kept),
                100.0 * kept / presented, static_cast<unsigned long long>(presented));

    // Lookup table: segment s gets a colour ramp and opacity; then the previewing threshold.
    for (int s = 0; s < kSegmentCount; ++s) {
      Instruction w;
      w.op = Opcode::LutWrite;
      w.lut_index = static_cast<std::uint8_t>(s);
      w.lut = LutEntry{static_cast<std::uint8_t>(s), static_cast<std::uint8_t>(255 - s), 128,
                       static_cast<std::uint8_t>(s == 0 ? 0 : 64), 32};
      vp.execute(w);
    }
    Instruction thr;
    thr.op = Opcode::LoadThreshold;
    thr.value = o.threshold;
    vp.execute(thr);

    // Rays: random start points in the processor's own subcubes, random directions, step 1/2.
    std::mt19937 rng(o.seed);
    std::uniform_int_distribution<int> coord(0, g.clen * kCoordOne - 1);
    std::normal_distribution<double> dir(0.0, 1.0);
    std::uint64_t search_points = 0, trace_points = 0, exceeded = 0, invalid = 0, cycles = 0;
    std::uint64_t value_sum = 0;
    std::vector<ResultRecord> out;
    int started = 0;
    while (started < o.rays) {
      Instruction s;
      s.op = Opcode::Search;
      s.point = FixedPoint3{coord(rng), coord(rng), coord(rng)};
      if (!golden::in_own_subcube(g, o.processor, golden::integer_part(s.point))) continue;
      ++started;
      double d[3] = {dir(rng), dir(rng), dir(rng)};
      const double len = std::sqrt(d[0] * d[0] + d[1] * d[1] + d[2] * d[2]) * 2.0;
      s.increment = FixedPoint3{static_cast<FixedCoord>(std::lround(d[0] / len * kCoordOne)),
                                static_cast<FixedCoord>(std::lround(d[1] / len * kCoordOne)),
                                static_cast<FixedCoord>(std::lround(d[2] / len * kCoordOne))};
      out.clear();
      vp.execute(s, out);
      const ResultRecord& end = out.back();
      golden::RayOutcome outcome;
      outcome.n = vp.segment_length(s.point, s.increment);
      if (end.flags & kFlagThresholdExceeded) {
        outcome.threshold_exceeded = true;
        outcome.m = end.count;
        ++exceeded;
        search_points += end.count;
        // Shade from the exceeding point to the end of the segment with trace1.
        Instruction t = s;
        t.op = Opcode::Trace1;
        for (std::uint32_t k = 1; k < end.count; ++k) t.point = golden::advance(t.point, t.increment);
        out.clear();
        vp.execute(t, out);
        golden::RayOutcome tr;
        tr.n = out.back().count;
        cycles += golden::blocking_cycles(Opcode::Trace1, tr);
        for (std::size_t k = 0; k + 1 < out.size(); ++k) {
          value_sum += out[k].value;
          if (out[k].flags & kFlagGradientInvalid) ++invalid;
        }
        trace_points += tr.n;
      } else {
        search_points += end.count;
      }
      cycles += golden::blocking_cycles(Opcode::Search, outcome);
    }
    const double wall = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    std::printf("  rays: %d started, %llu exceeded the threshold %u, %llu points previewed, %llu traced with gradient\n",
                started, static_cast<unsigned long long>(exceeded), o.threshold,
                static_cast<unsigned long long>(search_points), static_cast<unsigned long long>(trace_points));
    std::printf("  traced values: mean %.1f, %llu gradients invalid (must be 0 inside own subcubes)\n",
                trace_points ? static_cast<double>(value_sum) / trace_points : 0.0,
                static_cast<unsigned long long>(invalid));
    std::printf("  blocking cycles (paper 3.8) for the rays: %llu = %.3f ms at 40 MHz\n",
                static_cast<unsigned long long>(cycles), cycles * 25e-9 * 1e3);
    std::printf("  wall time %.3f s\n", wall);
    return invalid == 0 ? 0 : 1;
  } catch (const ConfigError& e) {
    std::fprintf(stderr, "div2a: %s\n", e.what());
    return 2;
  }
}
