// The Slurm submission's pieces that need no cluster (models/simulation/slurm.hpp): an external
// program that never answers is killed after its timeout and said in one line; the job is named
// after the sweep; a path with a control character never enters the script. The submission itself
// runs in ctest slurm.sweep on a one-node cluster, and refusals in cli.bad_input_catalogue.
#include <catch2/catch.hpp>

#include <chrono>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <stdexcept>
#include <string>
#include <thread>

#include "simulation/slurm.hpp"
#include "testbench/temp_files.hpp"

using namespace div2a;

TEST_CASE("slurm: an external program that does not answer is killed after its timeout, in one line", "[simulation][slurm]") {
  using clock = std::chrono::steady_clock;
  std::string out, err;
  auto t0 = clock::now();
  CHECK(simulation::run_program({"sleep", "30"}, out, err, 0.3) == simulation::kTimedOut);
  CHECK(clock::now() - t0 < std::chrono::seconds(5));
  CHECK(err == "sleep did not answer within 0.3 s (killed)");
  // One that closes its output and goes on (a hung sbatch after its last line) is killed too.
  t0 = clock::now();
  CHECK(simulation::run_program({"sh", "-c", "exec >&- 2>&-; sleep 30"}, out, err, 0.3) == simulation::kTimedOut);
  CHECK(clock::now() - t0 < std::chrono::seconds(5));
  // One that answers in time: its status and output.
  CHECK(simulation::run_program({"sh", "-c", "echo out; echo err >&2; exit 3"}, out, err, 10) == 3);
  CHECK(out == "out\n");
  CHECK(err == "err\n");
  CHECK(simulation::run_program({"div2a-no-such-program"}, out, err, 10) == -1);
}

namespace {
// Gone, or a zombie waiting for its new parent (init) to reap it.
bool ended(const std::string& pid) {
  std::ifstream stat("/proc/" + pid + "/stat");
  std::string text;
  if (!std::getline(stat, text)) return true;
  const std::size_t close = text.rfind(')');
  return close != std::string::npos && close + 2 < text.size() && text[close + 2] == 'Z';
}
}  // namespace

TEST_CASE("slurm: a program killed after its timeout takes what it started along", "[simulation][slurm]") {
  // A wrapper (a site's sbatch script, a vcd2fst behind a shell) whose child never ends: killing
  // the wrapper alone left the child running, its parent init.
  std::string out, err;
  CHECK(simulation::run_program({"sh", "-c", "sleep 30 & echo $!; wait"}, out, err, 0.3) == simulation::kTimedOut);
  const std::string child = out.substr(0, out.find('\n'));
  REQUIRE_FALSE(child.empty());
  bool gone = false;
  for (int i = 0; i < 200 && !gone; ++i) {
    gone = ended(child);
    if (!gone) std::this_thread::sleep_for(std::chrono::milliseconds(10));
  }
  CHECK(gone);
}

TEST_CASE("slurm: the job is named after the sweep, no path with a control character enters the script", "[simulation][slurm]") {
  testbench::TempDir t("div2a_slurm");
  const std::string file = (t.path / "s.json").string();
  std::ofstream(file) << R"({"name": "p: the processors' count", "volume": {"kind": "sphere", "clen": 32},
                            "machine": {"p": 2}, "sweep": {"machine.p": [1, 2]}})";
  simulation::SlurmOptions o;
  o.out = (t.path / "out").string();
  o.executable = "/usr/bin/div2a";
  o.working_directory = t.path.string();
  const simulation::SlurmPlan p = simulation::plan_slurm(file, o);
  CHECK(p.job_name == "div2a-p-the-processors-count");
  CHECK(p.script.find("#SBATCH --job-name=div2a-p-the-processors-count\n") != std::string::npos);
  CHECK(p.points == 2);
  for (const std::string& bad :
       {std::string("a\nb"), std::string("a\rb"), std::string("a\x01") + "b", std::string("a\xff") + "b"}) {
    simulation::SlurmOptions q = o;
    q.out = (t.path / bad).string();
    CHECK_THROWS_WITH(simulation::plan_slurm(file, q), Catch::StartsWith("--out: a path with a control character"));
    q = o;
    q.working_directory = t.path.string() + "/" + bad;
    CHECK_THROWS_WITH(simulation::plan_slurm(file, q),
                      Catch::StartsWith("--slurm: the working directory: a path with a control"));
  }
}

TEST_CASE("slurm: counts are said in the right number (1 array task, 2 array tasks)", "[simulation][slurm]") {
  CHECK(simulation::counted(1, "array task") == "1 array task");
  CHECK(simulation::counted(2, "array task") == "2 array tasks");
  CHECK(simulation::counted(0, "point") == "0 points");
  CHECK(simulation::counted(1, "point") == "1 point");
}

TEST_CASE("slurm: --wait says a task stuck COMPLETING (a node that died) instead of waiting for it", "[simulation][slurm]") {
  // A fake squeue on the PATH: one task COMPLETING, one COMPLETED, for ever.
  testbench::TempDir t("div2a_squeue");
  const std::string squeue = (t.path / "squeue").string();
  std::ofstream(squeue) << "#!/bin/sh\necho COMPLETING\necho COMPLETED\n";
  std::filesystem::permissions(squeue, std::filesystem::perms::owner_all);
  const std::string saved = std::getenv("PATH") ? std::getenv("PATH") : "";
  setenv("PATH", (t.path.string() + ":" + saved).c_str(), 1);
  std::string what;
  const auto t0 = std::chrono::steady_clock::now();
  try {
    simulation::wait_for_slurm_job("77", {}, 0.5);
  } catch (const std::runtime_error& e) {
    what = e.what();
  }
  setenv("PATH", saved.c_str(), 1);
  CHECK(std::chrono::steady_clock::now() - t0 < std::chrono::seconds(10));
  CHECK(what ==
        "--wait: job 77: 1 task has been COMPLETING for 0.5 s (a node that died? ask the administrator; gather what ended "
        "with --gather)");
}
