#include "simulation/slurm.hpp"

#include <fcntl.h>
#include <poll.h>
#include <spawn.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <cctype>
#include <cerrno>
#include <chrono>
#include <csignal>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <stdexcept>
#include <thread>

#include "common/process_group.hpp"
#include "common/text.hpp"
#include "common/text_checks.hpp"
#include "scenario/scenario.hpp"
#include "simulation/result_directory.hpp"
#include "simulation/simulation.hpp"
#include "simulation/sweep.hpp"

extern char** environ;

namespace div2a::simulation {

namespace fs = std::filesystem;

namespace {

std::string absolute(const std::string& path, const std::string& wd) {
  return fs::path(path).is_absolute() ? path : (fs::path(wd) / path).lexically_normal().string();
}

std::string without_trailing_slashes(std::string d) {
  while (d.size() > 1 && d.back() == '/') d.pop_back();
  return d;
}

bool on_path(const std::string& program) {
  const char* path = std::getenv("PATH");
  std::stringstream dirs(path ? path : "");
  std::string d;
  while (std::getline(dirs, d, ':'))
    if (access(((d.empty() ? "." : d) + "/" + program).c_str(), X_OK) == 0) return true;
  return false;
}

std::string last_line(const std::string& text) {
  std::string t = text;
  while (!t.empty() && (t.back() == '\n' || t.back() == '\r')) t.pop_back();
  const std::size_t nl = t.rfind('\n');
  return one_line(nl == std::string::npos ? t : t.substr(nl + 1));
}

// The states in which an array task has ended (squeue's %T).
bool end_state(const std::string& s) {
  static const char* const ends[] = {"COMPLETED", "FAILED",    "CANCELLED", "TIMEOUT",       "NODE_FAIL",
                                     "PREEMPTED", "BOOT_FAIL", "DEADLINE",  "OUT_OF_MEMORY", "REVOKED"};
  for (const char* e : ends)
    if (s == e) return true;
  return false;
}

}  // namespace

std::string counted(std::size_t n, const std::string& thing) { return std::to_string(n) + " " + thing + (n == 1 ? "" : "s"); }

int run_program(const std::vector<std::string>& argv, std::string& out, std::string& err, double timeout_s) {
  out.clear();
  err.clear();
  int po[2], pe[2];
  if (pipe(po) != 0) return -1;
  if (pipe(pe) != 0) {
    close(po[0]);
    close(po[1]);
    return -1;
  }
  posix_spawn_file_actions_t fa;
  posix_spawn_file_actions_init(&fa);
  posix_spawn_file_actions_addopen(&fa, 0, "/dev/null", O_RDONLY, 0);
  posix_spawn_file_actions_adddup2(&fa, po[1], 1);
  posix_spawn_file_actions_adddup2(&fa, pe[1], 2);
  posix_spawn_file_actions_addclose(&fa, po[0]);
  posix_spawn_file_actions_addclose(&fa, pe[0]);
  std::vector<char*> args;
  for (const std::string& a : argv) args.push_back(const_cast<char*>(a.c_str()));
  args.push_back(nullptr);
  const OwnProcessGroup group;  // a timeout kills what it started too
  pid_t pid = 0;
  const int rc = posix_spawnp(&pid, args[0], &fa, group.get(), args.data(), environ);
  posix_spawn_file_actions_destroy(&fa);
  close(po[1]);
  close(pe[1]);
  if (rc != 0) {
    close(po[0]);
    close(pe[0]);
    errno = rc;
    return -1;
  }
  using clock = std::chrono::steady_clock;
  const auto deadline = clock::now() + std::chrono::duration_cast<clock::duration>(std::chrono::duration<double>(timeout_s));
  bool timed_out = false;
  struct pollfd fds[2] = {{po[0], POLLIN, 0}, {pe[0], POLLIN, 0}};
  std::string* sink[2] = {&out, &err};
  int open_fds = 2;
  while (open_fds > 0) {
    const auto left = std::chrono::duration_cast<std::chrono::milliseconds>(deadline - clock::now()).count();
    if (left <= 0) {  // a program that never answers (a hung controller): killed, said so
      timed_out = true;
      kill(-pid, SIGKILL);
      break;
    }
    const int ready = poll(fds, 2, static_cast<int>(std::min<long long>(left, 1000)));
    if (ready < 0) {
      if (errno == EINTR) continue;
      break;
    }
    for (int k = 0; k < 2; ++k) {
      if (fds[k].fd < 0 || !(fds[k].revents & (POLLIN | POLLHUP | POLLERR))) continue;
      char buf[4096];
      const ssize_t n = read(fds[k].fd, buf, sizeof buf);
      if (n > 0) {
        sink[k]->append(buf, static_cast<std::size_t>(n));
      } else if (n == 0 || errno != EINTR) {
        close(fds[k].fd);
        fds[k].fd = -1;
        --open_fds;
      }
    }
  }
  for (auto& f : fds)
    if (f.fd >= 0) close(f.fd);
  int st = 0;
  // Its output closed: the program has ended or is about to; past the deadline it is killed.
  for (;;) {
    const pid_t w = waitpid(pid, &st, timed_out ? 0 : WNOHANG);
    if (w == pid) break;
    if (w < 0 && errno != EINTR) return -1;
    if (w == 0 && clock::now() > deadline) {
      timed_out = true;
      kill(-pid, SIGKILL);
    } else if (w == 0) {
      usleep(10000);
    }
  }
  if (timed_out) {
    err = argv[0] + " did not answer within " + num(timeout_s) + " s (killed)";
    return kTimedOut;
  }
  return WIFEXITED(st) ? WEXITSTATUS(st) : 128 + (WIFSIGNALED(st) ? WTERMSIG(st) : 0);
}

std::string slurm_job_live_states(const std::string& job) {
  if (!on_path("squeue")) return "";
  std::string out, err;
  const int rc = run_program({"squeue", "-h", "-j", job, "-t", "all", "-o", "%T"}, out, err, kSqueueTimeoutSeconds);
  if (rc == kTimedOut)
    throw std::runtime_error("--slurm: squeue " + err + ": cannot tell whether job " + job + " still writes there");
  if (rc != 0) return "";  // "Invalid job id": the controller has forgotten it, long ended
  std::map<std::string, std::size_t> live;
  std::stringstream lines(out);
  std::string l;
  while (std::getline(lines, l)) {
    while (!l.empty() && (l.back() == ' ' || l.back() == '\r')) l.pop_back();
    if (!l.empty() && !end_state(l)) ++live[l];
  }
  std::string text;
  for (const auto& [state, k] : live) text += (text.empty() ? "" : ", ") + state + " " + std::to_string(k);
  return text;
}

SlurmPlan plan_slurm(const std::string& file, const SlurmOptions& o) {
  const scenario::Scenario base = scenario::load(file);  // the checks of a local sweep, before anything is written
  check_sweep(file);
  SlurmPlan p;
  {  // the bytes the tasks will run (frozen into DIR once sbatch accepts)
    std::ifstream in(file, std::ios::binary);
    std::ostringstream text;
    text << in.rdbuf();
    p.scenario_text = text.str();
  }
  p.scenario_file = file;
  const std::size_t all = scenario::sweep_points_text(p.scenario_text, file).size();
  for (std::size_t k = 0; k < o.points.size(); ++k)
    if (o.points[k] >= all || (k > 0 && o.points[k] <= o.points[k - 1]))
      throw std::runtime_error("--points: must be I, I-J or a list of them with 0 <= I <= J <= " + std::to_string(all - 1) +
                               ", the points of " + file + " (got " +
                               (k == 1 && o.points.size() == 2 && o.points[1] < o.points[0]
                                    ? std::to_string(o.points[0]) + "-" + std::to_string(o.points[1])
                                    : point_ranges(o.points)) +
                               ")");
  p.points = o.points.empty() ? all : o.points.size();
  // A newline in a path would be a line of the script, run by the shell (#SBATCH lines and the
  // comments are not quoted): every path the script holds is refused with a control character.
  for (const auto& [what, path] : std::vector<std::pair<std::string, std::string>>{{"--out", o.out},
                                                                                   {"the scenario file", file},
                                                                                   {"the working directory", o.working_directory},
                                                                                   {"the div2a executable", o.executable}})
    if (has_control_character(path) || !valid_utf8(path))
      throw std::runtime_error((what == "--out" ? "--out" : "--slurm: " + what) +
                               ": a path with a control character (newline, NUL, ...) or invalid UTF-8 cannot go into an sbatch "
                               "script (got '" +
                               one_line(path) + "')");
  const std::size_t n = p.points;
  p.chunk = o.chunk > 0 ? std::min(o.chunk, n) : (n + kDefaultMaxArrayTasks - 1) / kDefaultMaxArrayTasks;
  p.tasks = (n + p.chunk - 1) / p.chunk;
  for (const std::string& opt : o.sbatch_options)
    if (opt.size() < 2 || opt[0] != '-' || opt.find_first_of("\n\r") != std::string::npos)
      throw std::runtime_error("--sbatch-option: must be one sbatch option on one line, such as --time=30 (got '" +
                               one_line(opt) + "')");
  const std::string dir = without_trailing_slashes(o.out);
  const std::string abs_dir = absolute(dir, o.working_directory);
  // #SBATCH lines are split at blanks, and sbatch expands % in --output: a path without them.
  if (abs_dir.find_first_of(" \t\"'\\%") != std::string::npos)
    throw std::runtime_error("--out: " + one_line(abs_dir) +
                             ": a path with blanks, quotes, backslashes or % cannot be an #SBATCH --output (--slurm)");
  p.script_path = abs_dir + "/slurm/sweep.sbatch";
  const std::string C = std::to_string(p.chunk), last = std::to_string(n - 1);
  for (std::size_t t = 0; !o.points.empty() && t < p.tasks; ++t)
    p.task_points.push_back(
        point_ranges(std::vector<std::size_t>(o.points.begin() + static_cast<std::ptrdiff_t>(t * p.chunk),
                                              o.points.begin() + static_cast<std::ptrdiff_t>(std::min(n, (t + 1) * p.chunk)))));
  std::string s;
  s += "#!/bin/bash\n";
  if (o.points.empty())
    s += "# Written by div2a sweep --slurm (docs/scenarios.md, \"Sweeps on a Slurm cluster\"): the " + counted(n, "point") +
         " of\n# " + one_line(file) + " in " + counted(p.tasks, "array task") + " of " + C +
         " consecutive points; task t runs points t*" + C + " to t*" + C + "+" + std::to_string(p.chunk - 1) + " (at most " +
         last + ")\n# into " + one_line(dir) + "/run<i>; then `div2a sweep FILE --out DIR --gather` writes " + one_line(dir) +
         "/sweep.csv.\n";
  else
    s += "# Written by div2a sweep --slurm (docs/scenarios.md, \"Sweeps on a Slurm cluster\"): " + counted(n, "point") +
         " of the " + std::to_string(all) + " of\n# " + one_line(file) + " in " + counted(p.tasks, "array task") +
         " of at most " + C + ", each task's listed below, into " + one_line(dir) +
         "/run<i>;\n# the other runs there stay. Then `div2a sweep FILE "
         "--out DIR --gather` writes " +
         one_line(dir) + "/sweep.csv.\n";
  // The job's name is the sweep's, so that squeue tells two sweeps apart.
  std::string name;
  for (const char c : base.name.empty() ? fs::path(file).stem().string() : base.name)
    if (std::isalnum(static_cast<unsigned char>(c)) || c == '-' || c == '_' || c == '.')
      name += c;
    else if (c == ' ' && !name.empty() && name.back() != '-')
      name += '-';
  if (name.size() > 40) name.resize(40);
  p.job_name = "div2a-" + (name.empty() ? std::string("sweep") : name);
  s += "#SBATCH --job-name=" + p.job_name + "\n";
  s += "#SBATCH --array=0-" + std::to_string(p.tasks - 1) + "\n";
  s += "#SBATCH --output=" + abs_dir + "/slurm/task%a.out\n";
  for (const std::string& opt : o.sbatch_options) s += "#SBATCH " + opt + "\n";
  s += "set -eu\n";
  if (o.points.empty()) {
    s += "first=$((SLURM_ARRAY_TASK_ID * " + C + "))\n";
    s += "last=$((first + " + std::to_string(p.chunk - 1) + "))\n";
    s += "if [ \"$last\" -gt " + last + " ]; then last=" + last + "; fi\n";
  } else {  // digits, commas and dashes only (point_ranges): nothing the shell expands
    s += "points=(";
    for (std::size_t t = 0; t < p.tasks; ++t) s += (t ? " " : "") + p.task_points[t];
    s += ")\n";
  }
  s += "# As many runs at once as the task has CPUs (div2a sweep allows 64).\n";
  s += "jobs=${SLURM_CPUS_PER_TASK:-1}\n";
  s += "if [ \"$jobs\" -gt 64 ]; then jobs=64; fi\n";
  s += "cd " + shell_quote(o.working_directory) + "\n";
  s += "exec " + shell_quote(o.executable) + " sweep " + shell_quote(file) + " --out " + shell_quote(dir) + " --points " +
       (o.points.empty() ? std::string("\"$first-$last\"") : std::string("\"${points[$SLURM_ARRAY_TASK_ID]}\"")) +
       " --jobs \"$jobs\"\n";
  p.script = s;
  return p;
}

std::string submit_slurm(const SlurmPlan& p, const std::string& dir_given) {
  check_sweep_directory(dir_given);
  if (!on_path("sbatch"))
    throw std::runtime_error("--slurm: sbatch is not on the PATH (Slurm's client commands; --dry-run prints the script)");
  // Nothing of a finished sweep goes before sbatch has accepted the job: the script is staged
  // beside it, and the directory stays locked until it is ready for the tasks, which wait.
  SweepSubmission hold(p.scenario_file, p.scenario_text, dir_given, p.task_points);
  try {
    write_text_file(hold.staged_script(), p.script);
  } catch (...) {
    hold.refused();
    throw;
  }
  std::string out, err;
  const int rc = run_program({"sbatch", "--parsable", hold.staged_script()}, out, err, kSbatchTimeoutSeconds);
  if (rc != 0) {
    hold.refused();
    if (rc == kTimedOut)
      throw std::runtime_error("--slurm: " + err + ": the job may have been submitted (look with squeue; " + dir_given +
                               " is as it was)");
    throw std::runtime_error("--slurm: sbatch " + std::string(rc < 0 ? "could not be started" : "refused the job") +
                             (err.empty() ? "" : ": " + last_line(err)));
  }
  std::string id = out.substr(0, out.find_first_of(";\n"));  // --parsable: "jobid" or "jobid;cluster"
  if (id.empty() || id.find_first_not_of("0123456789") != std::string::npos) {
    hold.refused();
    throw std::runtime_error("--slurm: sbatch printed no job id (got '" + last_line(out) + "')");
  }
  hold.accepted(id, p.chunk, p.script_path);
  return id;
}

std::map<std::string, std::size_t> wait_for_slurm_job(const std::string& id,
                                                      const std::function<void(const std::string&)>& progress,
                                                      double completing_limit_s) {
  using clock = std::chrono::steady_clock;
  double delay = 0.2;  // seconds between polls, growing to 5 s: a long sweep asks the controller rarely
  std::string last_summary;
  auto failing_since = clock::time_point{}, completing_since = clock::time_point{};
  std::map<std::string, std::size_t> ended;
  for (;;) {
    std::string out, err;
    const int rc = run_program({"squeue", "-h", "-j", id, "-t", "all", "-o", "%T"}, out, err, kSqueueTimeoutSeconds);
    if (rc == 0) {
      failing_since = {};
      std::map<std::string, std::size_t> states;
      std::stringstream lines(out);
      std::string l;
      bool all_ended = true;
      while (std::getline(lines, l)) {
        while (!l.empty() && (l.back() == ' ' || l.back() == '\r')) l.pop_back();
        if (l.empty()) continue;
        ++states[l];
        if (!end_state(l)) all_ended = false;
      }
      if (states.empty()) return ended;  // forgotten by the controller (MinJobAge after its end)
      std::string summary;
      for (const auto& [s, k] : states) summary += (summary.empty() ? "" : ", ") + s + " " + std::to_string(k);
      if (progress && summary != last_summary) progress(summary);
      last_summary = summary;
      if (all_ended) return states;
      // A task whose node died stays COMPLETING until an administrator acts: said, not waited for.
      bool only_completing = true;
      for (const auto& [st, k] : states)
        if (!end_state(st) && st != "COMPLETING") only_completing = false;
      if (!only_completing)
        completing_since = {};
      else if (completing_since == clock::time_point{})
        completing_since = clock::now();
      else if (clock::now() - completing_since > std::chrono::duration<double>(completing_limit_s))
        throw std::runtime_error("--wait: job " + id + ": " + counted(states["COMPLETING"], "task") +
                                 (states["COMPLETING"] == 1 ? " has" : " have") + " been COMPLETING for " +
                                 num(completing_limit_s) +
                                 " s (a node that died? ask the administrator; gather what ended with --gather)");
    } else if (rc > 0 && err.find("Invalid job id") != std::string::npos) {
      return ended;  // purged: it ended long ago
    } else {
      const auto now = clock::now();
      if (failing_since == clock::time_point{}) failing_since = now;
      if (now - failing_since > std::chrono::seconds(60))
        throw std::runtime_error("--wait: squeue has failed for 60 s (job " + id +
                                 "; the job goes on; gather later with --gather): " +
                                 (rc == kTimedOut ? err
                                  : rc < 0        ? std::string("squeue could not be started")
                                                  : last_line(err)));
    }
    std::this_thread::sleep_for(std::chrono::duration<double>(delay));
    delay = std::min(delay * 1.5, 5.0);
  }
}

}  // namespace div2a::simulation
