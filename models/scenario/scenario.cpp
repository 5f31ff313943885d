#include "scenario/scenario.hpp"

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <functional>
#include <initializer_list>
#include <map>
#include <set>
#include <sstream>
#include <utility>

#include <nlohmann/json.hpp>

#include "common/files.hpp"
#include "common/text.hpp"
#include "common/text_checks.hpp"
#include "cost/cost_model.hpp"
#include "scenario/scenario_keys.hpp"

namespace div2a::scenario {

using nlohmann::json;

namespace {

// nlohmann parses iteratively but dumps and copies recursively: a file of a million '[' overflowed
// the stack. Scenario files are three levels deep.
constexpr int kMaxDepth = 64;
json::parser_callback_t depth_limit(const std::string& where) {
  return [where](int depth, json::parse_event_t, json&) {
    if (depth >= kMaxDepth) throw ScenarioError(where + ": nested deeper than " + std::to_string(kMaxDepth) + " levels");
    return true;
  };
}

// div2a sweep builds every point before running one: 40 lists of two values (a 500-byte file) were
// 2^40 points and an out-of-memory crash.
constexpr std::size_t kMaxSweepPoints = 100000;
// A sweep's list of points each setting several keys together (a sample of a sensitivity study),
// where the product of lists cannot say it.
constexpr const char* kSweepPointsKey = "points";
constexpr const char* kSweepPointsRule = "must be a non-empty list of objects of key.path: value, each a point";
const std::string& too_many_points() {
  static const std::string rule = "the product of the lists' lengths is more than " + std::to_string(kMaxSweepPoints) + " points";
  return rule;
}

// nlohmann keeps the last of two equal keys in one object without a word; a scenario with two
// "machine" sections would then run values the user never meant. The text is valid JSON (with
// comments) when this runs: a small scanner finds the first key that repeats in its object and
// names both places (byte offsets from 1, as the parser's own messages count).
void refuse_duplicate_keys(const std::string& t, const std::string& path) {
  struct Object {
    std::map<std::string, std::size_t> keys;  // decoded key -> byte offset of its quote
  };
  std::vector<Object> stack;
  std::vector<bool> is_object;  // per open bracket: object or array
  bool expect_key = false;
  for (std::size_t i = 0; i < t.size(); ++i) {
    const char c = t[i];
    if (c == '/' && i + 1 < t.size() && t[i + 1] == '/') {
      while (i < t.size() && t[i] != '\n') ++i;
    } else if (c == '/' && i + 1 < t.size() && t[i + 1] == '*') {
      i = t.find("*/", i + 2);
      if (i == std::string::npos) return;
      ++i;
    } else if (c == '{') {
      is_object.push_back(true);
      stack.emplace_back();
      expect_key = true;
    } else if (c == '[') {
      is_object.push_back(false);
    } else if (c == '}' || c == ']') {
      if (!is_object.empty() && is_object.back()) stack.pop_back();
      if (!is_object.empty()) is_object.pop_back();
      expect_key = false;
    } else if (c == ',') {
      expect_key = !is_object.empty() && is_object.back();
    } else if (c == '"') {
      std::size_t j = i + 1;
      while (j < t.size() && t[j] != '"') j += t[j] == '\\' ? 2 : 1;
      if (expect_key && !stack.empty()) {
        std::string key;
        try {
          key = json::parse(t.substr(i, j - i + 1)).get<std::string>();
        } catch (const json::exception&) {
          key = t.substr(i + 1, j - i - 1);
        }
        const auto [it, fresh] = stack.back().keys.emplace(key, i + 1);
        if (!fresh)
          throw ScenarioError(path + ": byte " + std::to_string(i + 1) + ": duplicate key " +
                              json(key).dump(-1, ' ', false, json::error_handler_t::replace) + " (first at byte " +
                              std::to_string(it->second) + "): a key may appear once in its object");
      }
      expect_key = false;
      i = j;
    }
  }
}

// The text as JSON (comments allowed); whatever the parser throws is a ScenarioError.
json parse_text(const std::string& text, const std::string& path) {
  try {
    json j = json::parse(text, depth_limit(path), true, true);
    refuse_duplicate_keys(text, path);
    return j;
  } catch (const json::parse_error& e) {
    throw ScenarioError(path + ": not valid JSON (byte " + std::to_string(e.byte) + ")");
  } catch (const json::out_of_range& e) {  // a number beyond a double: 1e400
    const std::string w = e.what();        // "[json.exception.out_of_range.406] number overflow ..."
    throw ScenarioError(path + ": not valid JSON (" + w.substr(w.find("] ") + 2) + ")");
  }
}

// While checked_ranges runs: every numeric key the Reader checks, with its range.
thread_local std::vector<KeyRange>* recorded_ranges = nullptr;

class Reader {
 public:
  explicit Reader(std::string file) : file_(std::move(file)) {}

  [[noreturn]] void fail(const std::string& key, const std::string& rule, const json* got = nullptr) const {
    std::string msg = file_ + ": " + key + ": " + rule;
    // replace: a --set value is any bytes, and dump() throws on what is not UTF-8.
    if (got) msg += " (got " + got->dump(-1, ' ', false, json::error_handler_t::replace) + ")";
    throw ScenarioError(msg);
  }
  const json& section(const json& root, const std::string& name, std::initializer_list<const char*> keys,
                      const std::string& parent = "") const {
    static const json empty = json::object();
    if (!root.contains(name)) return empty;
    const json& s = root.at(name);
    const std::string path = parent.empty() ? name : parent + "." + name;
    if (!s.is_object()) fail(path, "must be an object", &s);
    only(s, path, keys);
    return s;
  }
  void only(const json& obj, const std::string& path, std::initializer_list<const char*> keys) const {
    std::set<std::string> allowed(keys.begin(), keys.end());
    for (auto it = obj.begin(); it != obj.end(); ++it)
      if (!allowed.count(it.key())) {
        std::string list;
        for (const auto& k : allowed) list += (list.empty() ? "" : ", ") + k;
        fail(path.empty() ? it.key() : path + "." + it.key(), "unknown key; allowed here: " + list);
      }
  }
  double number(const json& s, const std::string& path, const char* key, double def, double lo, double hi) const {
    if (recorded_ranges) recorded_ranges->push_back(KeyRange{path + "." + key, lo, hi, false});
    if (!s.contains(key)) return def;
    const json& v = s.at(key);
    const std::string k = path + "." + key;
    const std::string range = "from " + fmt(lo) + " to " + fmt(hi);
    if (!v.is_number()) fail(k, "must be a number " + range, &v);
    const double d = v.get<double>();
    if (!(d >= lo && d <= hi)) fail(k, "must be " + range, &v);
    return d;
  }
  int integer(const json& s, const std::string& path, const char* key, int def, long lo, long hi) const {
    if (recorded_ranges)
      recorded_ranges->push_back(KeyRange{path + "." + key, static_cast<double>(lo), static_cast<double>(hi), true});
    if (!s.contains(key)) return def;
    const json& v = s.at(key);
    const std::string k = path + "." + key;
    const std::string range = "from " + std::to_string(lo) + " to " + std::to_string(hi);
    // 1e7 is an integer written as JSON writes a float: taken when its value is a whole number.
    const bool whole_float = v.is_number_float() && std::isfinite(v.get<double>()) &&
                             std::floor(v.get<double>()) == v.get<double>() && std::fabs(v.get<double>()) < 9.0e15;
    if (!v.is_number_integer() && !whole_float) fail(k, "must be an integer " + range, &v);
    const long long d = whole_float ? static_cast<long long>(v.get<double>()) : v.get<long long>();
    if (d < lo || d > hi) fail(k, "must be " + range, &v);
    return static_cast<int>(d);
  }
  bool boolean(const json& s, const std::string& path, const char* key, bool def) const {
    if (!s.contains(key)) return def;
    const json& v = s.at(key);
    if (!v.is_boolean()) fail(path + "." + key, "must be true or false", &v);
    return v.get<bool>();
  }
  std::string choice(const json& s, const std::string& path, const char* key, const std::string& def,
                     const std::vector<std::string>& allowed) const {
    if (!s.contains(key)) return def;
    const json& v = s.at(key);
    std::string list;
    for (const std::string& a : allowed) list += (list.empty() ? "" : ", ") + a;
    if (!v.is_string()) fail(path + "." + key, "must be one of " + list, &v);
    const std::string got = v.get<std::string>();
    for (const std::string& a : allowed)
      if (got == a) return got;
    fail(path + "." + key, "must be one of " + list, &v);
  }
  std::string text(const json& s, const std::string& path, const char* key) const {
    if (!s.contains(key)) return "";
    const json& v = s.at(key);
    if (!v.is_string()) fail(path.empty() ? key : path + "." + key, "must be a string", &v);
    return v.get<std::string>();
  }
  const std::string& file() const { return file_; }

 private:
  static std::string fmt(double v) {
    std::ostringstream o;
    o << v;
    return o.str();
  }
  std::string file_;
};

// The file as JSON (comments allowed), or one line saying why not: missing, a directory (which
// the stream would only report as a read error without the file's name), empty, or not JSON.
std::string read_file_text(const std::string& path) {
  check_regular_file(path, [](const std::string& m) { return ScenarioError(m); });
  std::ifstream in(path, std::ios::binary);
  if (!in) throw ScenarioError(path + ": cannot open");
  std::ostringstream text;
  text << in.rdbuf();
  if (text.str().empty()) throw ScenarioError(path + ": empty file (a scenario is a JSON object; {} takes every default)");
  return text.str();
}
json parse_file(const std::string& path) { return parse_text(read_file_text(path), path); }

void apply_override(const Reader& r, json& root, const std::string& item) {
  const std::size_t eq = item.find('=');
  if (eq == std::string::npos || eq == 0) r.fail("--set " + item, "must be key.path=value");
  const std::string path = item.substr(0, eq), text = item.substr(eq + 1);
  if (!valid_utf8(item)) r.fail("--set " + path, "must be valid UTF-8 (JSON holds nothing else)");
  if (std::count(path.begin(), path.end(), '.') >= kMaxDepth)  // the key path nests objects too
    r.fail("--set " + path, "nested deeper than " + std::to_string(kMaxDepth) + " levels");
  json value;
  try {
    value = json::parse(text, depth_limit(r.file() + ": --set " + path));
  } catch (const json::exception&) {
    // A bare word is a string; what starts as JSON text and is not (a quote left open, a lone
    // surrogate "\udc80", a bracket) is a mistake, not a word with its quotes kept.
    if (!text.empty() && (text.front() == '"' || text.front() == '[' || text.front() == '{'))
      r.fail("--set " + path, "is not valid JSON (got " + text + "): a string in quotes, a list or an object must be JSON");
    value = text;
  }
  json* node = &root;
  std::size_t start = 0;
  for (;;) {
    const std::size_t dot = path.find('.', start);
    const std::string key = path.substr(start, dot == std::string::npos ? std::string::npos : dot - start);
    if (key.empty()) r.fail("--set " + item, "must be key.path=value");
    if (dot == std::string::npos) {
      (*node)[key] = value;
      return;
    }
    if (!node->contains(key)) (*node)[key] = json::object();
    node = &(*node)[key];
    if (!node->is_object()) r.fail(path.substr(0, dot), "is not an object, cannot set " + path);
    start = dot + 1;
  }
}

}  // namespace

std::vector<KeyRange> checked_ranges(const std::string& json_text) {
  std::vector<KeyRange> out;
  struct Recording {
    explicit Recording(std::vector<KeyRange>* v) { recorded_ranges = v; }
    ~Recording() { recorded_ranges = nullptr; }
  } recording(&out);
  load_text(json_text, "(checked_ranges)");
  return out;
}

namespace {
Scenario from_json(json root, const std::string& path, const std::vector<std::string>& overrides);
}  // namespace

Scenario load(const std::string& path, const std::vector<std::string>& overrides) {
  return from_json(parse_file(path), path, overrides);
}

Scenario load_text(const std::string& text, const std::string& name, const std::vector<std::string>& overrides) {
  if (text.find_first_not_of(" \t\r\n") == std::string::npos)
    throw ScenarioError(name + ": empty (a scenario is a JSON object; {} takes every default)");
  return from_json(parse_text(text, name), name, overrides);
}

namespace {

// A section of the file: the object at a dotted path ("parts.chip"), each object on the way
// checked once to be an object holding only declared keys and sub-objects.
class Sections {
 public:
  Sections(const Reader& r, const json& root) : r_(r), root_(root) {
    for (const ScenarioKey& k : scenario_keys()) {
      std::string parent;
      for (std::size_t start = 0;;) {
        const std::size_t dot = k.path.find('.', start);
        const std::string child = k.path.substr(start, dot == std::string::npos ? std::string::npos : dot - start);
        children_[parent].insert(child);
        if (dot == std::string::npos) break;
        parent = parent.empty() ? child : parent + "." + child;
        start = dot + 1;
      }
    }
    children_[""].insert({"sweep", "$schema"});
  }
  void check_top_level() const { only(root_, ""); }
  bool present(const std::string& path) const { return find(path) != nullptr; }
  // The object at `path`, or an empty one when the file leaves it out.
  const json& at(const std::string& path) {
    static const json empty = json::object();
    const json* node = &root_;
    std::string so_far;
    for (std::size_t start = 0;;) {
      const std::size_t dot = path.find('.', start);
      const std::string name = path.substr(start, dot == std::string::npos ? std::string::npos : dot - start);
      so_far = so_far.empty() ? name : so_far + "." + name;
      if (!node->contains(name)) return empty;
      node = &node->at(name);
      if (!node->is_object()) r_.fail(so_far, "must be an object", node);
      if (checked_.insert(so_far).second) only(*node, so_far);
      if (dot == std::string::npos) return *node;
      start = dot + 1;
    }
  }
  // The value at a key's full path, or nullptr.
  const json* find(const std::string& path) const {
    const json* node = &root_;
    for (std::size_t start = 0;;) {
      const std::size_t dot = path.find('.', start);
      const std::string name = path.substr(start, dot == std::string::npos ? std::string::npos : dot - start);
      if (!node->is_object() || !node->contains(name)) return nullptr;
      node = &node->at(name);
      if (dot == std::string::npos) return node;
      start = dot + 1;
    }
  }

 private:
  void only(const json& obj, const std::string& path) const {
    const std::set<std::string>& allowed = children_.at(path);
    for (auto it = obj.begin(); it != obj.end(); ++it)
      if (!allowed.count(it.key())) {
        std::string list;
        for (const auto& k : allowed)
          if (k != "$schema") list += (list.empty() ? "" : ", ") + k;
        r_.fail(path.empty() ? it.key() : path + "." + it.key(), "unknown key; allowed here: " + list);
      }
  }
  const Reader& r_;
  const json& root_;
  std::map<std::string, std::set<std::string>> children_;
  std::set<std::string> checked_;
};

void read_classify(const Reader& r, const json& c, Scenario& sc) {
  const bool nifti = sc.volume.kind == "nifti";
  if (!nifti || !sc.volume.labels.empty())
    r.fail("volume.classify", "only a nifti volume without a label map (volume.labels) is classified by its values", &c);
  const std::string rule = "must be \"auto\", \"none\" or a list of 1 to 255 increasing value edges from 1 to 4095";
  if (c.is_string() && (c == "auto" || c == "none")) {
    sc.volume.classify = c.get<std::string>();
  } else if (c.is_array() && !c.empty() && c.size() <= 255) {
    sc.volume.classify = "bands";
    for (const json& e : c) {
      if (!e.is_number_integer() || e.get<long long>() < 1 || e.get<long long>() > kValueMax ||
          (!sc.volume.bands.empty() && e.get<long long>() <= sc.volume.bands.back()))
        r.fail("volume.classify", rule, &c);
      sc.volume.bands.push_back(e.get<int>());
    }
  } else {
    r.fail("volume.classify", rule, &c);
  }
}

// A speed-grade list: objects with exactly `fields`, the first (the grade's time) increasing.
void read_grades(const Reader& r, const json& s, const std::string& key, std::initializer_list<const char*> fields,
                 std::initializer_list<double> hi, const std::function<void(std::size_t, const std::vector<double>&)>& take) {
  if (!s.contains("grades")) return;
  const json& gs = s.at("grades");
  std::string names;
  for (const char* f : fields) names += std::string(names.empty() ? "" : ", ") + f;
  if (!gs.is_array() || gs.empty() || gs.size() > 64)
    r.fail(key, "must be a list of 1 to 64 grades {" + names + "}, fastest first", &gs);
  double before = 0;
  for (std::size_t i = 0; i < gs.size(); ++i) {
    const std::string gk = key + "[" + std::to_string(i) + "]";
    const json& g = gs[i];
    if (!g.is_object()) r.fail(gk, "must be an object {" + names + "}", &g);
    r.only(g, gk, fields);
    std::vector<double> v;
    auto h = hi.begin();
    for (const char* f : fields) {
      if (!g.contains(f)) r.fail(gk + "." + f, "missing: each grade gives " + names);
      v.push_back(r.number(g, gk, f, 0, v.empty() ? 1.0 : 0.0, *h++));
    }
    if (i > 0 && v[0] <= before)
      r.fail(gk + "." + *fields.begin(), "must be above the grade before it (" + num(before) + "): list the grades fastest first",
             &g.at(*fields.begin()));
    before = v[0];
    take(i, v);
  }
}

void read_processors(const Reader& r, const json& ps, Scenario& sc) {
  if (!ps.is_array()) r.fail("trace.processors", "must be a list of processor numbers", &ps);
  if (ps.empty()) r.fail("trace.processors", "must name at least one processor (leave the key out for all)", &ps);
  const int p = sc.machine.vp.memory.p;
  for (const json& e : ps) {
    if (!e.is_number_integer() || e.get<long long>() < 0 || e.get<long long>() >= p)
      r.fail("trace.processors", "each must be an integer from 0 to p-1 = " + std::to_string(p - 1), &e);
    if (std::find(sc.trace.processors.begin(), sc.trace.processors.end(), e.get<int>()) != sc.trace.processors.end())
      r.fail("trace.processors", "names processor " + std::to_string(e.get<int>()) + " twice", &ps);
    sc.trace.processors.push_back(e.get<int>());
  }
}

void read_voxel(const Reader& r, const json* v, Scenario& sc) {
  if (!v || !v->is_array() || v->size() != 3) r.fail("faults.sram_bit_flip.voxel", "must be [x, y, z]", v);
  const int clen = sc.machine.vp.memory.clen;
  for (std::size_t k = 0; k < 3; ++k) {
    const json& c = v->at(k);
    if (!c.is_number_integer() || c.get<long long>() < 0 || c.get<long long>() >= clen)
      r.fail("faults.sram_bit_flip.voxel", "each coordinate must be an integer from 0 to clen-1 = " + std::to_string(clen - 1),
             &c);
    sc.machine.faults.sram_bit_flip.voxel[k] = c.get<int>();
  }
}

// A fault's sub-object is there: the fault is on (docs/faults.md).
void turn_on_fault(const Reader& r, const std::string& section, Scenario& sc) {
  const std::string name = section.substr(section.find('.') + 1);
  const bool ring = name == "drop_message" || name == "duplicate_message" || name == "stuck_link" || name == "misroute";
  if (ring && sc.machine.vp.memory.p < 2) r.fail(section, "needs a ring: p at least 2");
  *machine::fault_switch(sc.machine.faults, name) = true;
}

// The rules that join a section's keys, once it is read.
void after_section(const Reader& r, const Sections& s, const std::string& section, Scenario& sc, bool derive_clock) {
  machine::MachineParams& mp = sc.machine;
  if (section == "volume") {
    const bool nifti = sc.volume.kind == "nifti";
    if (nifti && sc.volume.file.empty()) r.fail("volume.file", "is required when volume.kind is nifti");
    if (!nifti && (!sc.volume.file.empty() || !sc.volume.labels.empty()))
      r.fail("volume.file", "only a nifti volume reads files");
    // Keys that would do nothing for this kind of volume are refused, not ignored.
    if (nifti && s.find("volume.clen"))
      r.fail("volume.clen", "a nifti volume takes its edge from its file (padded to a power of two): leave volume.clen out",
             s.find("volume.clen"));
    if (s.find("volume.remap_labels") && (!nifti || sc.volume.labels.empty()))
      r.fail("volume.remap_labels", "only a nifti volume's label map (volume.labels) is remapped", s.find("volume.remap_labels"));
    if (s.find("volume.seed") && sc.volume.kind != "smooth" && sc.volume.kind != "random")
      r.fail("volume.seed", "only the smooth and random volumes take a seed (volume.kind is " + sc.volume.kind + ")",
             s.find("volume.seed"));
    mp.vp.memory.clen = sc.volume.clen;
  } else if (section == "voxel_processor") {
    if (derive_clock) mp.vp.clock_period_ns = timing::tmin_ns(mp.vp.delays, mp.vp.r3, mp.vp.corner, mp.vp.sram_access_ns);
  } else if (section == "render") {
    sc.threshold_given = s.find("render.threshold") != nullptr;
  } else if (section == "parts.chip") {
    // Checked as a derived quantity, not key by key: keys each inside their ranges can still price
    // a die at infinity (a pad-limited die of a few m^2 yields exp(-D A) = 0 in a double). The
    // paper's one-chip design, 472 signal pins, the most the model prices (div2a_parts), must
    // have a finite price.
    const cost::CustomChip k = cost::custom_chip("the one-chip design", 472, 0.0, sc.parts.chip);
    if (!std::isfinite(k.usd()) || !(k.yield > 0))
      r.fail("parts.chip", "the keys price a die at infinity: the one-chip design's 472 signal pins pad-limit it to " +
                               num(k.die_mm2) + " mm^2 (pad_pitch_um " + num(sc.parts.chip.pad_pitch_um) + ", corner_mm " +
                               num(sc.parts.chip.corner_mm) +
                               "), whose yield exp(-defects_per_cm2 * area) is 0 (smaller pads, corners or defects)");
  } else if (section == "parts.sram") {
    const cost::CostParams& cp = sc.parts;
    if (!is_power_of_two(cp.sram.part_depth))
      r.fail("parts.sram.part_depth", "must be a power of two from 1024 to 1073741824", s.find("parts.sram.part_depth"));
    for (const cost::SramGrade& g : cp.sram.grades)
      if (cp.sram.standby_ma > g.operating_ma)
        r.fail("parts.sram.standby_ma",
               "must not be above a grade's operating current (the " + num(g.ns) + " ns grade's " + num(g.operating_ma) + " mA)",
               s.find("parts.sram.standby_ma"));
  } else if (section == "sequence") {
    const double last = mp.render.view.elevation_deg + (sc.sequence.frames - 1) * sc.sequence.elevation_step_deg;
    if (!(last >= -90.0 && last <= 90.0))
      r.fail("sequence.elevation_step_deg",
             "must keep the last frame's elevation from -90 to 90 (it reaches " +
                 std::to_string(static_cast<long>(std::lround(last))) + ")",
             s.find("sequence.elevation_step_deg"));
  } else if (section == "trace") {
    if (sc.trace.to_us < sc.trace.from_us) r.fail("trace.to_us", "must not be below trace.from_us", s.find("trace.to_us"));
    // The waveform's window in microseconds instead of cycles (docs/traces.md, "One time axis").
    for (const auto& [us, cycles] :
         {std::pair<const char*, const char*>{"trace.vcd_from_us", "trace.vcd_from_cycle"}, {"trace.vcd_us", "trace.vcd_cycles"}})
      if (s.find(us) && s.find(cycles)) r.fail(us, std::string("give it or ") + cycles + ", not both", s.find(us));
    const double cycle_us = mp.vp.clock_period_ns * 1e-3;
    if (s.find("trace.vcd_from_us"))
      sc.trace.vcd_from_cycle = static_cast<long long>(std::ceil(sc.trace.vcd_from_us / cycle_us - 1e-9));
    if (s.find("trace.vcd_us"))
      sc.trace.vcd_cycles = std::max(1LL, static_cast<long long>(std::ceil(sc.trace.vcd_us / cycle_us - 1e-9)));
    if (sc.trace.vcd_cycles > 10'000'000) r.fail("trace.vcd_us", "must be at most 1e7 clock periods", s.find("trace.vcd_us"));
  } else if (section == "checks") {
    // The loosely-timed voxel processor has no controller copies to compare: the check is off there
    // by default, and asking for it is refused in finish().
    if (!s.find("checks.lockstep") && mp.vp.evaluation == vp::Evaluation::LooselyTimed) mp.checks.lockstep = false;
    if (mp.checks.watchdog_us > 0 && mp.checks.watchdog_us < machine::kMinWatchdogUs)
      r.fail("checks.watchdog_us", "must be 0 (off) or from 0.001 to 1e+09", s.find("checks.watchdog_us"));
  }
}

// The rules that join keys of several sections, and the warnings.
Scenario finish(const Reader& r, const Sections& s, Scenario sc) {
  machine::MachineParams& mp = sc.machine;
  const std::string& path = r.file();
  const machine::FaultParams& f = mp.faults;
  const bool any_fault = machine::any_fault_on(f);
  // The loosely-timed level has no stages, banks or controllers (docs/scheduler.md, "Evaluation
  // levels"): what needs them is refused, naming the key.
  if (mp.vp.evaluation == vp::Evaluation::LooselyTimed) {
    const std::string why =
        "is not available with voxel_processor.evaluation loosely_timed (no stages, banks or "
        "controllers there; use fast)";
    if (sc.trace.vcd) r.fail("trace.vcd", why, s.find("trace.vcd"));
    if (mp.checks.lockstep) r.fail("checks.lockstep", why, s.find("checks.lockstep"));
    if (mp.checks.memory) r.fail("checks.memory", why, s.find("checks.memory"));
    for (const char* k : {"faults.sram_bit_flip", "faults.controller_upset", "faults.stuck_result_fifo"})
      if (s.find(k)) r.fail(k, why, s.find(k));
  }
  // A sequence renders its frames on one machine: a fault would strike only the first frame's
  // state (or each frame again), so the two are refused together, before anything runs.
  if (sc.sequence.frames > 1 && (any_fault || (s.find("faults") && !s.find("faults")->empty())))
    r.fail("sequence.frames", "must be 1 with a fault injected (each frame would inject it again)", s.find("sequence.frames"));
  // Code and data placed on-chip must fit its 2K words (SPRS038, memory map; docs/c40.md, "Where
  // code, data and messages live"): the key that put the larger part there is named.
  if (mp.dsp.cost_model == machine::DspCostModelKind::Counted && mp.dsp.on_chip_words_used() > machine::kOnChipWords) {
    const bool code = mp.dsp.code_memory == machine::DspMemory::OnChip;
    const char* key = code ? "dsp.code_memory" : "dsp.data_memory";
    r.fail(key,
           "on_chip does not fit: " + std::to_string(mp.dsp.on_chip_words_used()) + " words of code (" +
               std::to_string(code ? mp.dsp.code_words() : 0) + ") and data against the C40's " +
               std::to_string(machine::kOnChipWords) + " words on-chip; place code or data in local or global memory",
           s.find(key));
  }
  // A speed grade sets the DSP's cycle and, unless given, its ports' rate (data sheet SPRS038); a
  // cycle given beside it must be the grade's (scenario.json writes both).
  if (mp.dsp.grade > 0) {
    const machine::DspGradeFacts& g = machine::kDspGrades[static_cast<std::size_t>(mp.dsp.grade - 1)];
    if (s.find("dsp.cycle_ns") && mp.dsp.cycle_ns != g.cycle_ns)
      r.fail("dsp.cycle_ns",
             "must be " + num(g.cycle_ns) + " with dsp.grade " + g.name + " (give the grade or the cycle, not both)",
             s.find("dsp.cycle_ns"));
    mp.dsp.cycle_ns = g.cycle_ns;
    if (!s.find("link.bytes_per_second")) mp.link.bytes_per_second = g.port_bytes_per_second;
  }
  mp.render.lut = render::default_lut();
  if (sc.volume.kind == "marschner-lobb") mp.render.lut[1] = LutEntry{220, 200, 120, 40, 120};

  // Keys that do nothing with the others as they are: a warning each (the run goes on; a sweep
  // may well set them for its other points).
  auto unused = [&](const std::string& key, const std::string& why) {
    if (s.find(key)) sc.warnings.push_back(path + ": " + key + ": has no effect: " + why);
  };
  if (!mp.render.view.perspective) unused("view.eye_distance", "the view is parallel (view.perspective is false)");
  if (!mp.render.previewing) unused("render.threshold", "previewing is off (render.previewing is false)");
  if (!mp.render.early_termination)
    unused("render.termination_opacity", "early termination is off (render.early_termination is false)");
  if (!sc.trace.events && !sc.trace.vcd)
    for (const char* k : {"processors", "from_us", "to_us"})
      unused(std::string("trace.") + k, "neither trace.events nor trace.vcd is on");
  if (!sc.trace.events) unused("trace.max_events", "trace.events is off");
  if (!sc.trace.vcd)
    for (const char* k : {"vcd_from_cycle", "vcd_cycles", "max_waveform_bytes"})
      unused(std::string("trace.") + k, "trace.vcd is off");

  // A part faster than every listed grade: priced and powered as the fastest, and said so.
  const cost::CostParams& cp = sc.parts;
  bool beyond = false;
  const cost::SramGrade& sg = cost::sram_grade(cp.sram, mp.vp.sram_access_ns, &beyond);
  if (beyond)
    sc.warnings.push_back(path + ": voxel_processor.sram_access_ns: " + num(mp.vp.sram_access_ns) +
                          " ns is faster than every grade of parts.sram.grades: its SRAM is priced and powered as the fastest (" +
                          num(sg.ns) + " ns)");
  const cost::DspGrade& dg = cost::dsp_grade(cp.dsp, mp.dsp.effective_cycle_ns(), &beyond);
  if (beyond)
    sc.warnings.push_back(path + (mp.dsp.speed_factor == 1.0 ? ": dsp.cycle_ns: " : ": dsp.cycle_ns / dsp.speed_factor: ") +
                          num(mp.dsp.effective_cycle_ns()) +
                          " ns is faster than every grade of parts.dsp.grades: its DSP is priced as the fastest (" +
                          num(dg.cycle_ns) + " ns)");

  // The rules that join several keys: the subcube size, the memory path's timing.
  try {
    if (sc.volume.kind != "nifti") make_geometry(mp.vp.memory);
  } catch (const ConfigError& e) {
    const std::string key = e.key() == "clen" ? "volume.clen" : "machine." + e.key();
    const std::string what = e.what();
    throw ScenarioError(path + ": " + key + what.substr(e.key().size()));
  }
  const std::string v37 =
      timing::setup_violation(mp.vp.delays, mp.vp.r3, mp.vp.corner, mp.vp.sram_access_ns, mp.vp.clock_period_ns);
  if (!v37.empty()) throw ScenarioError(path + ": voxel_processor.clock_period_ns: " + v37);
  return sc;
}

// One declared key of a plain kind, from its section: checked against its declaration, and set
// only when the file gives it (the struct's default stands otherwise).
void read_key(const Reader& r, const json& s, const ScenarioKey& k, Scenario& sc) {
  const std::string section = k.section(), name = k.name();
  const char* key = name.c_str();
  switch (k.kind) {
    case keys::Kind::Integer: {
      const long long v = r.integer(s, section, key, 0, static_cast<long>(k.lo), static_cast<long>(k.upper(sc)));
      if (s.contains(name)) k.set(sc, json(v));
      break;
    }
    case keys::Kind::Number: {
      const double v = r.number(s, section, key, 0, k.lo, k.upper(sc));
      if (s.contains(name)) k.set(sc, json(v));
      break;
    }
    case keys::Kind::Boolean:
      if (s.contains(name)) k.set(sc, json(r.boolean(s, section, key, false)));
      break;
    case keys::Kind::Choice:
      if (s.contains(name)) k.set(sc, json(r.choice(s, section, key, "", k.names)));
      break;
    case keys::Kind::Text:
      if (s.contains(name)) k.set(sc, json(r.text(s, section, key)));
      break;
    case keys::Kind::Special:
      break;  // read by its own code in from_json
  }
}

Scenario from_json(json root, const std::string& path, const std::vector<std::string>& overrides) {
  Reader r(path);
  if (!root.is_object()) r.fail("(top level)", "must be an object");
  for (const std::string& o : overrides) apply_override(r, root, o);
  std::size_t sweep_count = 0;
  Sections sections(r, root);
  sections.check_top_level();
  if (root.contains("sweep")) {  // checked here, run by div2a sweep (sweep_points)
    const json& sw = root.at("sweep");
    if (!sw.is_object() || sw.empty()) r.fail("sweep", "must be an object of key.path: [values]", &sw);
    std::size_t points = 1;
    for (auto it = sw.begin(); it != sw.end(); ++it) {
      if (!it.value().is_array() || it.value().empty())
        r.fail("sweep." + it.key(), "must be a non-empty list of values", &it.value());
      // A sweep inside a point would be ignored (each point is one run), and a key inside another
      // swept key would label a row with a value the run does not take: both refused.
      if (it.key() == "sweep" || it.key().rfind("sweep.", 0) == 0)
        r.fail("sweep." + it.key(), "a sweep cannot sweep its own sweep (nested sweeps are not run: list the keys in one sweep)");
      if (it.key() == kSweepPointsKey) {
        const auto inside = [](const std::string& a, const std::string& b) {
          return a.size() > b.size() && a.compare(0, b.size() + 1, b + ".") == 0;
        };
        for (const json& point : it.value()) {
          if (!point.is_object()) r.fail("sweep.points", kSweepPointsRule, &point);
          for (auto m = point.begin(); m != point.end(); ++m) {
            if (m.key() == "sweep" || m.key().rfind("sweep.", 0) == 0)
              r.fail("sweep.points", "a point cannot set the sweep (nested sweeps are not run)", &point);
            for (auto n = point.begin(); n != point.end(); ++n)
              if (inside(n.key(), m.key())) r.fail("sweep.points", n.key() + " is inside " + m.key() + " in one point", &point);
            for (auto jt = sw.begin(); jt != sw.end(); ++jt)
              if (jt != it && (jt.key() == m.key() || inside(jt.key(), m.key()) || inside(m.key(), jt.key())))
                r.fail("sweep." + jt.key(), "is set by sweep.points too (" + m.key() +
                                                "): the row's label would disagree with the run (sweep one of them)");
          }
        }
      }
      for (auto jt = sw.begin(); jt != sw.end(); ++jt)
        if (jt != it && jt.key().size() > it.key().size() && jt.key().compare(0, it.key().size() + 1, it.key() + ".") == 0)
          r.fail("sweep." + jt.key(), "is inside sweep." + it.key() +
                                          ", which sets it too: the row's label would disagree with the run (sweep one of them)");
      points *= it.value().size();
      if (points > kMaxSweepPoints) r.fail("sweep", too_many_points());
    }
    sweep_count = points;
  }
  if (root.contains("$schema") && !root.at("$schema").is_string()) r.fail("$schema", "must be a string", &root.at("$schema"));

  Scenario sc;
  sc.file = path;
  sc.sweep_points = sweep_count;
  machine::MachineParams& mp = sc.machine;
  bool derive_clock = false;
  const json* got = nullptr;
  std::string current;
  for (const ScenarioKey& k : scenario_keys()) {
    const std::string section = k.section();
    if (section != current) {
      if (!current.empty()) after_section(r, sections, current, sc, derive_clock);
      current = section;
      sections.at(section.substr(0, section.find('.')));  // a section of sub-objects (parts, faults) holds only them
      // A fault's sub-object present turns it on; absent, its keys are not read.
      if (section.rfind("faults.", 0) == 0) {
        if (!sections.present(section)) continue;
        sections.at(section);
        turn_on_fault(r, section, sc);
      }
    }
    if (section.rfind("faults.", 0) == 0 && !sections.present(section)) continue;
    const json& s = section.empty() ? root : sections.at(section);
    if (k.kind != keys::Kind::Special) {
      read_key(r, s, k, sc);
      continue;
    }
    got = s.contains(k.name()) ? &s.at(k.name()) : nullptr;
    if (k.path == "volume.classify") {
      if (got) read_classify(r, *got, sc);
    } else if (k.path == "voxel_processor.clock_period_ns") {
      // "tmin": the period the memory path allows for the placement, corner and SRAM (docs/clocking.md).
      derive_clock = got && *got == json("tmin");
      if (!derive_clock && got && got->is_string())
        r.fail("voxel_processor.clock_period_ns", "must be a number from 1 to 1000 or \"tmin\"", got);
      if (!derive_clock)
        mp.vp.clock_period_ns = r.number(s, "voxel_processor", "clock_period_ns", mp.vp.clock_period_ns, k.lo, k.hi);
    } else if (k.path == "parts.sram.grades") {
      read_grades(r, s, "parts.sram.grades", {"ns", "operating_ma", "usd_per_mbit"}, {1000, 1e5, 1e6},
                  [&](std::size_t i, const std::vector<double>& v) {
                    if (i == 0) sc.parts.sram.grades.clear();
                    sc.parts.sram.grades.push_back(cost::SramGrade{v[0], v[1], v[2]});
                  });
    } else if (k.path == "parts.dsp.grades") {
      read_grades(r, s, "parts.dsp.grades", {"cycle_ns", "usd"}, {10000, 1e7}, [&](std::size_t i, const std::vector<double>& v) {
        if (i == 0) sc.parts.dsp.grades.clear();
        sc.parts.dsp.grades.push_back(cost::DspGrade{v[0], v[1]});
      });
    } else if (k.path == "trace.processors") {
      if (got) read_processors(r, *got, sc);
    } else if (k.path == "faults.sram_bit_flip.voxel") {
      read_voxel(r, got, sc);
    }
  }
  after_section(r, sections, current, sc, derive_clock);
  return finish(r, sections, std::move(sc));
}
}  // namespace

}  // namespace div2a::scenario

namespace div2a::scenario {

namespace {

// The sweep's lists as the file writes them: the keys in the file's order and each value's text
// as written (1e6 stays 1e6, which nlohmann's DOM would print as 1000000.0), read by nlohmann's SAX
// interface, whose number_float callback receives the number's text. A nested value is its compact
// JSON with the same spelling. Runs on text that parse_text() has accepted.
class SweepTexts : public json::json_sax_t {
 public:
  struct Value {
    std::string text;  // compact JSON as written
    bool is_string = false;
    std::string string;  // the decoded string, for a string value
  };
  std::vector<std::pair<std::string, std::vector<Value>>> lists;
  bool whole_values = false;  // each member of the sweep object is one value, not a list of them

  bool null() override { return scalar("null"); }
  bool boolean(bool v) override { return scalar(v ? "true" : "false"); }
  bool number_integer(number_integer_t v) override { return scalar(std::to_string(v)); }
  bool number_unsigned(number_unsigned_t v) override { return scalar(std::to_string(v)); }
  bool number_float(number_float_t, const string_t& s) override { return scalar(s); }
  bool string(string_t& s) override {
    if (!recording() && at_value()) {
      lists.back().second.push_back(Value{json(s).dump(), true, s});
      return true;
    }
    return scalar(json(s).dump());
  }
  bool binary(binary_t&) override { return true; }  // not in JSON text
  bool start_object(std::size_t) override { return open('{'); }
  bool end_object() override { return close('}'); }
  bool start_array(std::size_t) override { return open('['); }
  bool end_array() override { return close(']'); }
  bool key(string_t& k) override {
    if (recording()) {
      separate();
      text_ += json(k).dump() + ":";
      after_key_ = true;
    } else if (depth_ == 1) {
      root_key_ = k;
    } else if (depth_ == 2 && in_sweep_) {
      lists.emplace_back(k, std::vector<Value>{});
    }
    return true;
  }
  bool parse_error(std::size_t, const std::string&, const nlohmann::detail::exception&) override { return false; }

 private:
  // Containers open: the root object 1, the sweep object 2, a list 3, inside a list's value more.
  int depth_ = 0;
  bool in_sweep_ = false;
  std::string root_key_;
  std::string text_;         // the nested value being written
  std::vector<bool> first_;  // per container open in it: no value yet
  bool after_key_ = false;

  bool list_open_ = false;  // the sweep's current value is a list (depth 3 is inside it)

  bool in_list() const { return in_sweep_ && depth_ == 3 && list_open_; }
  // A value the lists record: a list's item, or (whole_values) the sweep object's member itself.
  bool at_value() const { return in_list() || (whole_values && in_sweep_ && depth_ == 2); }
  bool recording() const { return !first_.empty(); }
  void separate() {
    if (after_key_) {
      after_key_ = false;
      return;
    }
    if (!first_.back()) text_ += ',';
    first_.back() = false;
  }
  bool scalar(const std::string& t) {
    if (recording()) {
      separate();
      text_ += t;
    } else if (at_value()) {
      lists.back().second.push_back(Value{t, false, {}});
    }
    return true;
  }
  bool open(char c) {
    if (recording()) {
      separate();
    } else if (at_value()) {
      text_.clear();
    } else {
      if (depth_ == 1 && c == '{' && root_key_ == "sweep") in_sweep_ = true;
      if (depth_ == 2) list_open_ = c == '[';  // anything else is refused with its text
      ++depth_;
      return true;
    }
    text_ += c;
    first_.push_back(true);
    return true;
  }
  bool close(char c) {
    if (!recording()) {
      --depth_;
      if (depth_ == 1) in_sweep_ = false;
      return true;
    }
    text_ += c;
    first_.pop_back();
    if (!recording()) lists.back().second.push_back(Value{text_, false, {}});
    return true;
  }
};

// A string value is written bare when --set reads it back as the same string (a bare word that is
// not JSON, apply_override), else as its JSON text.
std::string set_text(const SweepTexts::Value& v) {
  if (!v.is_string || v.string.empty()) return v.text;
  for (const char c : v.string)
    if (static_cast<unsigned char>(c) <= ' ' || c == 0x7f) return v.text;
  // "true", "12", "[1]", "\"x\"" would be read as JSON: quoted.
  return json::accept(v.string) ? v.text : v.string;
}

}  // namespace

std::vector<std::vector<std::string>> sweep_points(const std::string& path) {
  return sweep_points_text(read_file_text(path), path);
}

std::vector<std::vector<std::string>> sweep_points_text(const std::string& text, const std::string& path) {
  const json root = parse_text(text, path);  // every rule of the file (depth, duplicate keys)
  if (!root.is_object() || !root.contains("sweep") || !root.at("sweep").is_object())
    throw ScenarioError(path + ": sweep: the scenario has no sweep (an object of key.path: [values])");
  SweepTexts lists;
  json::sax_parse(text, &lists, json::input_format_t::json, true, true);
  std::vector<std::vector<std::string>> points{{}};
  for (const auto& [key, values] : lists.lists) {  // the file's order: the first key varies slowest
    const json& got = root.at("sweep").at(key);
    if (values.empty())
      throw ScenarioError(path + ": sweep." + key + ": must be a non-empty list of values (got " +
                          got.dump(-1, ' ', false, json::error_handler_t::replace) + ")");
    if (points.size() * values.size() > kMaxSweepPoints) throw ScenarioError(path + ": sweep: " + too_many_points());
    std::vector<std::vector<std::string>> next;
    next.reserve(points.size() * values.size());
    for (const auto& p : points)
      for (std::size_t i = 0; i < values.size(); ++i) {
        auto q = p;
        if (key == kSweepPointsKey) {  // one entry sets its keys together, each spelled as written
          if (!got.at(i).is_object())
            throw ScenarioError(path + ": sweep.points: " + kSweepPointsRule + " (got " +
                                got.at(i).dump(-1, ' ', false, json::error_handler_t::replace) + ")");
          SweepTexts members;
          members.whole_values = true;
          const std::string wrapped = "{\"sweep\":" + values[i].text + "}";
          json::sax_parse(wrapped, &members, json::input_format_t::json, true, true);
          for (const auto& [k, v] : members.lists) q.push_back(k + "=" + set_text(v.at(0)));
        } else {
          q.push_back(key + "=" + set_text(values[i]));
        }
        next.push_back(std::move(q));
      }
    points.swap(next);
  }
  return points;
}

}  // namespace div2a::scenario
