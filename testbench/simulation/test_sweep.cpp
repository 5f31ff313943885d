// Sweeps from a scenario's text (models/simulation/sweep.hpp, what the Python module needs for a
// dict): a text that does not validate is refused before the output directory is touched, so a
// finished sweep there stays byte for byte; a valid one runs and freezes the text it ran.
#include <catch2/catch.hpp>

#include <filesystem>

#include "simulation/sweep.hpp"
#include "testbench/temp_files.hpp"

using namespace div2a;
namespace fs = std::filesystem;

TEST_CASE("sweep from text: an invalid text leaves a finished sweep as it was, a valid one freezes its text",
          "[simulation][sweep]") {
  testbench::TempDir t("div2a_sweep");
  const std::string dir = (t.path / "out").string();
  // Without the loading's reuse the sweep's parent runs no simulation of its own: an exception
  // thrown after a SystemC run in the same process confuses AddressSanitizer's stack bounds (its
  // false positive of google/sanitizers issue 189), and the refusals below are exceptions.
  const std::string good = R"({"volume": {"kind": "sphere", "clen": 32}, "machine": {"p": 2, "reuse_loading": false},
                               "view": {"pixels": 4}, "sweep": {"view.pixels": [4, 5]}})";
  simulation::SweepOptions o;
  o.out = dir;
  o.jobs = 2;
  const simulation::SweepResult r = simulation::sweep_text(good, "(dict)", o);
  REQUIRE(r.rows.size() == 2);
  CHECK(r.failed == 0);
  CHECK(testbench::slurp(dir + "/sweep.scenario.json") == good);
  const std::string csv = testbench::slurp(dir + "/sweep.csv");
  const std::string stats = testbench::slurp(dir + "/run1/stats.json");
  for (const std::string bad : {R"({"sweep": {"view.pixels": []}})", R"({"machine": {"p": 3}, "sweep": {"view.pixels": [1]}})",
                                R"({"sweep": {"sweep": [1]}})", "not json"}) {
    INFO(bad);
    CHECK_THROWS(simulation::sweep_text(bad, "(dict)", o));
    CHECK(testbench::slurp(dir + "/sweep.csv") == csv);
    CHECK(testbench::slurp(dir + "/run1/stats.json") == stats);
    CHECK(testbench::slurp(dir + "/sweep.scenario.json") == good);
  }
}
