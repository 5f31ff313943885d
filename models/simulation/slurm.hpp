// A sweep as a Slurm array job (`div2a sweep FILE --out DIR --slurm`): an sbatch script whose array
// tasks each run a chunk of consecutive points with `div2a sweep FILE --out DIR --points I-J`, its
// submission with `sbatch --parsable`, and the wait for the array's end by polling squeue, after
// which gather() makes DIR/sweep.csv (docs/scenarios.md, "Sweeps on a Slurm cluster").
#pragma once

#include <cstddef>
#include <functional>
#include <map>
#include <string>
#include <vector>

namespace div2a::simulation {

// Slurm's default MaxArraySize is 1001 (indices 0 to 1000): by default a sweep uses at most this
// many tasks, so that any sweep (up to 100000 points) fits without asking the administrator.
constexpr std::size_t kDefaultMaxArrayTasks = 1000;

// "1 point", "3 points": the messages' counts.
std::string counted(std::size_t n, const std::string& thing);

struct SlurmOptions {
  std::string out;                          // DIR, as given
  std::size_t chunk = 0;                    // points per array task; 0: the fewest for at most 1000 tasks
  std::vector<std::string> sbatch_options;  // more #SBATCH lines, each one option ("--time=10")
  std::string executable;                   // the div2a command, an absolute path
  std::string working_directory;            // where FILE and DIR are relative to, an absolute path
  // Only these points (ascending indices; --points, --missing), added to the sweep in DIR, whose
  // other runs stay; empty: the whole sweep, replacing the last one.
  std::vector<std::size_t> points;
};

struct SlurmPlan {
  std::size_t points = 0, chunk = 0, tasks = 0;  // points: those submitted
  std::vector<std::string> task_points;          // some points: each task's ("0-3,7"); empty: the whole sweep
  std::string script;                            // the sbatch script
  std::string script_path;                       // DIR/slurm/sweep.sbatch
  std::string job_name;                          // div2a-<the scenario's name>
  std::string scenario_file, scenario_text;      // FILE as given and its bytes, frozen into DIR at submission
};

// Checks the scenario, its sweep and the options (one-line errors, "--chunk: ..."), and writes the
// script's text; nothing is written to disk.
SlurmPlan plan_slurm(const std::string& scenario_file, const SlurmOptions& options);

// Prepares DIR as a local sweep does (prepare_sweep_directory), writes the script and runs
// `sbatch --parsable` on it. Returns the job id. Throws "--slurm: ..." when sbatch is missing or
// refuses (then DIR is left as it was found, or not made).
std::string submit_slurm(const SlurmPlan& plan, const std::string& dir);

// Polls `squeue -h -j JOB -t all -o %T` (with accounting off, sacct does not answer) until every
// task is in an end state or the controller has forgotten the job. `progress` gets each new
// summary ("RUNNING 2, PENDING 1"). Returns the end states and their counts. Tasks left only
// COMPLETING for `completing_limit_s` (a node that died) are reported, not waited for.
std::map<std::string, std::size_t> wait_for_slurm_job(const std::string& job_id,
                                                      const std::function<void(const std::string&)>& progress = {},
                                                      double completing_limit_s = 300);

// A program's exit status, stdout and stderr (-1 when it cannot be started: not on PATH); one
// that has not ended after `timeout_s` is killed (SIGKILL) and gives kTimedOut, with `err` saying so.
constexpr int kTimedOut = -2;
constexpr double kSbatchTimeoutSeconds = 60, kSqueueTimeoutSeconds = 30;
int run_program(const std::vector<std::string>& argv, std::string& out, std::string& err, double timeout_s = 60);

// The states of job `job`'s tasks that have not ended ("PENDING 2, RUNNING 1"), empty when all
// have or the controller does not know the job (or there is no squeue). Throws when squeue hangs.
std::string slurm_job_live_states(const std::string& job);

}  // namespace div2a::simulation
