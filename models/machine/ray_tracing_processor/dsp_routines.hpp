// The ray tracing processor's software as the DSP is charged for it: each routine of the C40
// listings in c40/ (docs/c40.md) with each of its data-dependent paths, and the cycles of each
// path counted by the instruction-set simulator (models/c40/) on those listings, code and data in
// on-chip RAM, the routine's RETS included and its port accesses left out (an access to the voxel
// processor's registers is charged at its interface's bus time, apart: PortAccess). The tests of
// testbench/c40/ run each listing on every path and require these figures, so the listings stay
// the one source: a changed listing fails them until this table says what it now counts.
#pragma once

#include <array>
#include <cstdint>

namespace div2a::machine {

enum class DspPath : int {
  RaySetupParallelHit,      // ray_setup.asm: a hit
  RaySetupParallelHit1,     // a hit parallel to one axis (that axis's side path instead of its slab)
  RaySetupParallelHit2,     // a hit parallel to two axes
  RaySetupPerspectiveHit,   // ray_setup_perspective.asm: a hit
  RaySetupPerspectiveHit1,  // a hit parallel to one axis (its side path skips that axis's reciprocal)
  RaySetupPerspectiveHit2,  // a hit parallel to two axes
  PollCallReturn,           // poll.asm: its CALL and RETS, once per record waited for
  Poll,                     // poll.asm: each read of RESULT_VALUE's branch (the read is a PortAccess)
  ReadRecordDropped,        // read_record.asm: a record of a terminated ray, only flushed
  ReadRecordEndOfSegment,   // read_record.asm: count, segment and flush
  ReadRecordPoint,          // read_record.asm: every field
  ShadeTransparent,         // shade.asm: opacity 0, returns at once
  ShadeUnlit,               // shade.asm: n.l <= 0, ambient only
  ShadeDiffuse,             // shade.asm: lit, no highlight
  ShadeSpecular,            // shade.asm: lit, with the specular term
  Composite,                // composite.asm: one front-to-back step
  MessageLeaves,            // message.asm: the ray leaves the volume (its final value follows)
  MessageToRing,            // message.asm: built for another processor
  MessageOwnSubcube,        // message.asm: built for this processor's own next subcube
  Unpack,                   // unpack.asm: a message from a communication port
  PortAccess,               // one access to the voxel processor's registers (P0/P1)
  Interrupt,                // the interrupt's response (estimates: dsp.interrupt_cycles, counted dsp.interrupt_latency_cycles)
  DmaRecord,                // estimated: the CPU takes a record the DMA copied (an estimate: dsp.dma_record_cycles)
  SharedMemory,             // a message's words written to or read from the memory shared with the I/O processor
  InboxExternalRead,        // a word of a message the software reads from a slot in external memory
  InboxExternalWrite,       // a word it writes there (its listing counts the word's access at the data's wait states)
  // dispatch.asm's `dispatch`: the loop's choice, once per step of frame_software's loop
  DispatchIdle,               // no flight and no message: the CPU idles until one comes
  DispatchWait,               // the head flight's record next (the inbox empty or rays_in_flight reached)
  DispatchWaitFullReady,      // a trace1 ready but STATUS says the FIFO is full (1 access)
  DispatchWaitFullTake,       // a message waiting but STATUS says the FIFO is full (1 access)
  DispatchIssueReady,         // ready_'s head issued (fewer outstanding than the FIFO holds)
  DispatchIssueReadyStatus,   // the same after STATUS said there is room (1 access)
  DispatchTakeMessage,        // the inbox's next message started
  DispatchTakeMessageStatus,  // the same after STATUS said there is room (1 access)
  // dispatch.asm's `record`: record_for_head's tree, once per record read
  RecordDropped,          // a terminated ray's point
  RecordPoint,            // a point: shade and composite next
  RecordEndForward,       // a trace1's end of segment: forward or finish next
  RecordEndFinal,         // a terminated ray's end of segment: its final value next
  RecordSearchEnd,        // a search ended without the threshold: forward or finish next
  RecordThresholdIssued,  // a search over the threshold: its trace1 issued from the point that exceeded it
  RecordThresholdQueued,  // the same, queued in ready_ (the FIFO may be full)
  IssueInstruction,       // issue.asm: SEARCH or TRACE1 (7 port writes, charged apart)
  IssueLoadThreshold,     // issue.asm: LOAD THRESHOLD, once a frame (8 port writes)
  FinalValue,             // final.asm: the final value's five words to the bus (the bus's time apart)
  InterruptWait,          // interrupt.asm: each interrupt waited for (RETSLT, IDLE, the handler's RETI, BR)
  InterruptCallReturn,    // interrupt.asm: its CALL and last RETSLT, once per record waited for
  // dma.asm (dsp.result_reading dma, counted): the channel's set-up, and per record the CPU's part
  DmaSetup,               // dma_setup: the link pointer, the transfer counter and the control word, once a frame
  DmaRecordDropped,       // dma_record: IDLE, the channel's interrupt's RETI, value and flags, the re-arm
  DmaRecordEndOfSegment,  // the same with count and segment
  DmaRecordPoint,         // the same with every field
  Count
};
constexpr int kDspPathCount = static_cast<int>(DspPath::Count);

struct DspPathInfo {
  const char* routine;  // the listing's routine (stats.json's key)
  const char* path;
  int counted;   // cycles with RETS, without the CALL and without port accesses; -1: not a listing
  int accesses;  // port accesses inside the routine (charged apart, at the interface's bus time)
  bool called;   // reached by the dispatch loop's CALL (kCallCycles more); else part of a routine
  // What the memory's wait states apply to (docs/c40.md, "Where code, data and messages live"),
  // RETS included, the CALL not: instruction fetches (an RPTS'd instruction once; a port access's
  // instruction is fetched too), and data accesses to the DSP's own memory: its tables, records,
  // segment slots and stack (RETS's pop). Port accesses and a communication port's FIFO are not
  // data memory (their bus time is PortAccess's).
  int fetches;
  int data_accesses;
};

// Cycles the simulator counts (docs/c40.md, "Cycles per path"). Read record: the listing's 21,
// 23 and 68 cycles at 0 wait states less its 1, 2 and 6 accesses. Poll: each poll is LDI (the
// access) and a standard BGE (4 cycles), the routine's RETS 4 once.
inline constexpr std::array<DspPathInfo, kDspPathCount> kDspPaths{{
    {"ray_setup", "parallel_hit", 142, 0, true, 139, 47},
    {"ray_setup", "parallel_hit_one_axis_parallel", 146, 0, true, 134, 48},
    {"ray_setup", "parallel_hit_two_axes_parallel", 150, 0, true, 129, 49},
    {"ray_setup", "perspective_hit", 229, 0, true, 223, 56},
    {"ray_setup", "perspective_hit_one_axis_parallel", 226, 0, true, 211, 55},
    {"ray_setup", "perspective_hit_two_axes_parallel", 223, 0, true, 199, 54},
    {"poll", "call_return", 4, 0, true, 1, 1},
    {"poll", "poll", 4, 1, false, 2, 0},
    {"read_record", "dropped", 20, 1, true, 15, 3},
    {"read_record", "end_of_segment", 21, 2, true, 20, 5},
    {"read_record", "point", 62, 6, true, 62, 14},
    {"shade", "transparent", 10, 0, true, 7, 6},
    {"shade", "unlit", 51, 0, true, 48, 23},
    {"shade", "diffuse", 56, 0, true, 53, 26},
    {"shade", "specular", 65, 0, true, 56, 27},
    {"composite", "step", 21, 0, true, 18, 18},
    {"message", "leaves", 28, 0, true, 25, 9},
    {"message", "to_ring", 62, 0, true, 50, 37},
    {"message", "own_subcube", 62, 0, true, 50, 37},
    {"unpack", "message", 21, 0, true, 5, 13},
    {"port_access", "access", -1, 1, false, 0, 0},
    {"interrupt", "response", -1, 0, false, 0, 0},
    {"dma", "record", -1, 0, false, 0, 0},
    {"shared_memory", "message_words", -1, 0, false, 0, 0},
    {"inbox_external", "read_words", -1, 0, false, 0, 0},
    {"inbox_external", "written_words", -1, 0, false, 0, 0},
    // dispatch.asm. Dispatch: the cycles with RETS at 0 wait states less the STATUS read's 1.
    {"dispatch", "idle", 21, 0, true, 18, 7},
    {"dispatch", "wait", 27, 0, true, 22, 9},
    {"dispatch", "wait_full_ready", 43, 1, true, 36, 15},
    {"dispatch", "wait_full_take", 52, 1, true, 44, 18},
    {"dispatch", "issue_ready", 33, 0, true, 30, 17},
    {"dispatch", "issue_ready_status", 38, 1, true, 33, 17},
    {"dispatch", "take_message", 48, 0, true, 44, 20},
    {"dispatch", "take_message_status", 53, 1, true, 47, 20},
    {"record", "dropped", 21, 0, true, 18, 6},
    {"record", "point", 21, 0, true, 18, 6},
    {"record", "end_forward", 23, 0, true, 20, 9},
    {"record", "end_final", 23, 0, true, 20, 9},
    {"record", "search_end", 23, 0, true, 20, 9},
    {"record", "threshold_issued", 58, 0, true, 55, 27},
    {"record", "threshold_queued", 62, 0, true, 58, 29},
    // issue.asm: 23 and 24 cycles less its 7 and 8 port writes; final.asm: 16 less its 5 stores.
    {"issue", "instruction", 16, 7, true, 20, 7},
    {"issue", "load_threshold", 16, 8, true, 21, 7},
    {"final", "value", 11, 5, true, 8, 7},
    // interrupt.asm: RETSLT 4, IDLE 1, RETIU 4, BR 4 an interrupt beside its read; RETSLT 4 once.
    // Its fetches and data accesses by hand (its test runs the handler apart from the interrupt
    // that enters it): an interrupt's LDI, RETSLT, IDLE, RETIU and BR fetched, the return address
    // pushed by the interrupt and popped by RETIU; once, LDI and RETSLT fetched, RETSLT's pop.
    {"interrupt", "wait", 13, 0, false, 5, 2},
    {"interrupt", "call_return", 4, 0, true, 2, 1},
    // dma.asm: its test works each out by hand. Per record IDLE 1 and the handler's RETIU 4 (the
    // interrupt's push and RETIU's pop 2 data accesses) beside the decode from the buffer (its six
    // words are data memory now, not port accesses) and the re-arm's LDI and STI; the channel's
    // register writes are on the peripheral bus, not data memory.
    {"dma", "setup", 10, 0, true, 7, 3},
    {"dma", "dropped", 28, 0, true, 19, 7},
    {"dma", "end_of_segment", 30, 0, true, 24, 10},
    {"dma", "point", 75, 0, true, 66, 23},
}};

constexpr const DspPathInfo& info(DspPath p) { return kDspPaths[static_cast<std::size_t>(p)]; }

// The dispatch loop reaches each routine by a standard CALL: 4 cycles (SPRU031 7.2), one fetch
// (the CALL's word) and one data access (its push of the return address: SPRU063, CALL).
inline constexpr int kCallCycles = 4;
inline constexpr int kCallFetches = 1;
inline constexpr int kCallDataAccesses = 1;

// The listings' code: the words of every .words file in c40/ (a test requires their sum).
inline constexpr int kDspCodeWords = 870;
// Of them dma.asm's, loaded only with dsp.result_reading dma (the other readings do not link it).
inline constexpr int kDspDmaCodeWords = 73;
// The software's data as the listings lay it out, beside the segments' slots: the shading table
// (shade.asm and composite.asm, 10 words), the frame table of ray set-up (the parallel view's 26;
// the perspective view's is 19), the geometry table (message.asm, 4), the record (read_record.asm
// and shade.asm, 13), shade's output (4), message build's output for the ring (12), and the
// dispatch loop's state (dispatch.asm, 14) with its rings of ready trace1s and flights (16 each).
inline constexpr int kDspDataWords = 10 + 26 + 4 + 13 + 4 + 12 + 14 + 16 + 16;
// With dsp.result_reading dma also dma.asm's: the record buffer the channel writes (6), its table (the
// re-arming control word and the record block's address, 2) and the chain's two autoinitialisation
// blocks (control, source, source index, counter, destination, destination index, link: 7 each).
inline constexpr int kDspDmaDataWords = 6 + 2 + 7 + 7;
// A message waiting on-chip: its slot and its place in the inbox's ring of slots (dispatch.asm).
inline constexpr int kInboxMessageWords = 12 + 1;
// A segment in flight keeps its message in a slot of its own (message.asm reads it at the end).
inline constexpr int kRayMessageSlotWords = 12;
// The stack: the dispatch loop's CALL (one return address) and an interrupt's context save (the
// C40's return address, ST and the registers a handler uses: our allowance, up to 31 words).
inline constexpr int kDspStackWords = 32;
// On-chip RAM: blocks 0 and 1, 1K words each (SPRS038, memory map: 002F F800h-002F FFFFh).
inline constexpr int kOnChipWords = 2 * 1024;
// Of a message the software writes into a slot or reads from it (docs/c40.md, "Where code, data
// and messages live"): ray set-up's output (ray_setup.asm's AR2: hits, first point, increment),
// message build's 12 words (own subcube), unpacking's or a segment's start's 12 reads.
inline constexpr int kRaySetupSlotWords = 7;

}  // namespace div2a::machine
