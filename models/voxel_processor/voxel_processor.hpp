// The voxel processor (paper figure 3.1): the three chips, R3, the eight SRAM banks and the
// processor interface (ports P0 and P1 as TLM-2.0 target sockets), wired together.
//
// Speed: the pipeline advances in its own cycle loop (step()), lazily up to the time of each port
// access, instead of a SystemC process per cycle; the chips talk through their ports (ports.hpp),
// plain values bound at elaboration, and each access passes its stages in the cycle it enters
// stage 1 (step() says why that is exact). The results and cycles are those of the clocked
// hardware; only wall time differs.
#pragma once

#include <array>
#include <cmath>
#include <cstdint>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include <systemc>
#include <tlm>

#include "common/config.hpp"
#include "common/formats.hpp"
#include "common/volume.hpp"
#include "output/trace_events.hpp"
#include "output/vcd_writer.hpp"
#include "timing/memory_path.hpp"
#include "voxel_processor/address_generator/address_generator.hpp"
#include "voxel_processor/evaluation.hpp"
#include "voxel_processor/processor_interface/processor_interface.hpp"
#include "voxel_processor/r3_register/r3_register.hpp"
#include "voxel_processor/segment_interpolator/segment_interpolator.hpp"
#include "voxel_processor/sram_bank/sram_bank.hpp"
#include "voxel_processor/voxel_interpolator/voxel_interpolator.hpp"
#include "voxel_processor/voxel_processor_params.hpp"

namespace div2a::vp {

// What the voxel processor did since reset_statistics() (docs/statistics.md). Every clock cycle
// is counted once, under what stage 1 did in it.
struct VoxelProcessorStats {
  std::uint64_t issuing = 0;                 // stage 1 held an access
  std::uint64_t within_instruction = 0;      // an instruction in progress made no access (stop signal, search's end)
  std::uint64_t structural_hazard = 0;       // an instruction waited in the FIFO for the scheduler
  std::uint64_t result_fifo_full = 0;        // every stage held: the result FIFO was full
  std::uint64_t instruction_fifo_empty = 0;  // nothing to issue
  std::vector<std::uint64_t> instruction_fifo_fill, result_fifo_fill;  // cycles at each fill level
  std::array<std::uint64_t, kOpcodeCount> instructions{};              // issued, by opcode
  std::uint64_t records = 0;                                           // written into the result FIFO
  std::uint64_t cycles() const {
    return issuing + within_instruction + structural_hazard + result_fifo_full + instruction_fifo_empty;
  }
};

// The histogram's bin of a fill level. A level past it (a FIFO holding more than its depth) is a
// defect of the model: said in one line, never written past the vector's end. Per cycle: the
// message is built out of line.
[[noreturn]] void fill_level_past_depth(const char* fifo, std::size_t level, std::size_t depth);
inline std::uint64_t& fill_bin(std::vector<std::uint64_t>& histogram, std::size_t level, const char* fifo) {
  if (level >= histogram.size()) fill_level_past_depth(fifo, level, histogram.size() - 1);
  return histogram[level];
}

// One instruction's way through stage 1, for timing tests and traces.
struct IssueEvent {
  std::uint64_t cycle = 0;  // voxel processor cycle in which its first access was in stage 1
  Opcode op = Opcode::Reset;
};

struct LockstepMismatch {
  std::uint64_t cycle = 0;
  std::string what;
};

class LooselyTimedPipeline;  // loosely_timed/: evaluation level 3

class VoxelProcessor : public sc_core::sc_module {
  friend class LooselyTimedPipeline;  // its transaction trace: trace_issue, trace_record
  ProcessorInterface interface_;      // made first: the ports are the module's first children

 public:
  // Ports P0 and P1 (processor_interface/): the ray tracing processor's initiator sockets bind here.
  tlm_utils::simple_target_socket<ProcessorInterface>& tSocketP0;
  tlm_utils::simple_target_socket<ProcessorInterface>& tSocketP1;

  VoxelProcessor(sc_core::sc_module_name name, const VoxelProcessorParams& params);
  ~VoxelProcessor() override;

  // ---- Direct interface (what a port write of the OPCODE register does) ----
  // (Inline for the cycle-exact levels, whose ports and DSP polls ask at every access.)
  bool instruction_fifo_full() const { return lt_ ? lt_instruction_fifo_full() : ag_.fifo_full(); }
  int instruction_count() const { return lt_ ? lt_instruction_count() : ag_.fifo_count(); }
  // Copies the operands into the three chips' FIFO copies; false when the FIFO is full.
  // FifoClock is executed at once (no pipeline cycle).
  bool push(const Instruction& in);
  int result_count() const { return lt_ ? lt_result_count() : vi_.result_count(); }
  // The head of the result FIFOs (both halves); a zero record when empty.
  ResultRecord result_head() const {
    ResultRecord r;
    if (lt_) return lt_result_head();
    if (vi_.result_count() == 0) return r;
    const ViRecord& v = vi_.result_head();
    const SiRecord& s = si_.result_head();
    r.value = v.value;
    r.normal = v.normal;
    r.length = v.length;
    r.count = v.count;
    r.flags = v.flags;
    r.segment = s.segment;
    r.lut = s.lut;
    return r;
  }
  bool flush() {  // false when empty
    if (lt_) return lt_flush();
    if (vi_.result_count() == 0) return false;
    vi_.flush_result();
    si_.flush_result();
    return true;
  }

  // Makes the current cycle correspond to the current simulated time (after work done through
  // the direct interface, such as loading, before the ports are used).
  void align_clock_to_now();

  // Loading: a store-both instruction for every voxel of the volume, back to back (the DSP
  // showing its voxel processor the whole volume, 3.8). Each takes one cycle and only stages 2-4
  // act on a store (map, select, write), so on an idle pipeline the model does exactly that work
  // per store and advances the clock by one cycle each; the result is the same as running the
  // stores through the stages (tested). Returns the cycles taken; the pipeline must be idle.
  std::uint64_t store_volume(const Volume& volume);
  // One row of that loading as the central bus's broadcast delivers it (2.3): the `clen` store
  // instructions of voxels (0..clen-1, y, z), each 32-bit word the value in bits 11:0 and the
  // segment number in bits 19:12 (machine/central_processor). Rows come in store_volume's order
  // (x fastest, then y, then z); the same stages act, so the banks and cycles are store_volume's.
  std::uint64_t store_row(int y, int z, const std::uint32_t* words, int clen);
  // Reusing an earlier loading of the same banks (simulation/load_cache.hpp): while on, store_row
  // does everything but write the banks (cycles, controllers, statistics as before), and the
  // banks are then set to the earlier loading's words and counts. Only the bulk path can skip
  // its writes: a row that would go through the stages (work in flight, a waveform, the
  // per-cycle evaluation) is refused.
  void set_stores_skip_banks(bool on) { stores_skip_banks_ = on; }
  // Both loosely timed: this processor reads the volume `with` received (LooselyTimedPipeline::share_memory).
  void share_loosely_timed_memory(VoxelProcessor& with);

  // ---- The cycle loop ----
  void step();
  void run(std::uint64_t cycles) {
    for (std::uint64_t i = 0; i < cycles; ++i) step();
  }
  // True when nothing is waiting or in flight (results may still be in the result FIFOs).
  bool idle() const {
    if (lt_) return lt_idle();
    return ag_.fifo_count() == 0 && !ag_.controller().state().busy && (!ever_issued_ || t_ >= last_access_t_ + kStageFifoWrite);
  }
  // The last cycle held every stage (the result FIFO took no record): the hold wire to the AG.
  bool held() const { return lt_ ? lt_held() : ag_.holdIn.read(); }
  // Runs the clock up to simulated time `now` (a port access at that time sees the pipeline there).
  void catch_up(const sc_core::sc_time& now);
  // A port access at `now` (the processor interface): catch_up(now), and refused (std::logic_error
  // naming the cycles) when `now` is behind the cycle the timed accesses themselves ran the
  // pipeline to (the ports, the DSP's poll lookahead): that access would see the pipeline as it is
  // later. A pipeline advanced since by the direct interface (step, run, push outside simulated
  // time, as the direct-interface tests do) counts those cycles as taking no simulated time: the
  // access sees the pipeline as they left it, which is what they mean (docs/scheduler.md).
  void catch_up_access(const sc_core::sc_time& now);
  void end_access() { timed_cycle_ = cycle_; }  // the cycle the last port access left
  std::uint64_t cycle() const { return cycle_; }
  // Cycles the whole pipeline held for a full result FIFO, since the last reset_statistics().
  std::uint64_t hold_cycles() const { return stats_.result_fifo_full; }
  const VoxelProcessorStats& statistics() const { return stats_; }
  void reset_statistics();
  // Runs the clock up to simulated time `now` (the end of a frame), so that the statistics cover
  // it. A pipeline already past `now` cannot be run back: it keeps its cycles, and the call
  // returns how many it is past (0 when it was not). That happens only in a frame a check stopped
  // (the DSP's poll lookahead or an OPCODE write's wait ran it ahead of the stop); the machine
  // refuses it for a complete frame (docs/scheduler.md, "Evaluation levels").
  std::uint64_t finish_at(const sc_core::sc_time& now) {
    const std::uint64_t c = cycle_at(now);
    if (cycle_ > c) return cycle_ - c;
    catch_up(now);
    return 0;
  }

  // ---- For a polling initiator (the DSP): reading an empty result FIFO changes nothing, so
  // its polls need not each run the pipeline. run_until_result() advances the clock (beyond the
  // current time if need be) until a record is in the result FIFO, at most max_cycles, and
  // returns whether one is; cycle_at() is the cycle a port access at time t sees.
  bool run_until_result(std::uint64_t max_cycles);
  std::uint64_t cycle_at(const sc_core::sc_time& t) const {
    const std::int64_t c =
        cycle_origin_ + static_cast<std::int64_t>(std::floor(t.to_seconds() * 1e9 / params_.clock_period_ns + 1e-9));
    return c < 0 ? 0 : static_cast<std::uint64_t>(c);
  }

  // ---- Observation, checking, faults ----
  void set_issue_log(std::vector<IssueEvent>* log);
  // The fault injections, the lockstep check, the peeks and the waveform need the stages: the
  // loosely-timed evaluation refuses them (std::logic_error naming it).
  void set_lockstep_check(bool on);
  // Idle stretches between port accesses are skipped in one step (on by default; the results and
  // cycles are the same, which a test checks with it off).
  // (The per-cycle evaluation never skips: it evaluates every stage of every cycle.)
  void set_idle_skip(bool on) { idle_skip_ = on && !per_cycle_; }
  Evaluation evaluation() const { return params_.evaluation; }
  const std::optional<LockstepMismatch>& lockstep_mismatch() const { return mismatch_; }
  // Flips bit `bit` of the controller state of chip 0 (AG), 1 (VI) or 2 (SI) before cycle `at`.
  void inject_controller_upset(int chip, std::uint64_t at, int bit);
  // A lockstep mismatch stops the simulation (sc_stop), so that a corrupted pipeline cannot hang
  // or lie; the mismatch stays readable.
  void set_stop_on_mismatch(bool on) { stop_on_mismatch_ = on; }
  // Flips one bit (0..11 value, 12..19 segment) of the word that stores `voxel` here; returns
  // false when this processor does not store it. bank/address tell which word. Inject it with
  // the pipeline idle (as the machine does, after loading). The fast evaluation has already taken
  // the accesses now in stages 1-3 through stage 4: a flip is exact unless one of them reads the
  // banks or stores into the same word, and then it is refused (std::logic_error naming it;
  // sram_bit_flip_refusal() says so beforehand). The per-cycle evaluation makes every flip.
  bool inject_sram_bit_flip(const Voxel3& voxel, int bit, int& bank, std::uint32_t& address);
  std::string sram_bit_flip_refusal(const Voxel3& voxel) const;
  // From cycle `at` on the result FIFO accepts no record (its write enable stuck): the pipeline holds.
  void inject_stuck_result_fifo(std::uint64_t at);
  bool result_fifo_stuck() const { return cycle_ >= stuck_fifo_at_; }
  SramBank& bank(int b) { return *banks_[static_cast<std::size_t>(b)]; }
  const SramBank& bank(int b) const { return *banks_[static_cast<std::size_t>(b)]; }
  const Geometry& geometry() const { return geometry_; }
  const VoxelProcessorParams& params() const { return params_; }
  // Peeks at state a stage owns, as the clocked hardware holds it now. The fast evaluation has
  // already taken the accesses in flight through their stages, so it refuses (std::logic_error
  // naming the instruction) a peek that one of them would change: the threshold register (stage
  // 13) with a load threshold or reset in stages 1-12, a lookup-table entry (stage 7) with a LUT
  // write in stages 1-6, a bank word (stage 4) with a store in stages 1-3. peek_refusal() gives
  // the reason beforehand ("" when the peek is exact). The per-cycle evaluation never refuses.
  VoxelValue threshold() const;
  LutEntry lut_entry(int index) const;
  BankWord bank_word(int bank, std::uint32_t address) const;
  enum class Peek { Threshold, Lut, Bank };
  std::string peek_refusal(Peek what) const;

  // Transaction trace: each instruction from its first access in stage 1 to the write of its
  // closing record into the result FIFO (instructions without a record: to stage 38), on track
  // `processor` of the recorder. nullptr turns it off (one test per issue and record).
  void set_event_trace(TraceRecorder* recorder) { events_ = recorder; }

  // Waveforms: from now on, cycles first..last (inclusive) go to a VCD file: each stage's control
  // vector and what the stage computed, R3, the banks' data lines, the FIFOs (docs/traces.md).
  // Enable it before the window with nothing in flight (the machine and the CLI do it at the
  // frame's start): an access already past stage 1 when tracing starts shows, for at most 37
  // cycles, its vectors as they end (the AG's after stage 3, the VI's after stage 13) and no R3
  // command or datapath values, because each access's stages are evaluated when it enters stage 1
  // (docs/scheduler.md). The file is finished by finish_tracing() or the destructor, or when the
  // window has passed; then a GTKWave save file goes beside it (the VCD's name with .gtkw).
  // Tracing off costs one test per cycle (none in a -DDIV2A_NO_TRACING build, where
  // enable_tracing throws std::logic_error).
  // time_origin: what the waveform's time 0 is, written into its header (docs/traces.md); a
  // machine's waveforms are on its frames' axis (kFrameTimeOrigin).
  static constexpr const char* kFrameTimeOrigin = "the first frame's start; the volume's loading is before it, not on this axis";
  void enable_tracing(const std::string& vcd_path, std::uint64_t first_cycle = 0, std::uint64_t last_cycle = ~0ull,
                      const std::string& time_origin = "the voxel processor's first cycle");
  // At most the bytes that waveform takes over `cycles` cycles (each variable changing every
  // cycle), from the variables enable_tracing declares: what a run checks before it simulates.
  static std::uint64_t waveform_bytes_bound(int address_bits, std::uint64_t cycles);
  // Closes the file; returns the bytes written.
  std::uint64_t finish_tracing();

  struct ChipPins {
    std::string chip;
    std::vector<std::pair<std::string, int>> groups;
    int signal_pins = 0;
  };
  std::vector<ChipPins> pin_report() const;
  // Every wire: the output that drives it (chip.port), the input it reaches, and the input's
  // pins (a bank takes an eighth of the AG's address lines; the VI and SI the decisions).
  struct Connection {
    std::string from, to;
    int pins = 0;
  };
  std::vector<Connection> netlist() const;

 private:
  void skip_idle_cycles(std::uint64_t n);
  void refuse_loosely_timed(const char* what) const;
  ResultRecord lt_result_head() const;  // the loosely-timed pipeline's (its class is not known here)
  bool lt_instruction_fifo_full() const;
  int lt_instruction_count() const;
  int lt_result_count() const;
  bool lt_held() const;
  bool lt_flush();
  bool lt_idle() const;
  void count_cycle(const IssueDecision& da, bool in_instruction, bool waiting);  // the statistics of a pipeline cycle
  void per_cycle_pipeline();                                                     // per_cycle.cpp: one pipeline cycle, every stage
  void trace_stage(int stage, std::uint64_t issue);  // per_cycle.cpp: what the stage computed, for the waveform
  // The clocked pipeline has not yet evaluated stage `stage` of the access that entered stage 1
  // in pipeline cycle `issue` (it does so in pipeline cycle issue + stage - 1; the fast
  // evaluation already has).
  bool before_stage(std::uint64_t issue, int stage) const {
    return issue < t_ && t_ - issue <= static_cast<std::uint64_t>(stage - 1);
  }
  void check_lockstep(const IssueDecision& a, const IssueDecision& v, const IssueDecision& s);
  struct TraceState;
  static void declare_waveform(TraceState& t, int address_bits);  // tracing.cpp: the VCD's variables
  static void lay_out_waveform(TraceState& t);                    // tracing.cpp: the GTKWave layout of enable_tracing's signals
  void snapshot_in_flight(TraceState& t) const;                   // tracing.cpp: the accesses in flight when tracing starts
  void trace_cycle(bool hold, bool sync_stop, bool vi_stop, const Carries& carries);
  void trace_capture(std::uint64_t t);  // what the stages computed for the access of cycle t
  std::string tracing_failure_;         // what close_tracing could not write, said by finish_tracing
  void close_tracing();                 // the VCD, and the GTKWave layout beside it
  std::uint64_t trace_period_ps() const { return static_cast<std::uint64_t>(params_.clock_period_ns * 1000.0 + 0.5); }
  std::uint64_t trace_ps(std::uint64_t cycle) const {  // simulated time of a cycle (time 0: cycle_origin_)
    return (cycle - static_cast<std::uint64_t>(cycle_origin_)) * trace_period_ps();
  }

  VoxelProcessorParams params_;
  Geometry geometry_;
  AddressGenerator ag_;
  VoxelInterpolator vi_;
  SegmentInterpolator si_;
  R3Register r3_;
  std::vector<std::unique_ptr<SramBank>> banks_;
  std::array<SramBank*, kBankCount> bank_{};     // the same banks, one indirection less per access
  std::array<BankWord, kBankCount> bank_bus_{};  // the banks' data lines, one lane per bank

  std::uint64_t cycle_ = 0;          // voxel processor clock cycles
  std::int64_t cycle_origin_ = 0;    // cycle_ at simulated time 0 (align_clock_to_now)
  std::uint64_t t_ = 0;              // pipeline cycles (cycles without hold)
  std::uint64_t last_access_t_ = 0;  // last pipeline cycle with an access in stage 1
  bool ever_issued_ = false;
  // Only loading's stores have entered stage 1 since the pipeline was last idle: a further row of
  // stores may take the bulk path, since a store's stages past 4 do nothing (store_row).
  bool only_stores_in_flight_ = false;
  bool stores_skip_banks_ = false;  // set_stores_skip_banks
  // Every chip's slot ring is empty: a skip of a ring's worth or more cleared it and no cycle has
  // been stepped since (each writes its slot). Loading's rows then need not clear it again: 16
  // processors x 65,536 rows cleared 3 x 64 slots each, 12 % of the paper's loading.
  bool slots_clear_ = false;
  std::uint64_t timed_cycle_ = 0;  // catch_up_access: the cycle the timed accesses ran the pipeline to
  std::vector<IssueEvent>* issue_log_ = nullptr;
  bool lockstep_check_ = false;
  bool idle_skip_ = true;
  bool per_cycle_ = false;
  std::unique_ptr<LooselyTimedPipeline> lt_;  // the loosely-timed evaluation, instead of the stages
  std::array<bool, kSlotRing> traced_any_{};  // per-cycle waveform: a chip's stage 1 held this access
  std::optional<LockstepMismatch> mismatch_;
  struct Upset {
    int chip;
    std::uint64_t at;
    int bit;
  };
  std::optional<Upset> upset_;
  bool stop_on_mismatch_ = false;
  std::uint64_t stuck_fifo_at_ = ~0ull;

  VoxelProcessorStats stats_;
  TraceRecorder* events_ = nullptr;
  struct OpenInstruction {
    std::uint64_t issue_cycle;
    Opcode op;
  };
  std::array<OpenInstruction, 128> open_{};  // issued, closing record not yet written (a ring)
  std::size_t open_head_ = 0, open_count_ = 0;
  void trace_issue(Opcode op);
  void trace_record(std::uint8_t flags);
  double cycle_ns(std::uint64_t cycle) const {
    return (static_cast<double>(cycle) - static_cast<double>(cycle_origin_)) * params_.clock_period_ns;
  }

  std::unique_ptr<TraceState> trace_;
  std::uint64_t traced_bytes_ = 0;  // of a waveform closed when its window ended
};

}  // namespace div2a::vp
