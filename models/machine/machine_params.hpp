// Parameters of the whole machine (paper figure 2.2): image processors in a ring, the central
// bus, the DSP's time. Plain structs; docs/machine.md gives the defaults' sources.
#pragma once

#include <algorithm>
#include <array>
#include <cstdint>
#include <string>

#include "common/config.hpp"
#include "common/enum_names.hpp"
#include "machine/ray_tracing_processor/dsp_routines.hpp"
#include "rendering/ray_software.hpp"
#include "timing/memory_path.hpp"
#include "voxel_processor/voxel_processor_params.hpp"

namespace div2a::machine {

// The TMS320C40 (ray tracing processor): a 40 MHz part executes one instruction per 50 ns cycle.
// Cycles per task are estimates of its software (docs/machine.md).
// How the DSP learns that a record is in the result FIFO (docs/machine.md "Reading the results"):
// polling the result register, an interrupt from the voxel processor's result-valid line on one
// of the C40's IIOF pins, or that interrupt starting a DMA channel that copies the record into the
// DSP's memory.
enum class ResultReading { Polling, Interrupt, Dma };
// What the DSP's software costs (docs/machine.md "The DSP's time"): each routine's path counted on
// its C40 listing (ray_tracing_processor/dsp_routines.hpp), or the estimated table below.
enum class DspCostModelKind { Counted, Estimated };
// Where the DSP's code or data lives (docs/c40.md, "Where code, data and messages live"): on-chip
// RAM (no wait states), or the external memory of its local or its global bus (SPRS038).
enum class DspMemory { OnChip, Local, Global };
// Where the messages beyond on-chip RAM go.
enum class DspExternalMemory { Local, Global };
}  // namespace div2a::machine
template <>
struct div2a::EnumNames<div2a::machine::DspMemory> {
  static constexpr std::array<std::pair<machine::DspMemory, const char*>, 3> all{
      {{machine::DspMemory::OnChip, "on_chip"}, {machine::DspMemory::Local, "local"}, {machine::DspMemory::Global, "global"}}};
};
template <>
struct div2a::EnumNames<div2a::machine::DspExternalMemory> {
  static constexpr std::array<std::pair<machine::DspExternalMemory, const char*>, 2> all{
      {{machine::DspExternalMemory::Local, "local"}, {machine::DspExternalMemory::Global, "global"}}};
};
template <>
struct div2a::EnumNames<div2a::machine::DspCostModelKind> {
  static constexpr std::array<std::pair<machine::DspCostModelKind, const char*>, 2> all{
      {{machine::DspCostModelKind::Counted, "counted"}, {machine::DspCostModelKind::Estimated, "estimated"}}};
};
template <>
struct div2a::EnumNames<div2a::machine::ResultReading> {
  static constexpr std::array<std::pair<machine::ResultReading, const char*>, 3> all{
      {{machine::ResultReading::Polling, "polling"},
       {machine::ResultReading::Interrupt, "interrupt"},
       {machine::ResultReading::Dma, "dma"}}};
};
namespace div2a::machine {
// The TMS320C40's speed grades (data sheets SPRS038 and SGUS017H, features): the instruction
// cycle, and a communication port's rate. The data sheets give each grade's whole I/O rate (256,
// 320, 384 Mbyte/s) and an external bus's (4 bytes a cycle: 80, 100, 120 Mbyte/s); what the two
// buses leave, over six ports, is 16, 20 and 24 Mbyte/s a port.
struct DspGradeFacts {
  const char* name;
  double cycle_ns, port_bytes_per_second;
};
inline constexpr std::array<DspGradeFacts, 3> kDspGrades{{{"40", 50.0, 16e6}, {"50", 40.0, 20e6}, {"60", 33.0, 24e6}}};
struct DspCostModel {
  // dsp.grade: 0 none (cycle_ns and link.bytes_per_second as given), else 1 + index in kDspGrades.
  int grade = 0;
  double cycle_ns = 50.0;
  // A DSP `speed_factor` times faster than one of cycle_ns: every task's time is divided by it
  // (the table below stays the software's cycles). effective_cycle_ns() is the one place.
  double speed_factor = 1.0;
  // Segments (each of a different ray) whose instruction is issued and whose records are not
  // all read yet: 1 is the paper's serial software; more overlap the DSP with its voxel processor.
  int rays_in_flight = 1;
  ResultReading result_reading = ResultReading::Polling;
  DspCostModelKind cost_model = DspCostModelKind::Counted;
  int interrupt_cycles = 20;  // interrupt, estimated: the response, context save and restore (estimate)
  // interrupt, counted: the response before the handler's first instruction (estimate; the
  // handler, IDLE and the branch back are interrupt.asm's, counted).
  int interrupt_latency_cycles = 8;
  int dma_record_cycles = 4;  // dma: the CPU takes a record the DMA copied into its memory (estimate)
  // The estimated table (cost_model estimated):
  int ray_setup_cycles = 150;  // view transform, box clipping, fixed-point conversion
  int shade_cycles = 90;       // one trace1 record: normal, Phong terms, surface probability
  int composite_cycles = 20;   // one front-to-back step
  int message_cycles = 60;     // build or unpack a ray message
  int port_access_cycles = 1;  // one access to the voxel processor's registers
  // Counted: one access to P0/P1 takes its interface's bus time, whatever the DSP's speed (at
  // least one DSP cycle: an access is one instruction).
  double port_access_ns = 50.0;
  // How far a DSP's software runs ahead of the rest of the machine before it synchronises
  // (TLM-2.0's quantum keeper, IEEE 1666-2011 16.2): a wall-time knob, not the hardware's.
  double quantum_ns = 1000;
  // Counted: where code, data and the messages beyond on-chip RAM live, and the wait states of
  // the board's local and global memory (estimates: docs/c40.md, "Where code, data and messages
  // live"). Each path is charged its fetches and data accesses times its memory's wait states.
  DspMemory code_memory = DspMemory::OnChip;
  DspMemory data_memory = DspMemory::OnChip;
  DspExternalMemory inbox_memory = DspExternalMemory::Local;
  int local_wait_states = 1;
  int global_wait_states = 2;
  // Ray messages on-chip: -1 derives them from what on-chip RAM holds (inbox_on_chip_messages());
  // a test may set fewer (not a scenario key: the figure is derived).
  int inbox_on_chip_limit = -1;
  double effective_cycle_ns() const { return cycle_ns / speed_factor; }
  int wait_states(DspMemory m) const {
    return m == DspMemory::OnChip ? 0 : m == DspMemory::Local ? local_wait_states : global_wait_states;
  }
  int inbox_wait_states() const { return inbox_memory == DspExternalMemory::Local ? local_wait_states : global_wait_states; }
  // The code loaded: every listing's but dma.asm's unless it is the reading in use (docs/c40.md).
  int code_words() const { return kDspCodeWords - (result_reading == ResultReading::Dma ? 0 : kDspDmaCodeWords); }
  // On-chip words the placement takes: the code if on-chip, the data (tables, the segments'
  // slots, the stack) if on-chip (dsp_routines.hpp's figures; above 2K words it does not fit).
  int on_chip_words_used() const {
    const int data = kDspDataWords + (result_reading == ResultReading::Dma ? kDspDmaDataWords : 0) +
                     rays_in_flight * kRayMessageSlotWords + kDspStackWords;
    return (code_memory == DspMemory::OnChip ? code_words() : 0) + (data_memory == DspMemory::OnChip ? data : 0);
  }
  // Ray messages that fit in what on-chip RAM has left, 13 words each (at least 0).
  int inbox_on_chip_messages() const {
    const int derived = std::max(0, kOnChipWords - on_chip_words_used()) / kInboxMessageWords;
    return inbox_on_chip_limit >= 0 ? std::min(derived, inbox_on_chip_limit) : derived;
  }
};
constexpr int kMaxRaysInFlight = 64;

// The ring's links are the TMS320C40's communication ports (TMS320C40 data sheet SPRS038; TMS320C4x
// User's Guide, chapter 12): six ports per DSP, 8 data lines sending each 32-bit word byte by byte,
// 20 Mbyte/s, the direction of a port owned by a token passed between its two ends, an 8-word
// output FIFO at the sender and an 8-word input FIFO at the receiver (16 words between two DSPs).
// docs/machine.md gives the choices made here.
constexpr int kPortFifoWords = 16;
struct LinkParams {
  double bytes_per_second = 20e6;  // per port
  double latency_ns = 100.0;
  int buffer_messages = 16;  // ray messages the receiving I/O processor's memory holds per direction
  // 2: two ports per neighbour, each used one way, so that both directions carry at once (the
  // paper's "message transfer in two directions simultaneously", 2.3); 1: one port per
  // neighbour, its token handed over on every change of direction.
  int ports_per_neighbour = 2;
  double token_transfer_ns = 100.0;  // one port: the CREQ/CACK hand-over of the token (an estimate)
};

// The I/O processor (paper 2.3: "Communication is handled by the I/O processor", "network
// hardware supports message routing"): what it is, the paper does not say (docs/machine.md "The
// I/O processor"). free: it takes no time (the model's first reading, kept for comparison);
// router: dedicated routing hardware with its own clock; c40: a second C40 running routing code,
// charged from a cycle table. With router or c40 it is one engine per image processor, which
// spends a routing decision and the words it moves on each message, and the DSP's hand-over
// through the dual-ported memory between them takes that memory's access time per word.
enum class IoKind { Free, Router, C40 };
}  // namespace div2a::machine
template <>
struct div2a::EnumNames<div2a::machine::IoKind> {
  static constexpr std::array<std::pair<machine::IoKind, const char*>, 3> all{
      {{machine::IoKind::Free, "free"}, {machine::IoKind::Router, "router"}, {machine::IoKind::C40, "c40"}}};
};
namespace div2a::machine {
struct IoEngineCosts {
  double cycle_ns;   // the engine's clock (router) or instruction cycle (c40)
  int route_cycles;  // one routing decision: read the flag word, pick the port or the DSP
  int word_cycles;   // one 32-bit word moved between a port's FIFO, the memory and the DSP's memory
};
struct IoParams {
  IoKind kind = IoKind::Free;
  IoEngineCosts router{25.0, 4, 1};
  IoEngineCosts c40{50.0, 40, 1};
  // One word of a message through the memory the DSP and the I/O processor share (the DSP writes
  // what it sends, reads what it receives); at least one DSP cycle.
  double dsp_access_ns = 50.0;
  const IoEngineCosts& engine() const { return kind == IoKind::C40 ? c40 : router; }
};

// The central bus: shared by all image processors; who goes next when several wait.
enum class Arbitration { FirstComeFirstServed, RoundRobin, FixedPriority /* lower number first */ };
}  // namespace div2a::machine
template <>
struct div2a::EnumNames<div2a::machine::Arbitration> {
  static constexpr std::array<std::pair<machine::Arbitration, const char*>, 3> all{
      {{machine::Arbitration::FirstComeFirstServed, "fcfs"},
       {machine::Arbitration::RoundRobin, "round-robin"},
       {machine::Arbitration::FixedPriority, "fixed-priority"}}};
};
namespace div2a::machine {
struct BusParams {
  int width_bytes = 4;
  double clock_mhz = 25.0;
  Arbitration arbitration = Arbitration::FirstComeFirstServed;
};

// Faults to inject (docs/faults.md): each is off unless its `on` is set. The model must catch
// every one with a diagnosis instead of hanging or lying.
struct FaultParams {
  struct SramBitFlip {  // after loading: one bit of the word that holds `voxel` at `processor`
    bool on = false;
    int processor = 0;
    std::array<int, 3> voxel{};
    int bit = 11;  // 0..11 the value, 12..19 the segment number
  } sram_bit_flip;
  struct ControllerUpset {  // one controller copy's state bit flips at a cycle of the frame
    bool on = false;
    int processor = 0, chip = 1 /* 0 AG, 1 VI, 2 SI */, bit = 0;
    std::uint64_t cycle = 1000;
  } controller_upset;
  struct Message {  // the n-th ray message (from 1) on link `link` in `direction` (0 up, 1 down)
    bool on = false;
    int link = 0, direction = 0;
    std::uint64_t message = 1;
  } drop_message, duplicate_message;
  struct StuckLink {  // from `at_ns` on, the link direction carries nothing more
    bool on = false;
    int link = 0, direction = 0;
    double at_ns = 0;
  } stuck_link;
  struct Misroute {  // processor `processor`'s I/O processor sends every message the other way round
    bool on = false;
    int processor = 0;
  } misroute;
  struct StuckFifo {  // from `at_ns` on, the voxel processor's result FIFO accepts no record
    bool on = false;
    int processor = 0;
    double at_ns = 0;
  } stuck_result_fifo;
};

// A fault's switch by its scenario name ("misroute"), or nullptr for a name that is none.
template <class Faults>  // FaultParams or const FaultParams
auto fault_switch(Faults& f, const std::string& name) -> decltype(&f.misroute.on) {
  return name == "sram_bit_flip"       ? &f.sram_bit_flip.on
         : name == "controller_upset"  ? &f.controller_upset.on
         : name == "drop_message"      ? &f.drop_message.on
         : name == "duplicate_message" ? &f.duplicate_message.on
         : name == "stuck_link"        ? &f.stuck_link.on
         : name == "misroute"          ? &f.misroute.on
         : name == "stuck_result_fifo" ? &f.stuck_result_fifo.on
                                       : nullptr;
}
inline bool fault_on(const FaultParams& f, const std::string& name) {
  const bool* on = fault_switch(f, name);
  return on && *on;
}
// The faults by their keys under `faults` (docs/faults.md), each one fault_switch knows.
inline constexpr std::array<const char*, 7> kFaultNames = {
    "sram_bit_flip", "controller_upset", "drop_message", "duplicate_message", "stuck_link", "misroute", "stuck_result_fifo"};
inline bool any_fault_on(const FaultParams& f) {
  for (const char* name : kFaultNames)
    if (fault_on(f, name)) return true;
  return false;
}

// Checks that run with the frame (docs/faults.md).
constexpr double kMinWatchdogUs = 0.001;  // a shorter period than 1 ns (1000 ticks of SystemC's 1 ps) is refused
struct CheckParams {
  bool lockstep = true;        // the three controller copies compared every cycle
  double watchdog_us = 10000;  // no progress for this long (simulated) while rays are out: stop and diagnose (0: off)
  bool memory = false;         // check every bank word against the golden addressing after the frame
  bool protocol = false;       // every socket binding through a base-protocol checker (protocol_checker/)
};

struct MachineParams {
  // Every voxel processor's: clen, p, ilv, the clock, SRAM, R3, corner, FIFOs and evaluation level
  // (each image processor's copy sets its own `processor`).
  vp::VoxelProcessorParams vp;
  render::RenderParams render;
  DspCostModel dsp;
  LinkParams link;
  IoParams io;
  BusParams bus;
  FaultParams faults;
  CheckParams checks;
};

}  // namespace div2a::machine
