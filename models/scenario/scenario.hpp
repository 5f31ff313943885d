// Scenario files (JSON): every parameter of a run with its default and its allowed values
// (docs/scenarios.md). Unknown keys, wrong types and values out of range are rejected with the
// file, the key path and what is allowed: one line, before anything runs.
#pragma once

#include <stdexcept>
#include <string>
#include <vector>

#include "machine/machine_params.hpp"

namespace div2a::scenario {

class ScenarioError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

struct VolumeSpec {
  std::string kind = "head";  // head, sphere, marschner-lobb, smooth, random, nifti
  int clen = 256;
  std::string file, labels;   // nifti
  bool remap_labels = false;
  unsigned seed = 1;
};

struct Scenario {
  std::string name;
  VolumeSpec volume;
  machine::MachineParams machine;
};

// Reads `path`, applies the overrides ("key.path=value", the value in JSON or a bare string) and
// checks everything. Throws ScenarioError: "FILE: KEY: rule (got VALUE)".
Scenario load(const std::string& path, const std::vector<std::string>& overrides = {});

// The product of a scenario's "sweep" lists, each point as --set overrides ("key.path=value").
std::vector<std::vector<std::string>> sweep_points(const std::string& path);

}  // namespace div2a::scenario
