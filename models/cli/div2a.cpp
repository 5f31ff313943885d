// div2a: the command line over the simulation library (models/simulation/): argument parsing
// (CLI11) and printing only. Every mode is a subcommand with its own --help; bad input is one line
// on stderr ("div2a: ..."), nothing on stdout, exit status 2.
#include <signal.h>
#include <unistd.h>

#include <cerrno>
#include <chrono>
#include <climits>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <string>
#include <vector>

#include <CLI/CLI.hpp>

#include "common/formats.hpp"
#include "common/text.hpp"
#include "scenario/scenario.hpp"
#include "scenario/scenario_keys.hpp"
#include "simulation/clocking.hpp"
#include "simulation/simulation.hpp"
#include "simulation/slurm.hpp"
#include "simulation/sweep.hpp"
#include "simulation/termination.hpp"
#include "simulation/vp_check.hpp"

using namespace div2a;

namespace {

const char* const kSubcommands = "run, validate, sweep, sensitivity, search, clocking, vp-check, netlist, keys, schema";
bool is_subcommand(const std::string& a) {
  return a == "run" || a == "validate" || a == "sweep" || a == "sensitivity" || a == "clocking" || a == "vp-check" ||
         a == "netlist" || a == "keys" || a == "schema";
}
int g_argc = 0;  // the command line, for the messages of parse errors
char** g_argv = nullptr;

[[noreturn]] void usage_error(const std::string& message) {
  std::fprintf(stderr, "div2a: %s\n", one_line(message).c_str());
  std::exit(2);
}

// An integer option's text, checked here so that the message names the flag, its range and what
// was given (CLI11's own conversion messages do not).
long parse_int(const std::string& flag, const std::string& text, long lo, long hi) {
  char* end = nullptr;
  errno = 0;
  const long v = std::strtol(text.c_str(), &end, 10);
  if (errno != 0 || end == text.c_str() || *end != '\0' || v < lo || v > hi)
    usage_error(flag + ": must be an integer from " + std::to_string(lo) + " to " + std::to_string(hi) + " (got '" + text + "')");
  return v;
}

// The flags of the old command line, gone: what replaces each.
const char* replacement(const std::string& flag) {
  static const std::pair<const char*, const char*> map[] = {
      {"--clen", "div2a run SCENARIO --set volume.clen=N"},
      {"--p", "div2a run SCENARIO --set machine.p=N"},
      {"--ilv", "div2a run SCENARIO --set machine.ilv=N"},
      {"--pixels", "div2a run SCENARIO --set view.pixels=N"},
      {"--volume", "div2a run SCENARIO --set volume.kind=KIND"},
      {"--perspective", "div2a run SCENARIO --set view.perspective=true"},
      {"--no-previewing", "div2a run SCENARIO --set render.previewing=false"},
      {"--no-early-termination", "div2a run SCENARIO --set render.early_termination=false"},
      {"--threshold", "div2a run SCENARIO --set render.threshold=T"},
      {"--nifti", "div2a run SCENARIO --set volume.kind=nifti --set volume.file=FILE"},
      {"--labels", "div2a run SCENARIO --set volume.labels=FILE"},
      {"--remap-labels", "div2a run SCENARIO --set volume.remap_labels=true"},
      {"--out", "div2a run SCENARIO --out DIR"},
      {"--vp-check", "div2a vp-check"},
      {"--proc", "div2a vp-check --proc K"},
      {"--rays", "div2a vp-check --rays R"},
      {"--seed", "div2a vp-check --seed S"},
      {"--vcd", "div2a vp-check --vcd FILE"},
      {"--clocking", "div2a clocking [SCENARIO]"},
      {"--sram-ns", "div2a clocking [SCENARIO] --set voxel_processor.sram_access_ns=N"},
  };
  for (const auto& [old, now] : map)
    if (flag == old) return now;
  return nullptr;
}

// CLI11's parse errors as one line that names the subcommand's help.
[[noreturn]] void parse_error(const CLI::ParseError& e, const std::string& cmd) {
  const std::string help = cmd.empty() ? "see div2a --help" : "see div2a " + cmd + " --help";
  std::string what = e.what();
  if (const auto* x = dynamic_cast<const CLI::ExtrasError*>(&e)) {
    // Name an option before a stray value: "--out x" given to validate is the option's fault.
    (void)x;
    std::string first;
    for (int i = 1; i < g_argc && first.empty(); ++i) {
      const std::string a = g_argv[i];
      if (a.rfind('-', 0) == 0 && what.find(a) != std::string::npos) first = a;
    }
    if (!first.empty()) usage_error("unknown option '" + first + "' (" + help + ")");
    first = what.substr(what.find(':') + 2);
    first = first.substr(0, first.find(' '));
    usage_error("unexpected argument '" + first + "' (" + help + ")");
  }
  if (dynamic_cast<const CLI::RequiredError*>(&e)) {
    if (cmd.empty()) usage_error(std::string("a subcommand is needed: ") + kSubcommands + " (" + help + ")");
    usage_error(cmd + ": needs a scenario file (" + help + ")");
  }
  if (dynamic_cast<const CLI::ArgumentMismatch*>(&e)) {  // "--set: 1 required TEXT missing"
    usage_error(what.substr(0, what.find(':')) + ": needs a value (" + help + ")");
  }
  usage_error(what + " (" + help + ")");
}

// A progress line on stderr while a frame renders (only when stderr is a terminal).
class ProgressBar {
 public:
  explicit ProgressBar(bool on) : on_(on && isatty(fileno(stderr))) {}
  void phase(simulation::Phase p) {
    if (!on_) return;
    if (p == simulation::Phase::Frame || p == simulation::Phase::Outputs) return done();
    std::fprintf(stderr, "\r\033[K  %s ...", simulation::phase_name(p));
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
                 std::string(static_cast<std::size_t>(width - filled), '.').c_str(), static_cast<unsigned long long>(done),
                 static_cast<unsigned long long>(total), rate,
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

// SIGTERM (Slurm's time limit, timeout), SIGINT (^C) and SIGHUP (a closed terminal): the staging
// directory being written goes, and a sweep's runs are told too (each removes its own), then the
// process dies of the signal as it would have. The library installs no handler (it runs in Python
// too); sweep children inherit this one across fork.
void termination_handler(int sig) {
  simulation::on_termination_signal(sig);
  struct sigaction dfl {};
  dfl.sa_handler = SIG_DFL;
  sigemptyset(&dfl.sa_mask);
  sigaction(sig, &dfl, nullptr);
  raise(sig);  // blocked while the handler runs: delivered, with the default action, as it returns
}

void install_termination_handlers() {
  for (const int sig : {SIGTERM, SIGINT, SIGHUP}) {
    struct sigaction old {};
    sigaction(sig, nullptr, &old);
    if (old.sa_handler == SIG_IGN) continue;  // nohup: an ignored signal stays ignored
    struct sigaction sa {};
    sa.sa_handler = termination_handler;
    sigemptyset(&sa.sa_mask);
    for (const int other : {SIGTERM, SIGINT, SIGHUP}) sigaddset(&sa.sa_mask, other);  // one clean-up at a time
    sigaction(sig, &sa, nullptr);
  }
}

// div2a's own absolute path (an array task runs it; it need not be on the PATH).
std::string own_executable() {
  char buf[PATH_MAX + 1];
  const ssize_t n = readlink("/proc/self/exe", buf, PATH_MAX);
  if (n <= 0) usage_error("--slurm: cannot find the div2a executable's path (/proc/self/exe)");
  return std::string(buf, static_cast<std::size_t>(n));
}

std::string working_directory() {
  char buf[PATH_MAX + 1];
  if (!getcwd(buf, sizeof buf)) usage_error("--slurm: cannot read the working directory");
  return buf;
}

// A failed point's pointer to the file that holds its cause (the run's log, else the Slurm task's output).
std::string see(const std::string& dir, std::size_t i) {
  const std::string f = simulation::failure_file(dir, i);
  return f.empty() ? " (no run" + std::to_string(i) + ".log or Slurm task output holds a cause: the run never started)"
                   : " (see " + f + ")";
}

void print_failed(const simulation::SweepRow& row, const std::string& dir) {
  std::string params;
  for (const std::string& s : row.parameters) params += " " + s;
  // A run that ended well but left no statistics to read: the cause is its stats.json, not its log.
  const std::string but = " ended with status 0 but ";
  const std::size_t at = row.error.find(but);
  const std::string where =
      at != std::string::npos ? " (" + dir + "/" + row.error.substr(at + but.size()) + ")" : see(dir, row.index);
  std::printf("  run %zu failed:%s%s\n", row.index, params.c_str(), where.c_str());
}

// A scenario file, or the defaults when none is given (clocking, vp-check).
scenario::Scenario load_or_defaults(const std::string& file, const std::vector<std::string>& sets) {
  return file.empty() ? scenario::load_text("{}", "(defaults)", sets) : scenario::load(file, sets);
}

// Everything the command line gives, whichever subcommand parses it.
struct Args {
  std::string file, out;
  std::vector<std::string> sets;
  bool no_progress = false;
  // sweep
  std::string jobs_text, points_text, chunk_text;
  bool list = false, gather = false, slurm = false, dry_run = false, wait = false, missing = false;
  std::vector<std::string> sbatch_options;
  // vp-check
  std::string proc_text = "0", rays_text = "4096", seed_text, threshold_text, volume, vcd;
  // netlist
  bool chips = false;
};

struct Subcommands {
  CLI::App *run, *validate, *sweep, *clocking, *vpc, *net, *keys, *schema;
  std::vector<CLI::App*> all() const { return {run, validate, sweep, clocking, vpc, net, keys, schema}; }
};

void add_scenario(CLI::App* c, Args& a, bool required) {
  CLI::Option* o = c->add_option("scenario", a.file, "the scenario (docs/scenarios.md)")->type_name("FILE.json");
  if (required) o->required();
}

void add_set(CLI::App* c, Args& a) {
  c->add_option("--set", a.sets, "override one key: key.path=value (the value in JSON, or a bare word)")
      ->type_name("KEY=VALUE")
      ->allow_extra_args(false);
}

CLI::App* add_run(CLI::App& app, Args& a) {
  CLI::App* run = app.add_subcommand("run", "render the scenario's frame and check it against the golden renderer");
  add_scenario(run, a, true);
  add_set(run, a);
  run->add_option("--out", a.out, "results directory (default div2a-out/<scenario file's name>, which git ignores)")
      ->type_name("DIR");
  run->add_flag("--no-progress", a.no_progress, "no progress bar on stderr");
  run->footer(
      "Renders the scenario's frame on the machine, checks it bit for bit against the golden renderer and\n"
      "writes DIR/frame.exr, frame.png, stats.json (docs/statistics.md) and, when the scenario's \"trace\"\n"
      "asks for them, trace.json (Chrome trace events) and vp<i>.vcd or .fst with its GTKWave layout\n"
      "vp<i>.gtkw (docs/traces.md). Without --out, DIR is div2a-out/<the file's name without .json> in\n"
      "the working directory: results/ is written only by scripts/regenerate_results.sh. A progress bar\n"
      "goes to stderr when it is a terminal. Exit 0: bit-identical and every pixel once; 1: a check\n"
      "failed; 2: bad input.");
  return run;
}

CLI::App* add_validate(CLI::App& app, Args& a) {
  CLI::App* validate = app.add_subcommand("validate", "check a scenario without running it");
  add_scenario(validate, a, true);
  add_set(validate, a);
  validate->footer(
      "Checks the scenario (keys, types, ranges, joint rules such as the subcube size and the memory\n"
      "path's timing) without running it, and every point of its sweep. docs/scenarios.md lists every key.");
  return validate;
}

CLI::App* add_sweep(CLI::App& app, Args& a) {
  CLI::App* sweep = app.add_subcommand("sweep", "run every point of the scenario's sweep lists");
  add_scenario(sweep, a, true);
  CLI::Option* out =
      sweep
          ->add_option("--out", a.out,
                       "directory for sweep.csv and each point's run<i>/ (default div2a-out/<scenario file's name>)")
          ->type_name("DIR");
  CLI::Option* jobs = sweep->add_option("--jobs", a.jobs_text, "runs at once (default: the machine's cores)")->type_name("N");
  CLI::Option* list = sweep->add_flag("--list", a.list, "print every point: <index><TAB>--set 'key=value' ...");
  CLI::Option* points = sweep
                            ->add_option("--points", a.points_text,
                                         "run (or with --slurm submit) only points I to J, or a list 0-3,7, into DIR/run<i>")
                            ->type_name("I[-J][,...]");
  CLI::Option* missing = sweep->add_flag("--missing", a.missing,
                                         "rerun (or with --slurm resubmit) the points in DIR without a good run, then gather");
  CLI::Option* gather = sweep->add_flag("--gather", a.gather, "write DIR/sweep.csv from the runs in DIR");
  CLI::Option* slurm = sweep->add_flag("--slurm", a.slurm, "submit the sweep as a Slurm array job (sbatch)");
  CLI::Option* chunk =
      sweep->add_option("--chunk", a.chunk_text, "points per array task (default: at most 1000 tasks)")->type_name("N");
  CLI::Option* dry = sweep->add_flag("--dry-run", a.dry_run, "print the sbatch script; submit nothing");
  CLI::Option* wait = sweep->add_flag("--wait", a.wait, "wait for the array's end, then gather");
  CLI::Option* sbopt =
      sweep->add_option("--sbatch-option", a.sbatch_options, "one more #SBATCH option (--sbatch-option=--time=30)")
          ->type_name("OPT")
          ->allow_extra_args(false);
  for (CLI::Option* x : {list, points, gather, slurm, missing})
    for (CLI::Option* y : {list, points, gather, slurm, missing})
      if (x != y && !(x == slurm && (y == points || y == missing)) && !(y == slurm && (x == points || x == missing)))
        x->excludes(y);
  for (CLI::Option* x : {chunk, dry, wait, sbopt}) x->needs(slurm);
  for (CLI::Option* x : {list, gather, slurm}) jobs->excludes(x);
  out->excludes(list);
  dry->excludes(wait);
  sweep->footer(
      "Runs every combination of the scenario's \"sweep\" lists (key.path: [values]) and writes DIR/sweep.csv\n"
      "(DIR is made if its parent exists; the last sweep's files in it are replaced, anything else refused).\n"
      "--list prints the points in the CSV's order; --points I-J runs only those into DIR/run<i>; --gather\n"
      "writes DIR/sweep.csv from the runs in DIR, the bytes of a local sweep; --missing reruns the points\n"
      "in DIR without a good run and gathers; --slurm writes DIR/slurm/sweep.sbatch, an array job of\n"
      "--chunk points per task, submits it and prints the job id (--wait: then waits for the array's end\n"
      "and gathers; with --points or --missing only those points, the other runs in DIR stay).\n"
      "docs/scenarios.md, \"Sweeps\".\n"
      "Exit 0: every point ok; 1: a point failed; 2: bad input.");
  return sweep;
}

CLI::App* add_clocking(CLI::App& app, Args& a) {
  CLI::App* clocking = app.add_subcommand("clocking", "the memory path's Tmin, figures 3.7 and 3.8");
  add_scenario(clocking, a, false);
  add_set(clocking, a);
  clocking->footer(
      "Prints Tmin of the memory path for figures 3.7 and 3.8 in each corner for the scenario's SRAM access\n"
      "time (default 20 ns), the scenario's clock period and slack, and Tmin against SRAM access time from\n"
      "10 to 35 ns (docs/clocking.md). Without a scenario: the defaults (and --set).");
  return clocking;
}

CLI::App* add_vp_check(CLI::App& app, Args& a) {
  CLI::App* vpc = app.add_subcommand("vp-check", "the voxel processor alone against the golden reference");
  add_scenario(vpc, a, false);
  add_set(vpc, a);
  vpc->add_option("--proc", a.proc_text, "the image processor whose voxel processor runs (default 0)")->type_name("K");
  vpc->add_option("--rays", a.rays_text, "rays to cast (default 4096)")->type_name("R");
  vpc->add_option("--seed", a.seed_text, "the rays' and the volume's seed (default the scenario's volume.seed, or 1)")
      ->type_name("S");
  vpc->add_option("--threshold", a.threshold_text, "the previewing threshold (default the scenario's render.threshold)")
      ->type_name("T");
  vpc->add_option("--volume", a.volume, "head, sphere, marschner-lobb, smooth or random (default the scenario's volume.kind)")
      ->type_name("KIND");
  vpc->add_option("--vcd", a.vcd, "a waveform of the first 2000 cycles of the rays (and its GTKWave layout beside it)")
      ->type_name("FILE");
  vpc->footer(
      "Loads the voxel processor of image processor K with store instructions from a generated volume\n"
      "(its kind, seed, clen, p, ilv, the threshold and the voxel processor's parameters from the scenario,\n"
      "or the defaults: a sphere, threshold 1024), casts R rays (search, then trace1 from where the\n"
      "threshold is exceeded) in the golden reference and in the SystemC model, compares every result\n"
      "record and the cycles with the paper's formulas (section 3.8) and prints the pin report. A volume\n"
      "from a file is not generated: --volume names the one to use then. Exit 0: all equal; 1: a\n"
      "difference; 2: bad input.");
  return vpc;
}

CLI::App* add_netlist(CLI::App& app, Args& a) {
  CLI::App* net = app.add_subcommand("netlist", "the machine's socket bindings (and the chips' wires)");
  add_scenario(net, a, false);
  add_set(net, a);
  net->add_flag("--chips", a.chips, "also every voxel processor's chip-to-chip wires (VoxelProcessor::netlist)");
  net->footer(
      "Elaborates the scenario's machine (without loading or running it) and prints every TLM-2.0 binding made\n"
      "at elaboration, initiator socket -> target socket, by full SystemC name (docs/machine.md). Without a\n"
      "scenario: the defaults (and --set).");
  return net;
}

// The key declarations' own documents (docs/scenarios.md, "Adding a key"): what a test compares
// docs/scenario-keys.md and scenarios/schema.json with.
CLI::App* add_keys(CLI::App& app) {
  CLI::App* k = app.add_subcommand("keys", "every scenario key: default, range, unit, source (docs/scenario-keys.md)");
  k->footer("Prints docs/scenario-keys.md as the key declarations make it: div2a keys > docs/scenario-keys.md.");
  return k;
}
CLI::App* add_schema(CLI::App& app) {
  CLI::App* k = app.add_subcommand("schema", "the JSON Schema of scenario files (scenarios/schema.json)");
  k->footer("Prints scenarios/schema.json as the key declarations make it: div2a schema > scenarios/schema.json.");
  return k;
}

int do_run(const Args& a) {
  ProgressBar bar(!a.no_progress);
  simulation::RunCommandOptions o;
  o.out = a.out;
  o.phase = [&bar](simulation::Phase p) { bar.phase(p); };
  o.pixels = [&bar](std::uint64_t done, std::uint64_t total) { bar.pixels(done, total); };
  return simulation::run_command(a.file, a.sets, o, stdout, stderr);
}

// Every check a run makes before it simulates, the volume's files too, and each point of a sweep.
int do_validate(const Args& a) {
  const simulation::Validation v = simulation::validate(scenario::load(a.file, a.sets), a.sets);
  for (const std::string& w : v.warnings) std::fprintf(stderr, "div2a: warning: %s\n", one_line(w).c_str());
  std::printf("%s\n", v.summary.c_str());
  return 0;
}

int sweep_summary(const simulation::SweepResult& r, const char* what, const std::string& dir) {
  std::printf("sweep: %s%s, %d failed; wrote %s\n", what, simulation::counted(r.rows.size(), "run").c_str(), r.failed,
              r.csv.c_str());
  for (const simulation::SweepRow& row : r.rows)
    if (!row.ok) print_failed(row, dir);
  return r.failed == 0 ? 0 : 1;
}

int do_slurm(const Args& a, const simulation::SweepOptions& o, const std::vector<std::size_t>& points) {
  simulation::SlurmOptions so;
  so.out = o.out;
  so.points = points;
  if (!a.chunk_text.empty()) so.chunk = static_cast<std::size_t>(parse_int("--chunk", a.chunk_text, 1, 100000));
  so.sbatch_options = a.sbatch_options;
  so.executable = own_executable();
  so.working_directory = working_directory();
  const simulation::SlurmPlan plan = simulation::plan_slurm(a.file, so);
  if (a.dry_run) {
    std::fputs(plan.script.c_str(), stdout);
    return 0;
  }
  const std::string job = simulation::submit_slurm(plan, o.out);
  std::printf("sweep: submitted job %s: %s in %s of %s%zu (%s; logs %s/slurm/task<t>.out)\n", job.c_str(),
              simulation::counted(plan.points, "point").c_str(), simulation::counted(plan.tasks, "array task").c_str(),
              plan.task_points.empty() ? "" : "at most ", plan.chunk, plan.script_path.c_str(), o.out.c_str());
  std::fflush(stdout);
  if (!a.wait) return 0;
  const bool tty = isatty(fileno(stderr));
  const auto states = simulation::wait_for_slurm_job(job, [tty](const std::string& s) {
    if (tty) std::fprintf(stderr, "\r\033[Ksweep: job tasks %s", s.c_str());
  });
  if (tty) std::fprintf(stderr, "\r\033[K");
  std::string ended;
  for (const auto& [state, n] : states) ended += (ended.empty() ? "" : ", ") + state + " " + std::to_string(n);
  std::printf("sweep: job %s ended (%s)\n", job.c_str(), ended.empty() ? "no longer listed by squeue" : ended.c_str());
  return sweep_summary(simulation::gather(a.file, o.out), "gathered ", o.out);
}

int do_sweep(const Args& a, bool points_given) {
  simulation::SweepOptions o;
  o.out = a.out.empty() ? simulation::default_out(a.file) : a.out;
  if (a.out.empty() && !a.list) {  // the default's parent, as for div2a run
    std::error_code ec;
    std::filesystem::create_directory("div2a-out", ec);
  }
  if (!a.jobs_text.empty()) o.jobs = static_cast<int>(parse_int("--jobs", a.jobs_text, 1, 64));
  if (a.list) {
    std::fputs(simulation::list_points(a.file).c_str(), stdout);
    return 0;
  }
  if (a.gather) return sweep_summary(simulation::gather(a.file, o.out), "gathered ", o.out);
  std::vector<std::size_t> chosen;  // --points, --missing: these points only
  if (points_given) chosen = simulation::parse_point_ranges(a.points_text);
  if (a.missing) {
    chosen = simulation::missing_points(a.file, o.out);
    if (chosen.empty()) {
      std::printf("sweep: every point in %s has a good run: nothing to %s\n", o.out.c_str(), a.slurm ? "submit" : "rerun");
      return sweep_summary(simulation::gather(a.file, o.out), "gathered ", o.out);
    }
    std::printf("sweep: %s without a good run in %s: %s\n", simulation::counted(chosen.size(), "point").c_str(), o.out.c_str(),
                simulation::point_ranges(chosen).c_str());
    std::fflush(stdout);
  }
  if (a.slurm) return do_slurm(a, o, chosen);
  if (isatty(fileno(stderr)))
    o.progress = [](std::size_t done, std::size_t total, double s) {
      std::fprintf(stderr, "\r\033[Ksweep: %zu of %zu runs done, %.1f runs/min, %.0f s left", done, total, 60.0 * done / s,
                   s / done * (total - done));
      if (done == total) std::fprintf(stderr, "\n");
    };
  if (points_given || a.missing) {
    const std::vector<std::size_t> failed = simulation::run_point_list(a.file, chosen, o);
    const std::string ranges = simulation::point_ranges(chosen);
    std::printf("sweep: points %s: %s, %zu failed; wrote %s/run%zu to run%zu\n", ranges.c_str(),
                simulation::counted(chosen.size(), "run").c_str(), failed.size(), o.out.c_str(), chosen.front(), chosen.back());
    for (const std::size_t i : failed) std::printf("  run %zu failed%s\n", i, see(o.out, i).c_str());
    if (!a.missing) return failed.empty() ? 0 : 1;
    std::fflush(stdout);
    return sweep_summary(simulation::gather(a.file, o.out), "gathered ", o.out);
  }
  return sweep_summary(simulation::sweep(a.file, o), "", o.out);
}

int do_clocking(const Args& a) {
  const scenario::Scenario sc = load_or_defaults(a.file, a.sets);
  for (const std::string& w : sc.warnings) std::fprintf(stderr, "div2a: warning: %s\n", one_line(w).c_str());
  std::fputs(simulation::clocking_table(sc.machine, !a.file.empty() || !a.sets.empty()).c_str(), stdout);
  return 0;
}

int do_netlist(const Args& a) {
  const scenario::Scenario sc = load_or_defaults(a.file, a.sets);
  std::fputs(simulation::netlist(sc, a.chips).c_str(), stdout);
  return 0;
}

int do_vp_check(const Args& a) {
  const scenario::Scenario sc = load_or_defaults(a.file, a.sets);
  simulation::VpCheckOptions o = simulation::vp_check_options(sc, static_cast<int>(parse_int("--proc", a.proc_text, 0, 127)));
  o.rays = static_cast<int>(parse_int("--rays", a.rays_text, 1, 1 << 24));
  if (!a.seed_text.empty()) o.seed = static_cast<std::uint32_t>(parse_int("--seed", a.seed_text, 0, 0x7fffffff));
  if (!a.threshold_text.empty()) o.threshold = static_cast<VoxelValue>(parse_int("--threshold", a.threshold_text, 0, kValueMax));
  const std::string& v = a.volume;
  if (!v.empty() && v != "head" && v != "sphere" && v != "smooth" && v != "random" && v != "marschner-lobb")
    usage_error("--volume: must be head, sphere, marschner-lobb, smooth or random (got '" + v + "')");
  if (!v.empty()) o.volume = v;
  o.vcd = a.vcd;
  const simulation::VpCheckResult r = simulation::vp_check(o);
  std::fputs(r.text.c_str(), stdout);
  return r.ok() ? 0 : 1;
}

// Before the subcommand: only --help. An old flag says what replaces it.
void check_first_argument(int argc, char** argv) {
  if (argc <= 1 || argv[1][0] == '\0' || is_subcommand(argv[1])) return;
  const std::string first = argv[1];
  if (first == "-h" || first == "--help") return;
  if (const char* r = replacement(first)) usage_error(first + ": the flag interface is gone: use " + r + " (see div2a --help)");
  usage_error(first.rfind('-', 0) == 0
                  ? "unknown option '" + first + "' (see div2a --help)"
                  : "unknown subcommand '" + first + "' (" + std::string(kSubcommands) + "; see div2a --help)");
}

int dispatch(const Subcommands& c, const Args& a) {
  try {
    if (c.run->parsed()) return do_run(a);
    if (c.validate->parsed()) return do_validate(a);
    if (c.sweep->parsed()) return do_sweep(a, c.sweep->count("--points") > 0);
    if (c.clocking->parsed()) return do_clocking(a);
    if (c.net->parsed()) return do_netlist(a);
    if (c.vpc->parsed()) return do_vp_check(a);
    if (c.keys->parsed()) return std::fputs(scenario::key_table_markdown().c_str(), stdout) < 0;
    if (c.schema->parsed()) return std::fputs((scenario::schema().dump(2) + "\n").c_str(), stdout) < 0;
  } catch (const std::exception& e) {  // ScenarioError, ConfigError, VolumeError, files: one line each
    std::fprintf(stderr, "div2a: %s\n", one_line(e.what()).c_str());
    return 2;
  }
  return 2;
}

// `div2a search` (Optuna) and `div2a sensitivity` (SciPy's samplers, matplotlib) are Python: the
// module's folder beside this executable (build/python/) holds their files, and the interpreter
// the module was built for (DIV2A_PYTHON, or the environment's DIV2A_PYTHON) runs them with the
// rest of the command line; their runs are sweeps of this binary (DIV2A_BIN). docs/search.md,
// docs/sensitivity.md.
[[noreturn]] void exec_python_command(const std::string& command, const std::string& module, int argc, char** argv) {
  const std::string exe = own_executable();
  const std::string dir = std::filesystem::path(exe).parent_path().string() + "/python";
  if (!std::filesystem::exists(dir + "/" + module + ".py"))
    usage_error(command + ": needs the Python module, built beside div2a (" + dir + "/" + module + ".py is missing)");
#ifdef DIV2A_PYTHON
  const char* py = std::getenv("DIV2A_PYTHON");
  const std::string python = py && *py ? py : DIV2A_PYTHON;
#else
  const std::string python = "/usr/bin/python3";
#endif
  const char* env = std::getenv("PYTHONPATH");
  setenv("PYTHONPATH", (env && *env ? dir + ":" + env : dir).c_str(), 1);
  if (!std::getenv("DIV2A_BIN")) setenv("DIV2A_BIN", exe.c_str(), 1);
  std::vector<char*> args{const_cast<char*>(python.c_str()), const_cast<char*>("-m"), const_cast<char*>(module.c_str())};
  for (int i = 2; i < argc; ++i) args.push_back(argv[i]);
  args.push_back(nullptr);
  execv(python.c_str(), args.data());
  usage_error(command + ": cannot run " + python + " (" + std::strerror(errno) + "; DIV2A_PYTHON names another)");
}

}  // namespace

int sc_main(int argc, char** argv) {
  if (argc > 1 && std::string(argv[1]) == "search") exec_python_command("search", "div2a_search", argc, argv);
  CLI::App app{"div2a: a reference model of the DIV2A volume visualization machine and its voxel processor"};
  app.name("div2a");
  app.set_help_flag("-h,--help", "this help");
  app.require_subcommand(1);
  app.footer(
      "Each subcommand has its own --help. docs/scenarios.md lists every scenario key. div2a search FILE.json: a design-space "
      "search (docs/search.md).");
  Args a;
  const Subcommands c{add_run(app, a),      add_validate(app, a), add_sweep(app, a), add_clocking(app, a),
                      add_vp_check(app, a), add_netlist(app, a),  add_keys(app),     add_schema(app)};
  for (CLI::App* s : c.all()) s->set_help_flag("-h,--help", "this help");
  app.add_subcommand("sensitivity", "how the estimated inputs move the answers (div2a sensitivity --help)");
  g_argc = argc;
  g_argv = argv;
  if (argc > 1 && std::string(argv[1]) == "sensitivity") exec_python_command("sensitivity", "div2a_sensitivity", argc, argv);
  check_first_argument(argc, argv);
  try {
    app.parse(argc, argv);
  } catch (const CLI::CallForHelp& e) {
    return app.exit(e);
  } catch (const CLI::ParseError& e) {
    std::string cmd;
    for (CLI::App* s : c.all())
      if (s->parsed()) cmd = s->get_name();
    parse_error(e, cmd);
  }
  for (CLI::App* s : {c.run, c.sweep})
    if (s->parsed() && s->count("--out") && a.out.empty()) usage_error("--out: must name a directory (got '')");
  install_termination_handlers();
  return dispatch(c, a);
}
