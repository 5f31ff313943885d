#include "simulation/load_cache.hpp"

#include <sys/stat.h>

#include <exception>
#include <memory>

#include "scenario/scenario.hpp"
#include "simulation/interruptibly.hpp"
#include "simulation/sim_context.hpp"
#include "voxel_processor/evaluation.hpp"

namespace div2a::simulation {

namespace {

// One bank of the kept loading: its array, and its access counts at the end of the loading (what
// a reusing bank starts from, not what the frame left).
struct KeptBank {
  ZeroedBytes bytes;  // empty while a machine's bank holds it
  std::uint64_t reads = 0, writes = 0;
};

// One loading, the last kept (a sweep over the volume, the outer key, reuses each in turn; more
// would hold a paper-sized volume's banks, about 100 MB, each). Its arrays are the banks' own,
// moved, never copied: while a run uses them they are in its machine (`lent_to`), and they come
// back when the machine is done with them (give_back_loading).
struct Kept {
  bool valid = false;                              // the arrays are here, for a run with the same banks
  const machine::Div2aMachine* lent_to = nullptr;  // the machine whose banks hold them
  bool made_by_lent = false;                       // that machine made the loading (counted kept when it comes back)
  Geometry geometry;
  std::shared_ptr<const Volume> volume;      // compared exactly: no hash to collide
  std::vector<std::vector<KeptBank>> banks;  // [processor][bank]
};

Kept& kept() {
  static Kept k;
  return k;
}
LoadCacheCounts& counts() {
  static LoadCacheCounts c;
  return c;
}
std::string last_prepared_point;  // the parent's: the signature of the last point it loaded for

bool same_volume(const Volume& a, const Volume& b) { return a.clen == b.clen && a.value == b.value && a.segment == b.segment; }

bool same_banks(const Kept& k, const Prepared& pr) {
  const Geometry &a = k.geometry, &b = pr.geometry;
  return k.valid && a.clen == b.clen && a.p == b.p && a.ilv == b.ilv && a.sclen == b.sclen && a.bank_depth == b.bank_depth &&
         same_volume(*k.volume, pr.volume);
}

bool keeping = false;  // keep_loadings

// Only the fast evaluation's bulk stores can skip their bank writes (VoxelProcessor::set_stores_skip_banks).
bool reusable(const Prepared& pr) {
  return keeping && pr.scenario.reuse_loading && pr.machine.vp.evaluation == vp::Evaluation::Fast;
}

// After m's loading, complete: what the kept loading needs besides the arrays, which m's banks
// keep until the machine is done with them. It replaces the loading kept before.
void lend_fresh(const Prepared& pr, const machine::Div2aMachine& m) {
  Kept& k = kept();
  k = Kept{};
  k.geometry = pr.geometry;
  k.volume = kept_volume_equal_to(pr.volume);  // the generated volume's, when it is that one
  if (!k.volume) k.volume = std::make_shared<const Volume>(pr.volume);
  k.banks.resize(static_cast<std::size_t>(pr.geometry.p));
  for (int i = 0; i < pr.geometry.p; ++i)
    for (int b = 0; b < kBankCount; ++b) {
      const vp::SramBank& bank = m.image_processor(i).voxel_processor.bank(b);
      k.banks[static_cast<std::size_t>(i)].push_back(KeptBank{ZeroedBytes{}, bank.reads(), bank.writes()});
    }
  k.lent_to = &m;
  k.made_by_lent = true;
}

struct Generated {
  bool valid = false;
  std::string kind;
  unsigned seed = 0;
  int clen = 0;
  std::shared_ptr<const Volume> volume;  // shared with the kept loading and the golden renderer's thread
};
Generated& generated() {
  static Generated g;
  return g;
}

}  // namespace

void keep_loadings(bool on) { keeping = on; }
bool keeping_loadings() { return keeping; }

Volume generated_volume(const scenario::VolumeSpec& spec, int clen, bool reuse, const std::function<bool()>& stop) {
  // A generator is a pure function of its copies: on a thread of its own when a stop may come.
  const auto make = [&] {
    return stop ? interruptibly<Volume>([spec, clen] { return generate_volume(spec, clen); }, stop) : generate_volume(spec, clen);
  };
  if (!reuse || !keeping) return make();
  Generated& g = generated();
  if (!(g.valid && g.kind == spec.kind && g.seed == spec.seed && g.clen == clen)) {
    g.valid = false;
    g.volume = std::make_shared<const Volume>(make());
    g.kind = spec.kind;
    g.seed = spec.seed;
    g.clen = clen;
    g.valid = true;
  }
  return *g.volume;
}

std::shared_ptr<const Volume> kept_volume_equal_to(const Volume& v) {
  const Kept& k = kept();
  if (k.volume && same_volume(*k.volume, v)) return k.volume;
  const Generated& g = generated();
  if (g.valid && g.volume && same_volume(*g.volume, v)) return g.volume;
  return nullptr;
}

namespace {
struct FileIdentity {
  dev_t device = 0;
  ino_t inode = 0;
  off_t size = 0;
  long long mtime_ns = 0;
  bool operator==(const FileIdentity& o) const {
    return device == o.device && inode == o.inode && size == o.size && mtime_ns == o.mtime_ns;
  }
};
struct KeptSamples {
  std::string path;
  FileIdentity identity;
  Samples samples;
};
std::vector<KeptSamples>& kept_samples() {
  static std::vector<KeptSamples> k;
  return k;
}
bool identity_of(const std::string& path, FileIdentity& id) {
  struct stat st {};
  if (::stat(path.c_str(), &st) != 0) return false;
  id = FileIdentity{st.st_dev, st.st_ino, st.st_size,
                    static_cast<long long>(st.st_mtim.tv_sec) * 1000000000LL + st.st_mtim.tv_nsec};
  return true;
}
}  // namespace

Samples nifti_samples(const std::string& path, bool reuse) {
  FileIdentity id;
  if (!reuse || !keeping || !identity_of(path, id)) return read_nifti(path);  // read_nifti names what is wrong
  std::vector<KeptSamples>& k = kept_samples();
  for (const KeptSamples& e : k)
    if (e.path == path && e.identity == id) {
      ++counts().nifti_reused;
      return e.samples;
    }
  Samples s = read_nifti(path);
  FileIdentity after;  // a file rewritten while it was read is not kept
  if (identity_of(path, after) && after == id) {
    if (k.size() == 2) k.erase(k.begin());
    k.push_back(KeptSamples{path, id, s});
  }
  return s;
}

bool load_voxel_memories(machine::Div2aMachine& m, const Prepared& pr) {
  if (!reusable(pr)) {
    m.load();
    return false;
  }
  Kept& k = kept();
  if (!same_banks(k, pr)) {
    k = Kept{};  // one loading is kept: the last one goes before this one is made, not after
    m.load();
    if (!m.load_stopped()) lend_fresh(pr, m);  // a loading cut short is no loading to keep
    return false;
  }
  // The broadcast as before (the bus's, the image processors' and the controllers' counts and
  // the voxel processors' cycles come from it), the banks from the kept loading.
  for (int i = 0; i < pr.geometry.p; ++i) m.image_processor(i).voxel_processor.set_stores_skip_banks(true);
  m.load();
  for (int i = 0; i < pr.geometry.p; ++i) m.image_processor(i).voxel_processor.set_stores_skip_banks(false);
  if (m.load_stopped()) return true;  // the run ends here: the arrays stay in the cache
  k.valid = false;
  k.lent_to = &m;
  k.made_by_lent = false;
  try {
    for (int i = 0; i < pr.geometry.p; ++i)
      for (int b = 0; b < kBankCount; ++b) {
        KeptBank& kb = k.banks[static_cast<std::size_t>(i)][static_cast<std::size_t>(b)];
        m.image_processor(i).voxel_processor.bank(b).restore(kb.bytes, kb.reads, kb.writes);
      }
  } catch (...) {  // a model error: some arrays moved, the rest not; none is a loading any more
    k = Kept{};
    throw;
  }
  ++counts().reused;
  return true;
}

void give_back_loading(machine::Div2aMachine& m) noexcept {
  Kept& k = kept();
  if (k.lent_to != &m) return;
  k.lent_to = nullptr;
  const int p = k.geometry.p;
  // A bank written since its loading (a fault's bit flip, a store in the frame) holds another loading.
  for (int i = 0; i < p; ++i)
    for (int b = 0; b < kBankCount; ++b) {
      const vp::SramBank& bank = m.image_processor(i).voxel_processor.bank(b);
      if (!bank.storage() || bank.altered() ||
          bank.writes() != k.banks[static_cast<std::size_t>(i)][static_cast<std::size_t>(b)].writes) {
        k = Kept{};
        return;
      }
    }
  for (int i = 0; i < p; ++i)
    for (int b = 0; b < kBankCount; ++b)
      k.banks[static_cast<std::size_t>(i)][static_cast<std::size_t>(b)].bytes =
          m.image_processor(i).voxel_processor.bank(b).take_storage();
  k.valid = true;
  if (k.made_by_lent) ++counts().kept;
}

namespace {
// What decides a point's banks: the volume's keys, p and ilv.
std::string point_signature(const scenario::Scenario& sc) {
  const scenario::VolumeSpec& v = sc.volume;
  std::string signature = v.kind + '\n' + std::to_string(v.clen) + '\n' + v.file + '\n' + v.labels + '\n' +
                          std::to_string(v.remap_labels) + '\n' + std::to_string(v.seed) + '\n' + v.classify + '\n';
  for (int e : v.bands) signature += std::to_string(e) + ',';
  signature += '\n' + std::to_string(sc.machine.vp.memory.p) + '\n' + std::to_string(sc.machine.vp.memory.ilv);
  return signature;
}
}  // namespace

bool loading_can_be_prepared(const std::string& file, const std::vector<std::vector<std::string>>& points,
                             const std::vector<std::size_t>& indices) {
  return loading_can_be_prepared([&file](const std::vector<std::string>& sets) { return scenario::load(file, sets); }, points,
                                 indices);
}

bool loading_can_be_prepared(const PointLoader& load, const std::vector<std::vector<std::string>>& points,
                             const std::vector<std::size_t>& indices) {
  std::string last;
  try {
    for (const std::size_t i : indices) {
      const scenario::Scenario sc = load(points[i]);
      const std::string signature = point_signature(sc);
      if (signature != last) (void)prepare(sc);  // where prepare_loading_for_point would prepare
      last = signature;
    }
  } catch (const std::exception&) {
    return false;
  }
  return true;
}

void prepare_loading_for_point(const std::string& file, const std::vector<std::string>& sets) {
  prepare_loading_for_point([&file](const std::vector<std::string>& s) { return scenario::load(file, s); }, sets);
}

void prepare_loading_for_point(const PointLoader& load, const std::vector<std::string>& sets) {
  try {
    const scenario::Scenario sc = load(sets);
    const std::string signature = point_signature(sc);
    if (signature == last_prepared_point) return;
    last_prepared_point = signature;
    const Prepared pr = prepare(sc);
    if (!reusable(pr) || same_banks(kept(), pr)) return;
    fresh_simcontext();
    machine::Div2aMachine m("div2a", pr.machine, pr.volume);
    kept() = Kept{};  // before this loading is made, as a run's
    m.load();
    lend_fresh(pr, m);
    give_back_loading(m);
  } catch (const std::exception&) {  // the point's run says what is wrong with it
  }
}

LoadCacheCounts load_cache_counts() { return counts(); }

std::vector<const std::uint8_t*> kept_loading_storage() {
  std::vector<const std::uint8_t*> v;
  for (const auto& processor : kept().banks)
    for (const KeptBank& b : processor) v.push_back(b.bytes.data());
  return v;
}

void clear_load_cache() {
  kept() = Kept{};
  generated() = Generated{};
  kept_samples().clear();
  counts() = LoadCacheCounts{};
  last_prepared_point.clear();
}

}  // namespace div2a::simulation
