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
  std::string out = "results/frame";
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
      "usage: div2a [--clen N] [--p P] [--ilv I] [--pixels W] [--volume head|sphere|marschner-lobb|smooth|random]\n"
      "             [--perspective] [--no-previewing] [--no-early-termination] [--threshold T] [--out PREFIX]\n"
      "       div2a --nifti FILE [--labels FILE] [--remap-labels] ... (a real volume; clen follows from it)\n"
      "       div2a --vp-check [--clen N] [--p P] [--ilv I] [--proc K] [--rays R] [--seed S] [--vcd FILE]\n"
      "       div2a --clocking [--sram-ns N]\n"
      "       div2a run SCENARIO.json [--set key.path=value]... [--out PREFIX]; div2a validate SCENARIO.json\n"
      "       div2a sweep SCENARIO.json [--out DIR] [--jobs N]\n"
      "Renders one frame of the DIV2A machine (default: the paper's 256^3, p 16, 256^2 pixels on the\n"
      "head phantom), checks it bit for bit against the golden renderer, writes PREFIX.exr, .png and\n"
      "_stats.json (default results/frame) and prints the headline numbers.\n"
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
    if (i + 1 >= argc) usage_error(a + ": needs a value (see --help)");
    const char* v = argv[++i];
    if (a == "--clen") o.config.clen = static_cast<int>(parse_int("--clen", v, 1, 1 << 20));
    else if (a == "--p") o.config.p = static_cast<int>(parse_int("--p", v, 1, 1 << 20));
    else if (a == "--ilv") o.config.ilv = static_cast<int>(parse_int("--ilv", v, 1, 1 << 20));
    else if (a == "--proc") o.processor = static_cast<int>(parse_int("--proc", v, 0, 1 << 20));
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

// One frame of the machine against the golden renderer, written out with its headline numbers.
int run_frame(const scenario::Scenario& sc, const std::string& out) {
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
  const Geometry g = make_geometry(mp.memory);
  // Fail before the long work if the results cannot be written.
  const std::string::size_type slash = out.rfind('/');
  const std::string dir = slash == std::string::npos ? "." : out.substr(0, slash == 0 ? 1 : slash);
  if (access(dir.c_str(), W_OK) != 0)
    throw std::runtime_error("--out: the directory " + dir + " does not exist or is not writable");
  const std::string source = vs.kind != "nifti" ? vs.kind : vs.file + (vs.labels.empty() ? "" : " + " + vs.labels);
  const int pixels = mp.render.view.width;
  std::printf("DIV2A machine: %d^3 %s, p %d, ilv %d (sclen %d), %dx%d pixels, %s view, previewing %s, early termination %s\n",
              g.clen, source.c_str(), g.p, g.ilv, g.sclen, pixels, pixels, mp.render.view.perspective ? "perspective" : "parallel",
              mp.render.previewing ? "on" : "off", mp.render.early_termination ? "on" : "off");
  const auto t0 = std::chrono::steady_clock::now();
  const Volume volume = vs.kind != "nifti" ? generated_volume(vs, g.clen) : std::move(from_file);
  golden::RenderStats gs;
  const Image want = golden::render(volume, mp.render, &gs);
  const auto t1 = std::chrono::steady_clock::now();
  machine::Div2aMachine m("div2a", mp, volume);
  const auto t2 = std::chrono::steady_clock::now();
  const Image got = m.render_frame();
  const auto t3 = std::chrono::steady_clock::now();
  const machine::FrameStats& s = m.stats();
  std::size_t differ = 0;
  for (std::size_t i = 0; i < want.rgba.size(); ++i) differ += got.rgba[i] != want.rgba[i];
  const bool conserved = s.rays_finished == s.rays_started && s.rays_started + s.background == s.pixels &&
                         s.pixels_written_twice == 0 && s.messages_received == s.messages;
  // What bounds the frame: the busiest DSP, voxel processor, link direction, or the bus.
  // A DSP polling an empty result FIFO waits on its voxel processor: that is not DSP work.
  double dsp = 0, dsp_wait = 0, vpt = 0, link = 0;
  for (int i = 0; i < g.p; ++i) {
    const auto& st = m.image_processor(i).stats();
    if (st.dsp_busy.to_seconds() - st.dsp_polling.to_seconds() > dsp) {
      dsp = st.dsp_busy.to_seconds() - st.dsp_polling.to_seconds();
      dsp_wait = st.dsp_polling.to_seconds();
    }
    vpt = std::max(vpt, s.vp_busy_cycles[static_cast<std::size_t>(i)] * mp.vp_clock_period_ns * 1e-9);
    if (g.p > 1)
      for (int d = 0; d < 2; ++d) link = std::max(link, m.link(i).direction(d).busy_time.to_seconds());
  }
  const double bus = m.bus().busy_time().to_seconds(), frame = s.frame_time.to_seconds();
  const char* bound = dsp >= vpt && dsp >= link && dsp >= bus ? "the ray tracing processors (DSPs)"
                      : vpt >= link && vpt >= bus           ? "the voxel processors"
                      : link >= bus                         ? "the ring links"
                                                            : "the central bus";
  std::printf("  frame: %.3f ms simulated = %.1f frames per second; bounded by %s\n", frame * 1e3,
              frame > 0 ? 1.0 / frame : 0.0, bound);
  std::printf("  busiest: DSP %.3f ms of work (and %.3f ms polling its voxel processor), voxel processor %.3f ms (%.1f frames/s if it alone bounded), link %.3f ms, bus %.3f ms\n",
              dsp * 1e3, dsp_wait * 1e3, vpt * 1e3, vpt > 0 ? 1.0 / vpt : 0.0, link * 1e3, bus * 1e3);
  std::printf("  rays %llu started, %llu finished, %llu background; %llu ray messages, %llu hops; %llu points previewed, %llu shaded (golden)\n",
              static_cast<unsigned long long>(s.rays_started), static_cast<unsigned long long>(s.rays_finished),
              static_cast<unsigned long long>(s.background), static_cast<unsigned long long>(s.messages),
              static_cast<unsigned long long>(s.hops), static_cast<unsigned long long>(gs.points_previewed),
              static_cast<unsigned long long>(gs.points_shaded));
  std::printf("  loading (before the frame): %.1f ms, the volume's broadcast on the bus %.1f ms, the stores %.1f ms\n",
              s.load_time.to_seconds() * 1e3, s.broadcast_time.to_seconds() * 1e3,
              s.load_cycles * mp.vp_clock_period_ns * 1e-6);
  std::printf("  image: %s the golden renderer (%zu values differ); every pixel once: %s\n",
              differ == 0 ? "bit-identical to" : "DIFFERENT from", differ, conserved ? "yes" : "NO");
  std::printf("  wall time: golden %.2f s, machine load %.2f s, machine frame %.2f s\n",
              std::chrono::duration<double>(t1 - t0).count(), std::chrono::duration<double>(t2 - t1).count(),
              std::chrono::duration<double>(t3 - t2).count());
  write_exr(out + ".exr", got);
  write_png(out + ".png", got);
  std::string name;  // the volume's name, escaped for JSON
  for (char c : source) {
    if (c == '"' || c == '\\') name.push_back('\\');
    if (static_cast<unsigned char>(c) >= 0x20) name.push_back(c);
  }
  std::vector<char> json(4096 + name.size());
  std::snprintf(json.data(), json.size(),
                "{\n  \"clen\": %d, \"p\": %d, \"ilv\": %d, \"pixels\": %d, \"volume\": \"%s\",\n"
                "  \"frame_ms\": %.6f, \"frames_per_second\": %.4f, \"bound_by\": \"%s\",\n"
                "  \"busiest_dsp_work_ms\": %.6f, \"its_polling_ms\": %.6f, \"busiest_voxel_processor_ms\": %.6f, \"busiest_link_ms\": %.6f, \"bus_ms\": %.6f,\n"
                "  \"rays_started\": %llu, \"rays_finished\": %llu, \"background\": %llu, \"messages\": %llu, \"hops\": %llu,\n"
                "  \"load_ms\": %.6f, \"broadcast_ms\": %.6f, \"vp_clock_period_ns\": %.4f,\n"
                "  \"bit_identical_to_golden\": %s, \"each_pixel_once\": %s\n}\n",
                g.clen, g.p, g.ilv, pixels, name.c_str(), frame * 1e3, frame > 0 ? 1.0 / frame : 0.0, bound,
                dsp * 1e3, dsp_wait * 1e3, vpt * 1e3, link * 1e3, bus * 1e3, static_cast<unsigned long long>(s.rays_started),
                static_cast<unsigned long long>(s.rays_finished), static_cast<unsigned long long>(s.background),
                static_cast<unsigned long long>(s.messages), static_cast<unsigned long long>(s.hops),
                s.load_time.to_seconds() * 1e3, s.broadcast_time.to_seconds() * 1e3, mp.vp_clock_period_ns,
                differ == 0 ? "true" : "false", conserved ? "true" : "false");
  write_text_file(out + "_stats.json", json.data());
  std::printf("  wrote %s.exr, %s.png, %s_stats.json\n", out.c_str(), out.c_str(), out.c_str());
  return differ == 0 && conserved ? 0 : 1;
}

// div2a sweep SCENARIO [--out DIR] [--jobs N]: every point of the scenario's "sweep" as a run of
// its own (`div2a run` in a child process, up to N at once), one CSV row per run. A run that
// fails is a row with its error and does not stop the others.
int sweep_command(int argc, char** argv) {
  if (argc < 3 || std::string(argv[2]) == "--help") {
    std::printf("usage: div2a sweep SCENARIO.json [--out DIR] [--jobs N]\n"
                "Runs every combination of the scenario's \"sweep\" lists (key.path: [values]) and writes DIR/sweep.csv.\n");
    return argc < 3 ? 2 : 0;
  }
  const std::string file = argv[2];
  std::string dir = "results/sweep";
  long jobs = sysconf(_SC_NPROCESSORS_ONLN);
  for (int i = 3; i < argc; ++i) {
    const std::string a = argv[i];
    if (i + 1 >= argc) usage_error(a + ": needs a value (see div2a sweep --help)");
    if (a == "--out") dir = argv[++i];
    else if (a == "--jobs") jobs = parse_int("--jobs", argv[++i], 1, 64);
    else usage_error("unknown option '" + a + "' (see div2a sweep --help)");
  }
  std::vector<std::vector<std::string>> points;
  try {
    scenario::load(file);  // the base scenario must be valid
    points = scenario::sweep_points(file);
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
    std::vector<std::string> args = {self, "run", file, "--out", prefix};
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
  while (done < points.size()) {
    while (next < points.size() && running.size() < static_cast<std::size_t>(jobs)) launch(next++);
    int st = 0;
    const pid_t pid = wait(&st);
    if (pid < 0) break;
    const std::size_t i = running[pid];
    running.erase(pid);
    status[i] = WIFEXITED(st) ? WEXITSTATUS(st) : 128;
    ++done;
    if (isatty(fileno(stderr))) std::fprintf(stderr, "\rsweep: %zu of %zu runs done", done, points.size());
  }
  if (isatty(fileno(stderr))) std::fprintf(stderr, "\n");
  // One row per run: its parameters, its status and the frame's figures.
  std::string csv = "run,parameters,status,vp_clock_period_ns,frame_ms,frames_per_second,bound_by,busiest_dsp_work_ms,busiest_voxel_processor_ms,busiest_link_ms,bus_ms,bit_identical_to_golden,error\n";
  int failed = 0;
  for (std::size_t i = 0; i < points.size(); ++i) {
    std::string params;
    for (const std::string& s : points[i]) params += (params.empty() ? "" : " ") + s;
    for (char& c : params)
      if (c == '"') c = '\'';
    const std::string prefix = dir + "/run" + std::to_string(i);
    std::string row = std::to_string(i) + ",\"" + params + "\"," + (status[i] == 0 ? "ok" : "failed");
    std::ifstream js(prefix + "_stats.json");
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
             j["busiest_link_ms"].dump() + "," + j["bus_ms"].dump() + "," + j["bit_identical_to_golden"].dump() + ",";
    } else {
      ++failed;
      std::ifstream lg(prefix + ".log");
      std::string line, last;
      while (std::getline(lg, line))
        if (line.rfind("div2a:", 0) == 0) last = line;
      for (char& c : last)
        if (c == '"' || c == ',') c = ' ';
      row += ",,,,,,,,,,\"" + last + "\"";
    }
    csv += row + "\n";
    std::remove((prefix + ".exr").c_str());  // a sweep keeps the figures, not every frame
    std::remove((prefix + ".png").c_str());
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

// div2a run SCENARIO [--set key=value]... [--out PREFIX]; div2a validate SCENARIO [--set ...].
int scenario_command(int argc, char** argv) {
  const std::string cmd = argv[1];
  if (argc < 3 || std::string(argv[2]) == "--help") {
    std::printf("usage: div2a %s SCENARIO.json [--set key.path=value]...%s\n", cmd.c_str(),
                cmd == "run" ? " [--out PREFIX]" : "");
    std::printf("%s\n", cmd == "run" ? "Renders the scenario's frame on the machine and checks it against the golden renderer."
                                      : "Checks the scenario (keys, types, ranges, joint rules) without running it.");
    return argc < 3 ? 2 : 0;
  }
  std::vector<std::string> sets;
  std::string out = "results/frame";
  for (int i = 3; i < argc; ++i) {
    const std::string a = argv[i];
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
    return run_frame(sc, out);
  } catch (const std::exception& e) {
    std::fprintf(stderr, "div2a: %s\n", e.what());
    return 2;
  }
}

int sc_main(int argc, char** argv) {
  if (argc > 1 && (std::string(argv[1]) == "run" || std::string(argv[1]) == "validate"))
    return scenario_command(argc, argv);
  if (argc > 1 && std::string(argv[1]) == "sweep") return sweep_command(argc, argv);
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
