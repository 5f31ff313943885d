// Benchmark (not a test): the SystemC voxel processor alone on long mixed instruction streams,
// against the golden reference in the same process. Prints simulated voxel-processor cycles per
// second, instructions per second and the wall-time ratio model / golden; writes
// results/perf/vp_throughput.csv when given a path. (SystemC's library owns main() and calls sc_main.)
#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <string>
#include <vector>

#include "golden/voxel_processor_golden.hpp"
#include "testbench/vp_harness.hpp"
#include "volume/generators.hpp"

using namespace div2a;

namespace {
double seconds_since(std::chrono::steady_clock::time_point t0) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
}
}  // namespace

int sc_main(int argc, char** argv) {
  const char* csv = argc > 1 ? argv[1] : nullptr;
  struct Row {
    std::string stream;
    std::uint64_t instructions, cycles, records;
    double model_s, golden_s;
  };
  std::vector<Row> rows;
  struct Stream {
    const char* name;
    int clen, p, ilv, processor;
    std::size_t count;
  };
  for (const Stream& st : {Stream{"mixed 128^3 p4", 128, 4, 1, 1, 400000}, Stream{"mixed 256^3 p16", 256, 16, 1, 5, 400000}}) {
    vptest::fresh_simcontext();
    const vp::VoxelProcessorParams params = vptest::params(st.clen, st.p, st.ilv, st.processor);
    vp::VoxelProcessor model("vp", params);
    golden::GoldenVoxelProcessor gold(params.memory, st.processor);
    const Volume vol = make_smooth_volume(st.clen, 3);
    // Loading is part of neither figure: both get the volume first.
    const auto load = vptest::load_program(vol);
    vptest::drive(model, load);
    gold.load(vol);
    const auto program = vptest::random_program(model.geometry(), 11, st.count);
    double best_model = 1e30, best_golden = 1e30;
    std::uint64_t cycles = 0, records = 0;
    for (int rep = 0; rep < 3; ++rep) {
      auto t0 = std::chrono::steady_clock::now();
      const auto got = vptest::drive(model, program);
      best_model = std::min(best_model, seconds_since(t0));
      cycles = got.cycles;
      records = got.records.size();
      t0 = std::chrono::steady_clock::now();
      std::vector<ResultRecord> want;
      want.reserve(records);
      for (const Instruction& in : program) gold.execute(in, want);
      best_golden = std::min(best_golden, seconds_since(t0));
      if (want.size() != records) {
        std::fprintf(stderr, "bench_vp_throughput: model and golden disagree (%zu vs %llu records)\n", want.size(),
                     static_cast<unsigned long long>(records));
        return 1;
      }
    }
    rows.push_back({st.name, program.size(), cycles, records, best_model, best_golden});
    if (st.clen == 128) {
      // Tracing on over a window of 50,000 cycles in the middle of the stream.
      const std::string vcd = "/tmp/div2a_bench_window.vcd";
      model.enable_tracing(vcd, model.cycle() + cycles / 2, model.cycle() + cycles / 2 + 49999);
      auto t0 = std::chrono::steady_clock::now();
      const auto got = vptest::drive(model, program);
      const double s = seconds_since(t0);
      const std::uint64_t bytes = model.finish_tracing();
      std::remove(vcd.c_str());
      rows.push_back({std::string(st.name) + " with a VCD of 50k cycles (" + std::to_string(bytes / 1000000) + " MB)",
                      program.size(), got.cycles, got.records.size(), s, best_golden});
    }
  }
  std::printf("%-48s %12s %12s %10s %10s %14s %8s\n", "stream", "instructions", "cycles", "model s", "golden s",
              "cycles/s", "ratio");
  for (const Row& r : rows)
    std::printf("%-48s %12llu %12llu %10.3f %10.3f %14.3e %8.2f\n", r.stream.c_str(),
                static_cast<unsigned long long>(r.instructions), static_cast<unsigned long long>(r.cycles), r.model_s,
                r.golden_s, r.cycles / r.model_s, r.model_s / r.golden_s);
  if (csv) {
    FILE* f = std::fopen(csv, "w");
    if (!f) {
      std::fprintf(stderr, "bench_vp_throughput: cannot write %s\n", csv);
      return 1;
    }
    std::fprintf(f, "stream,instructions,cycles,records,model_seconds,golden_seconds,cycles_per_second,ratio\n");
    for (const Row& r : rows)
      std::fprintf(f, "%s,%llu,%llu,%llu,%.6f,%.6f,%.6e,%.4f\n", r.stream.c_str(),
                   static_cast<unsigned long long>(r.instructions), static_cast<unsigned long long>(r.cycles),
                   static_cast<unsigned long long>(r.records), r.model_s, r.golden_s, r.cycles / r.model_s,
                   r.model_s / r.golden_s);
    std::fclose(f);
  }
  return 0;
}
