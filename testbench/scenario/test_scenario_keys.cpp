// The key declarations are the one source of every scenario key: the files made from them
// (scenarios/schema.json, docs/scenario-keys.md) are what they say now, the fuzz dictionary
// names every key, stats.json's configuration reproduces the run it describes, and the machine
// refuses a value outside a declared range by itself.
// DIV2A_WRITE_GENERATED=1 writes the generated files into the source tree instead of comparing.
#include <catch2/catch.hpp>

#include <cstdlib>
#include <fstream>
#include <set>
#include <sstream>
#include <string>

#include "common/config.hpp"
#include "machine/machine_keys.hpp"
#include "scenario/scenario.hpp"
#include "scenario/scenario_keys.hpp"
#include "simulation/simulation.hpp"

using namespace div2a;

namespace {

std::string source_file(const std::string& rel) {
  std::ifstream in(std::string(DIV2A_SOURCE_DIR) + "/" + rel, std::ios::binary);
  std::ostringstream s;
  s << in.rdbuf();
  return s.str();
}

// Compares a committed generated file with what the declarations make now.
void check_generated(const std::string& rel, const std::string& now) {
  if (const char* w = std::getenv("DIV2A_WRITE_GENERATED"); w && std::string(w) == "1") {
    std::ofstream(std::string(DIV2A_SOURCE_DIR) + "/" + rel, std::ios::binary) << now;
    return;
  }
  INFO(rel << " is stale: `div2a schema > scenarios/schema.json`, `div2a keys > docs/scenario-keys.md`, or this test with "
              "DIV2A_WRITE_GENERATED=1 (which also rewrites the fuzz dictionary's key names) rewrite it");
  CHECK(source_file(rel) == now);
}

}  // namespace

TEST_CASE("scenario keys: schema.json and the docs' key table are the declarations' own", "[scenario][keys]") {
  check_generated("scenarios/schema.json", scenario::schema().dump(2) + "\n");
  check_generated("docs/scenario-keys.md", scenario::key_table_markdown());
}

TEST_CASE("scenario keys: each declared once, with a description, a unit where numeric, a reason where an estimate",
          "[scenario][keys]") {
  std::set<std::string> seen;
  for (const scenario::ScenarioKey& k : scenario::scenario_keys()) {
    INFO(k.path);
    CHECK(seen.insert(k.path).second);
    CHECK(!k.doc.empty());
    CHECK(k.get);
    if (k.kind != keys::Kind::Special) CHECK(k.set);
    if (k.kind == keys::Kind::Integer || k.kind == keys::Kind::Number) CHECK(k.lo <= k.hi);
    if (k.kind == keys::Kind::Choice) CHECK(k.names.size() >= 2);
  }
  CHECK(seen.size() >= 120);
  CHECK(scenario::find_key("dsp.rays_in_flight") != nullptr);
  CHECK(scenario::find_key("dsp.rays_in_flite") == nullptr);
}

TEST_CASE("scenario keys: every estimate has a range and a source, inside the key's own range, facts and choices none",
          "[scenario][keys]") {
  const scenario::Scenario defaults;
  int estimates = 0;
  for (const scenario::ScenarioKey& k : scenario::scenario_keys()) {
    INFO(k.path);
    if (k.source != keys::Source::Estimate) {
      CHECK(k.estimate_lo == 0);
      CHECK(k.estimate_hi == 0);
      CHECK(k.estimate_source.empty());
      continue;
    }
    ++estimates;
    CHECK(k.estimate_lo < k.estimate_hi);
    CHECK(!k.estimate_source.empty());
    if (k.estimate_is_factor) {
      CHECK(k.kind == keys::Kind::Special);
      CHECK(k.estimate_lo <= 1);
      CHECK(k.estimate_hi >= 1);
      continue;
    }
    const double d = k.get(defaults).get<double>();
    CHECK(k.estimate_lo <= d);
    CHECK(d <= k.estimate_hi);
    CHECK(k.lo <= k.estimate_lo);
    CHECK(k.estimate_hi <= k.hi);
  }
  CHECK(estimates >= 30);
}

TEST_CASE("scenario keys: the fuzz dictionary names every key", "[scenario][keys]") {
  const std::string dict = source_file("fuzz/fuzz_scenario.dict");
  const std::size_t tail = dict.find(scenario::kFuzzDictionaryMarker);
  REQUIRE(tail != std::string::npos);
  check_generated("fuzz/fuzz_scenario.dict", dict.substr(0, tail) + scenario::fuzz_dictionary_names());
}

TEST_CASE("scenario keys: stats.json's configuration, read back as a scenario, is the same configuration", "[scenario][keys]") {
  const char* text = R"({"volume": {"kind": "smooth", "clen": 64, "seed": 7}, "machine": {"p": 4, "ilv": 2},
    "voxel_processor": {"clock_period_ns": "tmin", "sram_access_ns": 12, "corner": "typical"},
    "view": {"pixels": 32, "azimuth_deg": 12.5}, "dsp": {"rays_in_flight": 3, "result_reading": "dma"},
    "bus": {"arbitration": "round-robin"}, "trace": {"events": true, "processors": [1, 3]},
    "parts": {"dsp": {"grades": [{"cycle_ns": 40, "usd": 300}]}},
    "faults": {"controller_upset": {"processor": 2, "chip": "si", "cycle": 77}}})";
  const scenario::Scenario a = scenario::load_text(text, "(a)");
  const keys::json ca = scenario::configuration(a);
  CHECK(ca["machine"]["p"] == 4);
  CHECK(ca["voxel_processor"]["corner"] == "typical");
  CHECK(ca["faults"]["controller_upset"]["chip"] == "si");
  CHECK(!ca["faults"].contains("misroute"));  // only the faults injected
  const scenario::Scenario b = scenario::load_text(ca.dump(), "(b)");
  CHECK(scenario::configuration(b) == ca);
  // Every key of the defaults is echoed, and the defaults read back are the defaults.
  const keys::json d = scenario::configuration(scenario::load_text("{}", "(defaults)"));
  CHECK(scenario::configuration(scenario::load_text(d.dump(), "(d)")) == d);
}

TEST_CASE("scenario keys: the machine refuses a value outside a declared range, naming the key", "[scenario][keys][machine]") {
  int probed = 0;
  for (const machine::MachineKey& k : machine::machine_keys()) {
    if (k.kind != keys::Kind::Integer && k.kind != keys::Kind::Number) continue;
    machine::MachineParams mp;
    machine::check_ranges(mp);  // the defaults pass
    keys::json above =
        k.kind == keys::Kind::Integer ? keys::json(static_cast<long long>(k.upper(mp)) + 1) : keys::json(k.upper(mp) * 2 + 1);
    k.set(mp, above);
    INFO(k.path);
    CHECK_THROWS_WITH(machine::check_ranges(mp), Catch::StartsWith(k.path + ": must be from "));
    ++probed;
  }
  CHECK(probed >= 40);
}

TEST_CASE("scenario keys: a run's scenario.json, run again, gives the same stats.json byte for byte",
          "[scenario][keys][simulation]") {
  const std::string text = R"({"volume": {"kind": "smooth", "clen": 32, "seed": 3}, "machine": {"p": 2},
    "view": {"pixels": 12, "perspective": true, "eye_distance": 3}, "dsp": {"rays_in_flight": 2},
    "render": {"threshold": 500}, "link": {"ports_per_neighbour": 1}})";
  const scenario::Scenario a = scenario::load_text(text, "(a)");
  const simulation::RunResult ra = simulation::run(a);
  const scenario::Scenario b = scenario::load_text(scenario::configuration(a).dump(2), "(b)");
  CHECK(b.warnings.empty());  // the configuration holds only keys that apply
  const simulation::RunResult rb = simulation::run(b);
  CHECK(ra.stats.dump(2) == rb.stats.dump(2));
}

TEST_CASE("scenario keys: the faults' sections are the machine's fault names, and each alone is a fault on",
          "[scenario][keys][faults]") {
  // Every `faults.<name>.*` key names one of kFaultNames, and every name has keys: a fault added
  // to one list and not the other fails here.
  std::set<std::string> sections;
  for (const scenario::ScenarioKey& k : scenario::scenario_keys())
    if (k.path.rfind("faults.", 0) == 0) sections.insert(k.path.substr(7, k.path.find('.', 7) - 7));
  const std::set<std::string> names(machine::kFaultNames.begin(), machine::kFaultNames.end());
  CHECK(sections == names);
  CHECK_FALSE(machine::any_fault_on(machine::FaultParams{}));
  for (const char* name : machine::kFaultNames) {
    INFO(name);
    machine::FaultParams f;
    bool* on = machine::fault_switch(f, name);
    REQUIRE(on != nullptr);
    *on = true;
    CHECK(machine::any_fault_on(f));
    CHECK(machine::fault_on(f, name));
  }
}
