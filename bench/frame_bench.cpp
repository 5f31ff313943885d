// Benchmark (not a test): the headline frame (256^3 head phantom, p 16, 256^2 pixels) in the
// machine model and in the golden renderer, in the same process. Prints both wall times, their
// ratio and the peak memory against the goal's budget (the voxel memory of all 16 processors
// plus the volume, bench/bench_util.hpp); writes results/perf/frame.csv when given a path.
#include <algorithm>
#include <cstdio>
#include <string>

#include "bench/bench_util.hpp"
#include "golden/golden_renderer.hpp"
#include "machine/div2a_machine.hpp"
#include "volume/generators.hpp"

using namespace div2a;

int sc_main(int argc, char** argv) {
  const char* csv = argc > 1 ? argv[1] : nullptr;
  machine::MachineParams mp;  // the paper's configuration
  mp.memory.clen = 256;
  mp.memory.p = 16;
  mp.memory.ilv = 1;
  mp.render.lut = render::default_lut();
  const Volume vol = make_head_phantom(mp.memory.clen);
  // Each phase's own peak: VmHWM is reset to the current size before each (the volume, and then
  // also the golden image, once the golden renderer has freed its copy of the volume).
  const bool split = bench::reset_peak();
  bench::Stopwatch sw;
  const Image want = golden::render(vol, mp.render);
  const double golden_s = sw.wall(), golden_cpu = sw.cpu();
  const double golden_peak_mb = bench::peak_mb();
  if (split) bench::reset_peak();
  sw.restart();
  machine::Div2aMachine m("div2a", mp, vol);
  const double load_s = sw.wall(), load_cpu = sw.cpu();
  sw.restart();
  const Image got = m.render_frame();
  const double frame_s = sw.wall(), frame_cpu = sw.cpu();
  const double machine_peak_mb = bench::peak_mb();
  const double peak_mb = split ? std::max(golden_peak_mb, machine_peak_mb) : machine_peak_mb;  // the process's
  const Geometry g = make_geometry(mp.memory);
  const double budget_mb = bench::memory_budget_mb(g);
  const bool same = got.rgba == want.rgba;
  std::printf("headline frame: 256^3 head phantom, p 16, 256^2 pixels (%s)\n",
              same ? "bit-identical to the golden renderer" : "DIFFERENT from the golden renderer");
  std::printf("%-34s %10s %10s\n", "part", "wall s", "cpu s");
  std::printf("%-34s %10.3f %10.3f\n", "golden renderer (load and render)", golden_s, golden_cpu);
  std::printf("%-34s %10.3f %10.3f\n", "machine: load 16 voxel processors", load_s, load_cpu);
  std::printf("%-34s %10.3f %10.3f\n", "machine: frame", frame_s, frame_cpu);
  const double ratio = (load_s + frame_s) / golden_s, ratio_cpu = (load_cpu + frame_cpu) / golden_cpu;
  std::printf("ratio machine / golden: %.2f wall (frame only %.2f), %.2f cpu (frame only %.2f); simulated frame %.3f ms\n",
              ratio, frame_s / golden_s, ratio_cpu, frame_cpu / golden_cpu, m.stats().frame_time.to_seconds() * 1e3);
  std::printf("goals: within 5 x the golden (first mark) %s, within 2 x %s (by wall time)\n", ratio <= 5 ? "met" : "NOT met",
              ratio <= 2 ? "met" : "not met");
  std::printf("memory: budget %.0f MB (16 x 8 banks x %u words x %.0f B = %.0f MB, volume %.0f MB); peak (VmHWM) of the "
              "machine %.0f MB = %.2f x the budget (goal at most 2); golden renderer's peak %.0f MB%s\n",
              budget_mb, g.bank_depth, bench::kBytesPerWord, bench::bank_memory_mb(g), bench::volume_mb(g.clen),
              machine_peak_mb, machine_peak_mb / budget_mb, golden_peak_mb,
              split ? "" : " (VmHWM not resettable here: the machine's figure is the process's)");
  if (csv) {
    FILE* f = std::fopen(csv, "w");
    if (!f) {
      std::fprintf(stderr, "bench_frame: cannot write %s\n", csv);
      return 1;
    }
    std::fprintf(f, "golden_seconds,machine_load_seconds,machine_frame_seconds,ratio,ratio_frame_only,golden_cpu_seconds,"
                    "machine_load_cpu_seconds,machine_frame_cpu_seconds,ratio_cpu,simulated_frame_ms,peak_mb,"
                    "golden_peak_mb,machine_peak_mb,budget_mb,machine_peak_over_budget,bit_identical\n");
    std::fprintf(f, "%.4f,%.4f,%.4f,%.4f,%.4f,%.4f,%.4f,%.4f,%.4f,%.4f,%.0f,%.0f,%.0f,%.0f,%.3f,%s\n", golden_s, load_s, frame_s,
                 ratio, frame_s / golden_s, golden_cpu, load_cpu, frame_cpu, ratio_cpu,
                 m.stats().frame_time.to_seconds() * 1e3, peak_mb, golden_peak_mb, machine_peak_mb, budget_mb,
                 machine_peak_mb / budget_mb, same ? "true" : "false");
    std::fclose(f);
  }
  return same ? 0 : 1;
}
