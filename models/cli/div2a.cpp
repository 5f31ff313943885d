// div2a: the main job. Until the machine model exists it runs the voxel processor of one image
// processor on a generated volume, twice: the golden reference decides the instruction stream
// (stores of the whole volume, the lookup table, the threshold, then per ray a search and, where
// the threshold is exceeded, a trace1 from that point), and the SystemC voxel processor runs the
// same stream. It prints what was computed, checks every record of the model against the golden
// and the model's cycles against the paper's formulas, and shows the pin report.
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
#include "timing/memory_path.hpp"
#include "voxel_processor/driver.hpp"
#include "voxel_processor/voxel_processor.hpp"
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
  std::string vcd;  // optional waveform of the first rays
  bool clocking = false;
  double sram_ns = 20.0;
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
      "             [--volume sphere|smooth|random] [--threshold T] [--vcd FILE]\n"
      "Runs the voxel processor of image processor K on a generated volume, in the golden\n"
      "reference and in the SystemC model: loads it with store instructions, casts R rays\n"
      "(search, then trace1 from where the threshold is exceeded), compares every result record\n"
      "and the cycles with the paper's formulas (section 3.8), and prints the pin report.\n"
      "--vcd writes a waveform of the first 2000 cycles of the rays.\n"
      "--clocking [--sram-ns N] prints Tmin of figures 3.7 and 3.8 for each corner and exits.\n");
}

Options parse(int argc, char** argv) {
  Options o;
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    if (a == "--help" || a == "-h") {
      print_help();
      std::exit(0);
    }
    if (a == "--clocking") {
      o.clocking = true;
      continue;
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
    else if (a == "--vcd") o.vcd = v;
    else if (a == "--sram-ns") o.sram_ns = static_cast<double>(parse_int("--sram-ns", v, 1, 1000));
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

void print_clocking(double sram_ns) {
  const timing::MemoryPathDelays d;
  std::printf("Tmin of the memory path with %.1f ns SRAM (paper 3.7; docs/clocking.md)\n", sram_ns);
  std::printf("%-10s %22s %22s %10s\n", "corner", "figure 3.8 (external)", "figure 3.7 (in AG)", "3.7 / 3.8");
  for (timing::Corner c : {timing::Corner::Max, timing::Corner::Typical, timing::Corner::Min}) {
    const double a = timing::tmin_ns(d, vp::R3Placement::External, c, sram_ns);
    const double b = timing::tmin_ns(d, vp::R3Placement::InsideAddressGenerator, c, sram_ns);
    std::printf("%-10s %19.2f ns %19.2f ns %10.3f\n", timing::corner_name(c), a, b, b / a);
  }
}

int sc_main(int argc, char** argv) {
  const Options o = parse(argc, argv);
  if (o.clocking) {
    print_clocking(o.sram_ns);
    return 0;
  }
  try {
    const Geometry g = make_geometry(o.config);
    golden::GoldenVoxelProcessor vp(o.config, o.processor);
    vp::VoxelProcessorParams params;
    params.memory = o.config;
    params.processor = o.processor;
    vp::VoxelProcessor model("voxel_processor", params);
    const Volume volume = o.volume == "sphere"   ? make_sphere_volume(g.clen)
                          : o.volume == "smooth" ? make_smooth_volume(g.clen, o.seed)
                                                 : make_random_volume(g.clen, o.seed);

    std::printf("DIV2A voxel processor: clen %d, p %d, ilv %d, sclen %d, processor %d\n", g.clen, g.p, g.ilv, g.sclen,
                o.processor);
    std::printf("  memory: %u own subcubes, bank depth %u words (%d address bits): own %u + replicated %u words per bank\n",
                g.own_subcubes, g.bank_depth, g.address_bits, g.own_words, g.replicated_words);

    // The instruction stream, decided by the golden reference as the DSP would decide it.
    const auto t0 = std::chrono::steady_clock::now();
    std::vector<Instruction> load;
    load.reserve(volume.value.size());
    for (int z = 0; z < g.clen; ++z)
      for (int y = 0; y < g.clen; ++y)
        for (int x = 0; x < g.clen; ++x) {
          Instruction st;
          st.op = Opcode::StoreBoth;
          st.voxel = Voxel3{x, y, z};
          st.value = volume.value_at(st.voxel);
          st.segment = volume.segment_at(st.voxel);
          load.push_back(st);
        }
    const std::uint64_t kept = vp.load(volume);
    std::printf("  load: %zu voxels presented, %llu stored (%.1f%% of the volume), %zu store cycles\n", load.size(),
                static_cast<unsigned long long>(kept), 100.0 * kept / load.size(), load.size());

    std::vector<Instruction> rays;
    std::vector<ResultRecord> want;
    auto golden_run = [&](const Instruction& in) {
      rays.push_back(in);
      const std::size_t before = want.size();
      vp.execute(in, want);
      return want.size() - before;
    };
    for (int s = 0; s < kSegmentCount; ++s) {  // segment s: a colour ramp and a constant opacity
      Instruction w;
      w.op = Opcode::LutWrite;
      w.lut_index = static_cast<std::uint8_t>(s);
      w.lut = LutEntry{static_cast<std::uint8_t>(s), static_cast<std::uint8_t>(255 - s), 128,
                       static_cast<std::uint8_t>(s == 0 ? 0 : 64), 32};
      golden_run(w);
    }
    Instruction thr;
    thr.op = Opcode::LoadThreshold;
    thr.value = o.threshold;
    golden_run(thr);
    const std::size_t first_ray_instruction = rays.size();

    // Rays: random start points in the processor's own subcubes, random directions, step 1/2.
    std::mt19937 rng(o.seed);
    std::uniform_int_distribution<int> coord(0, g.clen * kCoordOne - 1);
    std::normal_distribution<double> dir(0.0, 1.0);
    std::uint64_t search_points = 0, trace_points = 0, exceeded = 0, invalid = 0, formula_cycles = 0;
    std::uint64_t value_sum = 0;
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
      golden_run(s);
      const ResultRecord end = want.back();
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
        const std::size_t first = want.size();
        golden_run(t);
        golden::RayOutcome tr;
        tr.n = want.back().count;
        formula_cycles += golden::blocking_cycles(Opcode::Trace1, tr);
        for (std::size_t k = first; k + 1 < want.size(); ++k) {
          value_sum += want[k].value;
          if (want[k].flags & kFlagGradientInvalid) ++invalid;
        }
        trace_points += tr.n;
      } else {
        search_points += end.count;
      }
      formula_cycles += golden::blocking_cycles(Opcode::Search, outcome);
    }
    const double golden_wall = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    std::printf("  rays: %d started, %llu exceeded the threshold %u, %llu points previewed, %llu traced with gradient\n",
                started, static_cast<unsigned long long>(exceeded), o.threshold,
                static_cast<unsigned long long>(search_points), static_cast<unsigned long long>(trace_points));
    std::printf("  traced values: mean %.1f, %llu gradients invalid (must be 0 inside own subcubes)\n",
                trace_points ? static_cast<double>(value_sum) / trace_points : 0.0, static_cast<unsigned long long>(invalid));

    // The same stream through the SystemC model.
    const auto t1 = std::chrono::steady_clock::now();
    std::vector<vp::IssueEvent> issues;
    const vp::DriveResult loaded = vp::drive(model, load);
    const std::uint64_t load_cycles = model.cycle();
    if (!o.vcd.empty()) model.enable_tracing(o.vcd, model.cycle(), model.cycle() + 1999);
    model.set_issue_log(&issues);
    const vp::DriveResult traced = vp::drive(model, rays);
    model.set_issue_log(nullptr);
    std::vector<ResultRecord> got = loaded.records;
    got.insert(got.end(), traced.records.begin(), traced.records.end());
    const std::uint64_t vcd_bytes = model.finish_tracing();
    const double model_wall = std::chrono::duration<double>(std::chrono::steady_clock::now() - t1).count();
    std::size_t mismatches = got.size() == want.size() ? 0 : 1;
    for (std::size_t i = 0; i < std::min(got.size(), want.size()); ++i) mismatches += got[i] != want[i];
    const std::uint64_t ray_cycles =
        issues.size() > first_ray_instruction ? issues.back().cycle - issues[first_ray_instruction].cycle : 0;
    // The last instruction's own blocking time is not inside the measured span: take it off.
    const Instruction& last = rays.back();
    golden::RayOutcome last_outcome;
    last_outcome.n = vp.segment_length(last.point, last.increment);
    if (last.op == Opcode::Search && (want.back().flags & kFlagThresholdExceeded)) {
      last_outcome.threshold_exceeded = true;
      last_outcome.m = want.back().count;
    }
    const std::uint64_t formula_span = formula_cycles - golden::blocking_cycles(last.op, last_outcome);
    std::printf("  SystemC model: %zu records, %s; load %llu cycles; rays %llu cycles from first to last issue,\n"
                "                 paper's formulas give %llu (%s); %.3f ms at 40 MHz\n",
                got.size(), mismatches == 0 ? "all bit-identical to the golden reference" : "MISMATCHES against the golden",
                static_cast<unsigned long long>(load_cycles), static_cast<unsigned long long>(ray_cycles),
                static_cast<unsigned long long>(formula_span), ray_cycles == formula_span ? "equal" : "DIFFERENT",
                ray_cycles * 25e-9 * 1e3);
    std::printf("  wall time: golden %.3f s, SystemC model %.3f s (%.2f M cycles/s)\n", golden_wall, model_wall,
                model.cycle() / model_wall / 1e6);
    if (vcd_bytes) std::printf("  waveform: %s, %llu bytes\n", o.vcd.c_str(), static_cast<unsigned long long>(vcd_bytes));
    std::printf("  pins (signal pins, paper with power pins: AG 244, VI 190, SI 148):");
    for (const auto& chip : model.pin_report()) std::printf(" %s %d;", chip.chip.c_str(), chip.signal_pins);
    std::printf("\n");
    return mismatches == 0 && invalid == 0 && ray_cycles == formula_span ? 0 : 1;
  } catch (const ConfigError& e) {
    std::fprintf(stderr, "div2a: %s\n", e.what());
    return 2;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "div2a: %s\n", e.what());
    return 2;
  }
}
