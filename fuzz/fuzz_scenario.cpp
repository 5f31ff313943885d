// libFuzzer target: div2a::scenario::load and sweep_points on a scenario file.
// The input up to its first NUL byte is the file; each NUL-separated piece after it (at most 8) is a
// --set override ("key.path=value"). A plain JSON file has no NUL, so the seeds are the scenarios as
// they are. The target loads the file with the overrides, lists its sweep points and loads the
// first few of them as div2a sweep would. Only ScenarioError is expected.
#include <cstddef>
#include <cstdint>
#include <cstring>
#include <string>
#include <vector>

#include "fuzz_common.hpp"
#include "scenario/scenario.hpp"

namespace sc = div2a::scenario;

// machine_params.hpp includes <systemc>, so libsystemc is linked and wants an sc_main; libFuzzer's
// main() runs instead and nothing here starts a simulation.
extern "C" int sc_main(int, char**) { return 0; }

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  static const div2a_fuzz::TempFile file("in.json");
  const char* begin = reinterpret_cast<const char*>(data);
  const char* end = begin + size;
  const char* nul = static_cast<const char*>(std::memchr(begin, 0, size));
  const char* file_end = nul ? nul : end;
  div2a_fuzz::write_file(file.path(), data, static_cast<std::size_t>(file_end - begin));
  std::vector<std::string> overrides;
  for (const char* p = nul; p && p < end && overrides.size() < 8;) {
    const char* q = static_cast<const char*>(std::memchr(p + 1, 0, static_cast<std::size_t>(end - p - 1)));
    overrides.emplace_back(p + 1, q ? q : end);
    p = q;
  }

  try {
    sc::load(file.path(), overrides);
  } catch (const sc::ScenarioError&) {
  }
  std::vector<std::vector<std::string>> points;
  try {
    points = sc::sweep_points(file.path());
  } catch (const sc::ScenarioError&) {
    return 0;
  }
  if (points.empty()) div2a_fuzz::violated("a sweep has at least one point");
  for (std::size_t i = 0; i < points.size() && i < 4; ++i) {
    std::vector<std::string> sets = points[i];
    sets.insert(sets.end(), overrides.begin(), overrides.end());
    try {
      sc::load(file.path(), sets);
    } catch (const sc::ScenarioError&) {
    }
  }
  return 0;
}
