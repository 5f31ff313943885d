// Benchmark (not a test): the headline frame (256^3 head phantom, p 16, 256^2 pixels) in the
// machine model and in the golden renderer, in the same process. Prints both wall times, their
// ratio and the peak memory; writes results/perf/frame.csv when given a path.
#include <sys/resource.h>

#include <chrono>
#include <cstdio>
#include <string>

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
  const auto t0 = std::chrono::steady_clock::now();
  const Image want = golden::render(vol, mp.render);
  const auto t1 = std::chrono::steady_clock::now();
  machine::Div2aMachine m("div2a", mp, vol);
  const auto t2 = std::chrono::steady_clock::now();
  const Image got = m.render_frame();
  const auto t3 = std::chrono::steady_clock::now();
  const double golden_s = std::chrono::duration<double>(t1 - t0).count();
  const double load_s = std::chrono::duration<double>(t2 - t1).count();
  const double frame_s = std::chrono::duration<double>(t3 - t2).count();
  rusage ru{};
  getrusage(RUSAGE_SELF, &ru);
  const double peak_mb = ru.ru_maxrss / 1024.0;
  const bool same = got.rgba == want.rgba;
  std::printf("headline frame: 256^3 head phantom, p 16, 256^2 pixels (%s)\n",
              same ? "bit-identical to the golden renderer" : "DIFFERENT from the golden renderer");
  std::printf("%-34s %10s\n", "part", "wall s");
  std::printf("%-34s %10.3f\n", "golden renderer (load and render)", golden_s);
  std::printf("%-34s %10.3f\n", "machine: load 16 voxel processors", load_s);
  std::printf("%-34s %10.3f\n", "machine: frame", frame_s);
  std::printf("ratio machine / golden: %.2f (frame only %.2f); simulated frame %.3f ms; peak memory %.0f MB\n",
              (load_s + frame_s) / golden_s, frame_s / golden_s, m.stats().frame_time.to_seconds() * 1e3, peak_mb);
  if (csv) {
    FILE* f = std::fopen(csv, "w");
    if (!f) {
      std::fprintf(stderr, "bench_frame: cannot write %s\n", csv);
      return 1;
    }
    std::fprintf(f, "golden_seconds,machine_load_seconds,machine_frame_seconds,ratio,ratio_frame_only,simulated_frame_ms,peak_mb,bit_identical\n");
    std::fprintf(f, "%.4f,%.4f,%.4f,%.4f,%.4f,%.4f,%.0f,%s\n", golden_s, load_s, frame_s, (load_s + frame_s) / golden_s,
                 frame_s / golden_s, m.stats().frame_time.to_seconds() * 1e3, peak_mb, same ? "true" : "false");
    std::fclose(f);
  }
  return same ? 0 : 1;
}
