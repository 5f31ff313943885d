// div2a: the main job. Until the machine model exists it runs the voxel processor of one image
// processor on a generated volume, twice: the golden reference decides the instruction stream
// (stores of the whole volume, the lookup table, the threshold, then per ray a search and, where
// the threshold is exceeded, a trace1 from that point), and the SystemC voxel processor runs the
// same stream. It prints what was computed, checks every record of the model against the golden
// and the model's cycles against the paper's formulas, and shows the pin report.
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <filesystem>
#include <fstream>
#include <map>

#include <nlohmann/json.hpp>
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
#include "golden/golden_renderer.hpp"
#include "machine/div2a_machine.hpp"
#include "output/image_io.hpp"
#include "checks/memory_check.hpp"
#include "output/trace_events.hpp"
#include "scenario/report.hpp"
#include "scenario/scenario.hpp"
#include "timing/memory_path.hpp"
#include "voxel_processor/driver.hpp"
#include "voxel_processor/voxel_processor.hpp"
#include "volume/generators.hpp"
#include "volume/volume_files.hpp"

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
  bool vp_check = false;          // the voxel processor alone (golden against SystemC)
  int pixels = 256;
  std::string out = "results/paper_machine";
  bool perspective = false, previewing = true, early = true;
  bool volume_given = false;
  bool threshold_given = false;
  std::string nifti, labels;  // volume files (docs/volumes.md)
  bool remap_labels = false;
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
      "usage: div2a run SCENARIO.json [--set key.path=value]... [--out DIR] [--no-progress]\n"
      "       div2a validate SCENARIO.json [--set key.path=value]...\n"
      "       div2a sweep SCENARIO.json [--out DIR] [--jobs N]\n"
      "       div2a clocking [SCENARIO.json] [--set key.path=value]...\n"
      "       div2a [--clen N] [--p P] [--ilv I] [--pixels W] [--volume head|sphere|marschner-lobb|smooth|random]\n"
      "             [--perspective] [--no-previewing] [--no-early-termination] [--threshold T] [--out DIR]\n"
      "       div2a --nifti FILE [--labels FILE] [--remap-labels] ... (a real volume; clen follows from it)\n"
      "       div2a --vp-check [--clen N] [--p P] [--ilv I] [--proc K] [--rays R] [--seed S] [--vcd FILE]\n"
      "Each subcommand has its own --help. Without one, div2a renders one frame of the DIV2A machine\n"
      "(default: the paper's 256^3, p 16, 256^2 pixels on the head phantom), checks it bit for bit\n"
      "against the golden renderer, writes DIR/frame.exr, frame.png and stats.json (default\n"
      "results/paper_machine) and prints the headline numbers and a summary.\n"
      "--vp-check runs the voxel processor of image processor K on a generated volume, in the golden\n"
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
    // Switches without a value: the flag and the value it sets.
    const std::pair<const char*, std::pair<bool*, bool>> switches[] = {
        {"--clocking", {&o.clocking, true}},          {"--vp-check", {&o.vp_check, true}},
        {"--perspective", {&o.perspective, true}},    {"--no-previewing", {&o.previewing, false}},
        {"--no-early-termination", {&o.early, false}}, {"--remap-labels", {&o.remap_labels, true}}};
    bool is_switch = false;
    for (const auto& sw : switches)
      if (a == sw.first) {
        *sw.second.first = sw.second.second;
        is_switch = true;
      }
    if (is_switch) continue;
    static const char* const valued[] = {"--clen", "--p", "--ilv", "--proc", "--rays", "--seed", "--threshold", "--vcd",
                                         "--pixels", "--out", "--nifti", "--labels", "--sram-ns", "--volume"};
    if (std::find_if(std::begin(valued), std::end(valued), [&](const char* k) { return a == k; }) == std::end(valued))
      usage_error(i == 1 && a.rfind('-', 0) != 0
                      ? "unknown subcommand '" + a + "' (run, validate, sweep, clocking; see --help)"
                      : "unknown option '" + a + "' (see --help)");
    if (i + 1 >= argc) usage_error(a + ": needs a value (see --help)");
    const char* v = argv[++i];
    if (a == "--clen") o.config.clen = static_cast<int>(parse_int("--clen", v, 32, 512));
    else if (a == "--p") o.config.p = static_cast<int>(parse_int("--p", v, 1, 128));
    else if (a == "--ilv") o.config.ilv = static_cast<int>(parse_int("--ilv", v, 1, 64));
    else if (a == "--proc") o.processor = static_cast<int>(parse_int("--proc", v, 0, 127));
    else if (a == "--rays") o.rays = static_cast<int>(parse_int("--rays", v, 1, 1 << 24));
    else if (a == "--seed") o.seed = static_cast<std::uint32_t>(parse_int("--seed", v, 0, 0x7fffffff));
    else if (a == "--threshold") {
      o.threshold = static_cast<VoxelValue>(parse_int("--threshold", v, 0, kValueMax));
      o.threshold_given = true;
    }
    else if (a == "--vcd") o.vcd = v;
    else if (a == "--pixels") o.pixels = static_cast<int>(parse_int("--pixels", v, 1, 4096));
    else if (a == "--out") o.out = v;
    else if (a == "--nifti") o.nifti = v;
    else if (a == "--labels") o.labels = v;
    else if (a == "--sram-ns") o.sram_ns = static_cast<double>(parse_int("--sram-ns", v, 1, 1000));
    else if (a == "--volume") {
      o.volume = v;
      o.volume_given = true;
      if (o.volume != "head" && o.volume != "sphere" && o.volume != "smooth" && o.volume != "random" &&
          o.volume != "marschner-lobb")
        usage_error("--volume: must be head, sphere, marschner-lobb, smooth or random (got '" + o.volume + "')");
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

Volume generated_volume(const scenario::VolumeSpec& v, int clen) {
  if (v.kind == "sphere") return make_sphere_volume(clen);
  if (v.kind == "smooth") return make_smooth_volume(clen, v.seed);
  if (v.kind == "random") return make_random_volume(clen, v.seed);
  if (v.kind == "marschner-lobb") return make_marschner_lobb(clen);
  return make_head_phantom(clen);
}

void write_text_file(const std::string& path, const std::string& text) {
  const std::string tmp = path + ".part";
  FILE* f = std::fopen(tmp.c_str(), "w");
  if (!f || std::fwrite(text.data(), 1, text.size(), f) != text.size() || std::fclose(f) != 0) {
    if (f) std::fclose(f);
    std::remove(tmp.c_str());
    throw std::runtime_error(path + ": cannot write");
  }
  if (std::rename(tmp.c_str(), path.c_str()) != 0) {
    std::remove(tmp.c_str());
    throw std::runtime_error(path + ": cannot write");
  }
}

// The command line's flags as a scenario (the same parameters a scenario file sets).
scenario::Scenario from_options(const Options& o) {
  scenario::Scenario sc;
  sc.name = "command line";
  sc.volume.kind = o.nifti.empty() ? o.volume : "nifti";
  sc.volume.clen = o.config.clen;
  sc.volume.file = o.nifti;
  sc.volume.labels = o.labels;
  sc.volume.remap_labels = o.remap_labels;
  sc.volume.seed = o.seed;
  machine::MachineParams& mp = sc.machine;
  mp.memory = o.config;
  mp.render.view.width = mp.render.view.height = o.pixels;
  mp.render.view.perspective = o.perspective;
  mp.render.previewing = o.previewing;
  mp.render.early_termination = o.early;
  if (o.threshold_given) mp.render.threshold = o.threshold;
  mp.render.lut = render::default_lut();
  if (o.volume == "marschner-lobb") mp.render.lut[1] = LutEntry{220, 200, 120, 40, 120};
  return sc;
}

// Results go to a staging directory next to DIR and move into DIR only when every file is
// written, so that a failed run leaves no half-written results (docs/scenarios.md).
class ResultDirectory {
 public:
  explicit ResultDirectory(const std::string& dir) : dir_(dir) {
    namespace fs = std::filesystem;
    const fs::path d(dir);
    std::error_code ec;
    if (fs::exists(d, ec)) {
      if (!fs::is_directory(d, ec) || access(dir.c_str(), W_OK) != 0)
        throw std::runtime_error("--out: " + dir + " is not a writable directory");
    } else {
      const fs::path parent = d.parent_path().empty() ? fs::path(".") : d.parent_path();
      if (!fs::is_directory(parent, ec) || access(parent.c_str(), W_OK) != 0)
        throw std::runtime_error("--out: the directory " + parent.string() + " does not exist or is not writable");
    }
    staging_ = dir + ".part-" + std::to_string(getpid());
    fs::remove_all(staging_, ec);
    if (!fs::create_directory(staging_, ec)) throw std::runtime_error("--out: cannot create " + staging_);
  }
  ~ResultDirectory() {
    std::error_code ec;
    if (!staging_.empty()) std::filesystem::remove_all(staging_, ec);
  }
  std::string staged(const std::string& file) const { return staging_ + "/" + file; }
  std::string final_path(const std::string& file) const { return dir_ + "/" + file; }
  // Moves the staged files into DIR (the whole directory at once when DIR is new).
  void commit() {
    namespace fs = std::filesystem;
    std::error_code ec;
    if (!fs::exists(dir_, ec)) {
      fs::rename(staging_, dir_, ec);
      if (ec) throw std::runtime_error("--out: cannot move the results into " + dir_);
    } else {
      for (const auto& e : fs::directory_iterator(staging_)) {
        fs::rename(e.path(), fs::path(dir_) / e.path().filename(), ec);
        if (ec) throw std::runtime_error("--out: cannot move " + e.path().filename().string() + " into " + dir_);
      }
      fs::remove(staging_, ec);
    }
    staging_.clear();
  }

 private:
  std::string dir_, staging_;
};

// A progress line on stderr while a frame renders (only when stderr is a terminal).
class ProgressBar {
 public:
  explicit ProgressBar(bool on) : on_(on && isatty(fileno(stderr))) {}
  void phase(const char* what) {
    if (on_) std::fprintf(stderr, "\r\033[K  %s ...", what);
  }
  void pixels(std::uint64_t done, std::uint64_t total) {
    if (!on_) return;
    const auto now = std::chrono::steady_clock::now();
    if (!started_) {
      start_ = now;
      started_ = true;
    }
    const double s = std::chrono::duration<double>(now - start_).count();
    const double rate = s > 0 ? done / s : 0.0;
    const int width = 30, filled = total ? static_cast<int>(width * done / total) : 0;
    std::fprintf(stderr, "\r\033[K  frame [%s%s] %llu of %llu pixels, %.0f pixels/s, %s left",
                 std::string(static_cast<std::size_t>(filled), '#').c_str(),
                 std::string(static_cast<std::size_t>(width - filled), '.').c_str(),
                 static_cast<unsigned long long>(done), static_cast<unsigned long long>(total), rate,
                 rate > 0 ? (std::to_string(static_cast<long long>((total - done) / rate)) + " s").c_str() : "?");
  }
  void done() {
    if (on_) std::fprintf(stderr, "\r\033[K");
  }

 private:
  bool on_;
  bool started_ = false;
  std::chrono::steady_clock::time_point start_;
};

// One frame of the machine against the golden renderer, written to DIR with its statistics.
int run_frame(const scenario::Scenario& sc, const std::string& out, bool progress = true) {
  const scenario::VolumeSpec& vs = sc.volume;
  // A volume from files fixes clen; read it first, so that a bad file fails at once.
  Volume from_file;
  if (vs.kind == "nifti") {
    const Samples v = read_nifti(vs.file);
    if (vs.labels.empty()) {
      from_file = make_volume(vs.file, v);
    } else {
      const Samples l = read_nifti(vs.labels);
      from_file = make_volume(vs.file, v, &l, vs.labels, vs.remap_labels);
    }
  }
  machine::MachineParams mp = sc.machine;
  if (vs.kind == "nifti") mp.memory.clen = from_file.clen;
  Geometry g;
  try {
    g = make_geometry(mp.memory);
  } catch (const ConfigError& e) {  // a scenario checks p and ilv against clen; a file's clen is known only now
    if (vs.kind != "nifti") throw;
    throw std::runtime_error(vs.file + ": the volume pads to " + std::to_string(from_file.clen) + "^3, too small for machine." +
                             e.what());
  }
  ResultDirectory results(out);  // fails before the long work if the results cannot be written
  const std::string source = vs.kind != "nifti" ? vs.kind : vs.file + (vs.labels.empty() ? "" : " + " + vs.labels);
  const int pixels = mp.render.view.width;
  std::printf("DIV2A machine: %d^3 %s, p %d, ilv %d (sclen %d), %dx%d pixels, %s view, previewing %s, early termination %s\n",
              g.clen, source.c_str(), g.p, g.ilv, g.sclen, pixels, pixels, mp.render.view.perspective ? "perspective" : "parallel",
              mp.render.previewing ? "on" : "off", mp.render.early_termination ? "on" : "off");
  std::fflush(stdout);
  ProgressBar bar(progress);
  bar.phase("making the volume");
  const Volume volume = vs.kind != "nifti" ? generated_volume(vs, g.clen) : std::move(from_file);
  bar.phase("golden renderer");
  const auto t0 = std::chrono::steady_clock::now();  // the golden renderer's time, not the volume's
  golden::RenderStats gs;
  const Image want = golden::render(volume, mp.render, &gs);
  const auto t1 = std::chrono::steady_clock::now();
  bar.phase("loading the voxel processors");
  std::unique_ptr<machine::Div2aMachine> built;
  try {  // the rules that need the machine itself (a fault's voxel must be stored where it is flipped)
    built = std::make_unique<machine::Div2aMachine>("div2a", mp, volume);
  } catch (const ConfigError& e) {
    throw std::runtime_error((sc.file.empty() ? std::string("div2a") : sc.file) + ": " + e.what());
  }
  machine::Div2aMachine& m = *built;
  std::unique_ptr<TraceRecorder> events;
  if (sc.trace.events) {
    TraceRecorder::Filter f;
    f.processors = sc.trace.processors;
    f.from_ns = sc.trace.from_us * 1e3;
    f.to_ns = sc.trace.to_us * 1e3;
    f.max_events = static_cast<std::uint64_t>(sc.trace.max_events);
    events = std::make_unique<TraceRecorder>(f, g.p);
    m.set_event_trace(events.get());
  }
  if (sc.trace.vcd)
    m.enable_waveforms(results.staged("vp"), sc.trace.processors, static_cast<std::uint64_t>(sc.trace.vcd_from_cycle),
                       static_cast<std::uint64_t>(sc.trace.vcd_cycles));
  m.set_progress([&bar](std::uint64_t done, std::uint64_t total) { bar.pixels(done, total); });
  const auto t2 = std::chrono::steady_clock::now();
  const Image got = m.render_frame();
  const auto t3 = std::chrono::steady_clock::now();
  bar.done();
  const machine::FrameStats& s = m.stats();
  scenario::RunCheck check;
  for (std::size_t i = 0; i < want.rgba.size(); ++i) check.values_differing += got.rgba[i] != want.rgba[i];
  check.bit_identical = check.values_differing == 0 && got.rgba.size() == want.rgba.size();
  check.each_pixel_once = s.rays_finished == s.rays_started && s.rays_started + s.background == s.pixels &&
                          s.pixels_written_twice == 0 && s.messages_received == s.messages;
  check.points_previewed = gs.points_previewed;
  check.points_shaded = gs.points_shaded;
  check.diagnoses = s.diagnoses;
  // A frame that differs, or a scenario that asks: every bank word against the golden addressing.
  if (!check.bit_identical || mp.checks.memory) {
    bar.phase("checking the voxel memories against the golden addressing");
    check.memory_checked = true;
    for (int i = 0; i < g.p; ++i) {
      const checks::MemoryCheck mc = checks::check_voxel_memory(volume, m.image_processor(i).voxel_processor);
      check.memory_words_checked += mc.words_checked;
      check.memory_words_wrong += mc.wrong;
      check.diagnoses.insert(check.diagnoses.end(), mc.reports.begin(), mc.reports.end());
    }
    bar.done();
  }
  const nlohmann::ordered_json stats = scenario::frame_statistics(sc, source, m, check);

  const double frame = stats["frame_ms"].get<double>();
  std::printf("  frame: %.3f ms simulated = %.1f frames per second; bounded by %s\n", frame,
              stats["frames_per_second"].get<double>(), stats["bound_by"].get<std::string>().c_str());
  const double vpt = stats["busiest_voxel_processor_ms"].get<double>();
  std::printf("  busiest: DSP %.3f ms of work (and %.3f ms polling its voxel processor), voxel processor %.3f ms (%.1f frames/s if it alone bounded), link %.3f ms, bus %.3f ms\n",
              stats["busiest_dsp_work_ms"].get<double>(), stats["its_polling_ms"].get<double>(), vpt,
              vpt > 0 ? 1e3 / vpt : 0.0, stats["busiest_link_ms"].get<double>(), stats["bus_ms"].get<double>());
  std::printf("  rays %llu started, %llu finished, %llu background; %llu ray messages, %llu hops, %llu hand-overs within a processor; %llu points previewed, %llu shaded (golden)\n",
              static_cast<unsigned long long>(s.rays_started), static_cast<unsigned long long>(s.rays_finished),
              static_cast<unsigned long long>(s.background), static_cast<unsigned long long>(s.messages),
              static_cast<unsigned long long>(s.hops), static_cast<unsigned long long>(s.local_handovers),
              static_cast<unsigned long long>(gs.points_previewed), static_cast<unsigned long long>(gs.points_shaded));
  std::printf("%s", scenario::summary(stats).c_str());
  std::printf("  loading (before the frame): %.1f ms, the volume's broadcast on the bus %.1f ms, the stores %.1f ms\n",
              s.load_time.to_seconds() * 1e3, s.broadcast_time.to_seconds() * 1e3,
              s.load_cycles * mp.vp_clock_period_ns * 1e-6);
  std::printf("  image: %s the golden renderer (%zu values differ); every pixel once: %s\n",
              check.bit_identical ? "bit-identical to" : "DIFFERENT from", check.values_differing,
              check.each_pixel_once ? "yes" : "NO");
  std::printf("  wall time: golden %.2f s, machine load %.2f s, machine frame %.2f s\n",
              std::chrono::duration<double>(t1 - t0).count(), std::chrono::duration<double>(t2 - t1).count(),
              std::chrono::duration<double>(t3 - t2).count());
  for (const std::string& f : s.faults_injected) std::printf("  fault injected: %s\n", f.c_str());
  if (check.memory_checked)
    std::printf("  memory check: %llu words against the golden addressing, %llu wrong\n",
                static_cast<unsigned long long>(check.memory_words_checked),
                static_cast<unsigned long long>(check.memory_words_wrong));
  for (const std::string& d : check.diagnoses) std::fprintf(stderr, "div2a: %s\n", d.c_str());
  std::vector<std::string> written = {"frame.exr", "frame.png", "stats.json"};
  write_exr(results.staged("frame.exr"), got);
  write_png(results.staged("frame.png"), got);
  write_text_file(results.staged("stats.json"), stats.dump(2) + "\n");
  if (events) {
    const std::uint64_t bytes = events->write(results.staged("trace.json"));
    std::printf("  trace: %llu events, %llu bytes%s\n", static_cast<unsigned long long>(events->events()),
                static_cast<unsigned long long>(bytes),
                events->dropped() ? (", " + std::to_string(events->dropped()) + " events over trace.max_events left out").c_str() : "");
    written.push_back("trace.json");
  }
  for (const auto& w : m.finish_waveforms()) {
    const std::string file = w.first.substr(w.first.rfind('/') + 1);
    std::printf("  waveform: %s, %llu bytes\n", file.c_str(), static_cast<unsigned long long>(w.second));
    written.push_back(file);
  }
  results.commit();
  std::string list;
  for (const std::string& f : written) list += (list.empty() ? "" : ", ") + f;
  std::printf("  wrote %s/: %s\n", out.c_str(), list.c_str());
  return check.bit_identical && check.each_pixel_once && check.diagnoses.empty() ? 0 : 1;
}

// div2a sweep SCENARIO [--out DIR] [--jobs N]: every point of the scenario's "sweep" as a run of
// its own (`div2a run` in a child process, up to N at once), one CSV row per run. A run that
// fails is a row with its error and does not stop the others.
int sweep_command(int argc, char** argv) {
  if (argc < 3) usage_error("sweep: needs a scenario file (see div2a sweep --help)");
  if (std::string(argv[2]) == "--help" || std::string(argv[2]) == "-h") {
    std::printf("usage: div2a sweep SCENARIO.json [--out DIR] [--jobs N]\n"
                "Runs every combination of the scenario's \"sweep\" lists (key.path: [values]) and writes DIR/sweep.csv.\n");
    return 0;
  }
  const std::string file = argv[2];
  std::string dir = "results/sweep";
  long jobs = sysconf(_SC_NPROCESSORS_ONLN);
  for (int i = 3; i < argc; ++i) {
    const std::string a = argv[i];
    if (a != "--out" && a != "--jobs") usage_error("unknown option '" + a + "' (see div2a sweep --help)");
    if (i + 1 >= argc) usage_error(a + ": needs a value (see div2a sweep --help)");
    if (a == "--out") dir = argv[++i];
    else if (a == "--jobs") jobs = parse_int("--jobs", argv[++i], 1, 64);
    else usage_error("unknown option '" + a + "' (see div2a sweep --help)");
  }
  std::vector<std::vector<std::string>> points;
  try {
    scenario::load(file);  // the base scenario must be valid
    points = scenario::sweep_points(file);
    // A sweep key that names no parameter fails every point alike: say so once, before running.
    // (A value that breaks a rule for some points only is that run's failure, in its row.)
    try {
      scenario::load(file, points.front());
    } catch (const scenario::ScenarioError& e) {
      if (std::string(e.what()).find(": unknown key") != std::string::npos) throw;
    }
  } catch (const std::exception& e) {
    std::fprintf(stderr, "div2a: %s\n", e.what());
    return 2;
  }
  if (access(dir.c_str(), W_OK) != 0) {
    std::fprintf(stderr, "div2a: --out: the directory %s does not exist or is not writable\n", dir.c_str());
    return 2;
  }
  char self[4096];
  const ssize_t n = readlink("/proc/self/exe", self, sizeof self - 1);
  if (n <= 0) {
    std::fprintf(stderr, "div2a: cannot find its own executable\n");
    return 2;
  }
  self[n] = '\0';
  std::vector<int> status(points.size(), -1);
  std::map<pid_t, std::size_t> running;
  std::size_t next = 0, done = 0;
  auto launch = [&](std::size_t i) {
    const std::string prefix = dir + "/run" + std::to_string(i);
    std::vector<std::string> args = {self, "run", file, "--out", prefix, "--no-progress"};
    for (const std::string& s : points[i]) {
      args.push_back("--set");
      args.push_back(s);
    }
    const pid_t pid = fork();
    if (pid == 0) {
      const std::string log = prefix + ".log";
      FILE* f = std::freopen(log.c_str(), "w", stdout);
      if (f) dup2(fileno(stdout), fileno(stderr));
      std::vector<char*> cargs;
      for (auto& a : args) cargs.push_back(a.data());
      cargs.push_back(nullptr);
      execv(self, cargs.data());
      _exit(127);
    }
    running[pid] = i;
  };
  const auto sweep_start = std::chrono::steady_clock::now();
  while (done < points.size()) {
    while (next < points.size() && running.size() < static_cast<std::size_t>(jobs)) launch(next++);
    int st = 0;
    const pid_t pid = wait(&st);
    if (pid < 0) break;
    const std::size_t i = running[pid];
    running.erase(pid);
    status[i] = WIFEXITED(st) ? WEXITSTATUS(st) : 128;
    ++done;
    if (isatty(fileno(stderr))) {
      const double el = std::chrono::duration<double>(std::chrono::steady_clock::now() - sweep_start).count();
      std::fprintf(stderr, "\r\033[Ksweep: %zu of %zu runs done, %.1f runs/min, %.0f s left", done, points.size(),
                   60.0 * done / el, el / done * (points.size() - done));
    }
  }
  if (isatty(fileno(stderr))) std::fprintf(stderr, "\n");
  // One row per run: its parameters, its status and the frame's figures.
  std::string csv = "run,parameters,status,vp_clock_period_ns,frame_ms,frames_per_second,bound_by,busiest_dsp_work_ms,busiest_voxel_processor_ms,busiest_link_ms,bus_ms,bus_utilisation,messages,bit_identical_to_golden,error\n";
  int failed = 0;
  for (std::size_t i = 0; i < points.size(); ++i) {
    std::string params;
    for (const std::string& s : points[i]) params += (params.empty() ? "" : " ") + s;
    for (char& c : params)
      if (c == '"') c = '\'';
    const std::string prefix = dir + "/run" + std::to_string(i);
    std::string row = std::to_string(i) + ",\"" + params + "\"," + (status[i] == 0 ? "ok" : "failed");
    std::ifstream js(prefix + "/stats.json");
    nlohmann::json j;
    bool have = false;
    if (status[i] == 0 && js) {
      try {
        js >> j;
        have = true;
      } catch (const std::exception&) {
      }
    }
    if (have) {
      row += "," + j["vp_clock_period_ns"].dump() + "," + j["frame_ms"].dump() + "," + j["frames_per_second"].dump() + "," + j["bound_by"].dump() + "," +
             j["busiest_dsp_work_ms"].dump() + "," + j["busiest_voxel_processor_ms"].dump() + "," +
             j["busiest_link_ms"].dump() + "," + j["bus_ms"].dump() + "," + j["bus"]["utilisation"].dump() + "," +
             j["messages"].dump() + "," + j["bit_identical_to_golden"].dump() + ",";
    } else {
      ++failed;
      std::ifstream lg(prefix + ".log");
      std::string line, last;
      while (std::getline(lg, line))
        if (line.rfind("div2a:", 0) == 0) last = line;
      for (char& c : last)
        if (c == '"' || c == ',') c = ' ';
      row += ",,,,,,,,,,,,\"" + last + "\"";
    }
    csv += row + "\n";
    std::remove((prefix + "/frame.exr").c_str());  // a sweep keeps the figures, not every frame
    std::remove((prefix + "/frame.png").c_str());
  }
  write_text_file(dir + "/sweep.csv", csv);
  std::printf("sweep: %zu runs, %d failed; wrote %s/sweep.csv\n", points.size(), failed, dir.c_str());
  for (std::size_t i = 0; i < points.size(); ++i)
    if (status[i] != 0) {
      std::string params;
      for (const std::string& s : points[i]) params += " " + s;
      std::printf("  run %zu failed:%s (see %s/run%zu.log)\n", i, params.c_str(), dir.c_str(), i);
    }
  return failed == 0 ? 0 : 1;
}

// The clock each memory path allows (figures 3.7 and 3.8), for a scenario's SRAM and clock or
// for the defaults: Tmin per option and corner, the scenario's slack, and Tmin against SRAM access
// time (docs/clocking.md).
void print_clocking_table(const machine::MachineParams& mp, bool from_scenario) {
  const timing::MemoryPathDelays d = mp.delays();
  print_clocking(mp.sram_access_ns);
  if (from_scenario) {
    const double tmin = timing::tmin_ns(d, mp.r3, mp.corner, mp.sram_access_ns);
    std::printf("the scenario: figure %s, %s corner: Tmin %.2f ns, clock period %.2f ns (%.1f MHz), slack %.2f ns\n",
                mp.r3 == vp::R3Placement::External ? "3.8 (R3 external)" : "3.7 (R3 inside the AG)",
                timing::corner_name(mp.corner), tmin, mp.vp_clock_period_ns, 1e3 / mp.vp_clock_period_ns,
                mp.vp_clock_period_ns - tmin);
  }
  std::printf("\nTmin (ns) against SRAM access time\n%8s %12s %12s %12s %12s\n", "SRAM ns", "3.8 max", "3.7 max",
              "3.8 typical", "3.7 typical");
  for (int ns = 10; ns <= 35; ns += 5) {
    std::printf("%8d", ns);
    for (timing::Corner c : {timing::Corner::Max, timing::Corner::Typical})
      for (vp::R3Placement r : {vp::R3Placement::External, vp::R3Placement::InsideAddressGenerator})
        std::printf(" %12.2f", timing::tmin_ns(d, r, c, ns));
    std::printf("\n");
  }
  std::printf("(frames per second against SRAM access time: div2a sweep scenarios/sweep_sram.json)\n");
}

// div2a run|validate|clocking SCENARIO [--set key=value]... [--out DIR] [--no-progress].
int scenario_command(int argc, char** argv) {
  const std::string cmd = argv[1];
  if (argc < 3 && cmd != "clocking") usage_error(cmd + ": needs a scenario file (see div2a " + cmd + " --help)");
  if (argc < 3 || std::string(argv[2]) == "--help" || std::string(argv[2]) == "-h") {
    if (cmd == "run")
      std::printf("usage: div2a run SCENARIO.json [--set key.path=value]... [--out DIR] [--no-progress]\n"
                  "Renders the scenario's frame on the machine, checks it bit for bit against the golden renderer and\n"
                  "writes DIR/frame.exr, frame.png, stats.json (docs/statistics.md) and, when the scenario's \"trace\"\n"
                  "asks for them, trace.json (Chrome trace events) and vp<i>.vcd (default DIR: results/<scenario file>).\n"
                  "A progress bar goes to stderr when it is a terminal. Exit 0: bit-identical and every pixel once;\n"
                  "1: the check failed; 2: bad input.\n");
    else if (cmd == "validate")
      std::printf("usage: div2a validate SCENARIO.json [--set key.path=value]...\n"
                  "Checks the scenario (keys, types, ranges, joint rules such as the subcube size and the memory\n"
                  "path's timing) without running it. docs/scenarios.md lists every key.\n");
    else
      std::printf("usage: div2a clocking [SCENARIO.json] [--set key.path=value]...\n"
                  "Prints Tmin of the memory path for figures 3.7 and 3.8 in each corner for the scenario's SRAM\n"
                  "access time (default 20 ns), the scenario's clock period and slack, and Tmin against SRAM access\n"
                  "time from 10 to 35 ns (docs/clocking.md).\n");
    if (cmd == "clocking" && argc < 3) {
      print_clocking_table(machine::MachineParams{}, false);
      return 0;
    }
    return 0;
  }
  std::vector<std::string> sets;
  std::string out;
  bool progress = true;
  for (int i = 3; i < argc; ++i) {
    const std::string a = argv[i];
    if (a == "--no-progress" && cmd == "run") {
      progress = false;
      continue;
    }
    if (a != "--set" && !(a == "--out" && cmd == "run"))
      usage_error("unknown option '" + a + "' (see div2a " + cmd + " --help)");
    if (i + 1 >= argc) usage_error(a + ": needs a value (see div2a " + cmd + " --help)");
    if (a == "--set") sets.push_back(argv[++i]);
    else if (a == "--out" && cmd == "run") out = argv[++i];
    else usage_error("unknown option '" + a + "' (see div2a " + cmd + " --help)");
  }
  try {
    const scenario::Scenario sc = scenario::load(argv[2], sets);
    if (cmd == "validate") {
      std::printf("%s: valid (%s, %d^3, p %d, ilv %d, %d^2 pixels)\n", argv[2], sc.volume.kind.c_str(), sc.volume.clen,
                  sc.machine.memory.p, sc.machine.memory.ilv, sc.machine.render.view.width);
      return 0;
    }
    if (cmd == "clocking") {
      print_clocking_table(sc.machine, true);
      return 0;
    }
    if (out.empty()) {  // results/<the scenario file's name>
      std::string base = argv[2];
      base = base.substr(base.rfind('/') == std::string::npos ? 0 : base.rfind('/') + 1);
      if (base.size() > 5 && base.compare(base.size() - 5, 5, ".json") == 0) base.resize(base.size() - 5);
      out = "results/" + base;
    }
    return run_frame(sc, out, progress);
  } catch (const std::exception& e) {
    std::fprintf(stderr, "div2a: %s\n", e.what());
    return 2;
  }
}

int sc_main(int argc, char** argv) {
  if (argc > 1) {
    const std::string c = argv[1];
    if (c == "run" || c == "validate" || c == "clocking") return scenario_command(argc, argv);
    if (c == "sweep") return sweep_command(argc, argv);
  }
  Options o = parse(argc, argv);
  if (o.clocking) {
    print_clocking(o.sram_ns);
    return 0;
  }
  if (!o.vp_check) {
    if (!o.volume_given) o.volume = "head";
    try {
      return run_frame(from_options(o), o.out);
    } catch (const std::exception& e) {  // ConfigError, VolumeError, file errors: one line each
      std::fprintf(stderr, "div2a: %s\n", e.what());
      return 2;
    }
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
    const std::vector<Instruction> load = store_program(volume);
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
  } catch (const std::exception& e) {  // ConfigError and the rest: one line
    std::fprintf(stderr, "div2a: %s\n", e.what());
    return 2;
  }
}
