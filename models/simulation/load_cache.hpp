// Loading done once per process: the voxel memories a loading wrote, kept in the process for the
// next run whose banks would be the same (the same volume, p, ilv and subcube size), which then
// replays the broadcast without writing the banks and takes the kept words and counts instead.
// docs/simulation.md ("Loading done once") gives the choice and its reasons; the scenario key
// machine.reuse_loading turns it off.
#pragma once

#include <cstdint>
#include <functional>
#include <memory>
#include <string>
#include <vector>

#include "machine/div2a_machine.hpp"
#include "simulation/simulation.hpp"
#include "volume/volume_files.hpp"

namespace div2a::simulation {

// Whether this process keeps what a run loads and reads (the voxel memories, a generated volume,
// NIfTI samples) for its later runs. Off by default: a process that runs once (`div2a run`,
// bench_frame) would only pay for what it keeps: the banks are moved into the cache, not copied,
// but the generated volume is one copy more (50 MB at the paper's size: one Python run peaks at
// 225 MB against the command's 170 MB). The front ends that run many frames in one process turn
// it on: the Python module, and div2a sweep's parent (whose children inherit what it kept).
// machine.reuse_loading false turns it off for a scenario either way.
void keep_loadings(bool on);
bool keeping_loadings();

// Loads m, whose machine prepared `pr` describes: from the process's kept loading when it
// matches (exactly the same volume and geometry), else by the broadcast. Either way the banks'
// arrays are then m's own until give_back_loading(m) moves them into the cache (a kept loading
// is never a second copy of the machine's banks). Returns whether the kept loading was used.
bool load_voxel_memories(machine::Div2aMachine& m, const Prepared& pr);
// When m, loaded by load_voxel_memories, is done with its banks (just before it goes): their
// arrays become the kept loading, with the counts they had at the end of the loading, unless a
// bank was written since (a fault's bit flip, a store in the frame). Nothing for another machine.
// m's banks then have no words.
void give_back_loading(machine::Div2aMachine& m) noexcept;
// give_back_loading on every way out of a run: declared after the machine, so gone before it.
class LoadingGiveBack {
 public:
  explicit LoadingGiveBack(machine::Div2aMachine& m) : m_(m) {}
  ~LoadingGiveBack() { give_back_loading(m_); }
  LoadingGiveBack(const LoadingGiveBack&) = delete;
  LoadingGiveBack& operator=(const LoadingGiveBack&) = delete;

 private:
  machine::Div2aMachine& m_;
};

// A generated volume (generate_volume) made once: the last one is kept with what made it (kind,
// seed, clen: a generator is a function of them alone), and copied out for the next run that asks
// for the same, when `reuse` (machine.reuse_loading). A paper-sized phantom takes seconds to make.
// `stop`, when given, is answered within 10 ms while the volume is made (interruptibly.hpp).
Volume generated_volume(const scenario::VolumeSpec& spec, int clen, bool reuse, const std::function<bool()>& stop = nullptr);

// A volume this process keeps (the generated one, the kept loading's) equal to v, shared instead
// of copied: the kept loading and the golden renderer's thread hold one copy between them (at the
// paper's size each copy is 50 MB). Null when none is; never written by anyone.
std::shared_ptr<const Volume> kept_volume_equal_to(const Volume& v);

// A NIfTI file's samples read once (read_nifti): the last two files read are kept (a volume and
// its label map), each with the file's identity (device, inode, size, modification time to the
// nanosecond), and read again when the file is not the one kept, or when not `reuse`. A 181 x 217
// x 181 .nii.gz takes about 0.5 s to inflate and parse.
Samples nifti_samples(const std::string& path, bool reuse);

// div2a sweep's parent, before it forks point `sets` of `file`: the point's loading, kept here so
// that the point and the later ones with the same banks reuse it (copy-on-write in the children).
// Made only when the point's volume and memory parameters differ from the last it made; an error
// before its machine is built leaves the cache as it is, one after it leaves nothing kept (the
// point's own run reports it).
void prepare_loading_for_point(const std::string& file, const std::vector<std::string>& sets);
// Whether every point of `indices` loads and prepares, checked in the order and at the points where
// prepare_loading_for_point would prepare. A sweep loads in the parent only when they all do, and
// finds out before the first loading: a refusal thrown after a SystemC run in the process trips
// AddressSanitizer's false stack-buffer-overflow (google/sanitizers#189), and a point that fails
// is its own run's to report. A sweep with a failing point loads in each child, as without reuse.
bool loading_can_be_prepared(const std::string& file, const std::vector<std::vector<std::string>>& points,
                             const std::vector<std::size_t>& indices);

// The same with the scenario of a point from `load` (a sweep's frozen copy of its file).
using PointLoader = std::function<scenario::Scenario(const std::vector<std::string>& sets)>;
void prepare_loading_for_point(const PointLoader& load, const std::vector<std::string>& sets);
bool loading_can_be_prepared(const PointLoader& load, const std::vector<std::vector<std::string>>& points,
                             const std::vector<std::size_t>& indices);

// For the tests: how many loadings were kept and how many reused in this process; empties it.
struct LoadCacheCounts {
  unsigned long kept = 0, reused = 0, nifti_reused = 0;
};
LoadCacheCounts load_cache_counts();
void clear_load_cache();
// For the tests: the kept loading's arrays, processor by processor and bank by bank (null while a
// machine holds them; empty when nothing is kept).
std::vector<const std::uint8_t*> kept_loading_storage();

}  // namespace div2a::simulation
