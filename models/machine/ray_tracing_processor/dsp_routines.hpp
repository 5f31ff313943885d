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
  DmaRecord,                // the CPU takes a record the DMA copied (an estimate: dsp.dma_record_cycles)
  SharedMemory,             // a message's words written to or read from the memory shared with the I/O processor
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
  Count
};
constexpr int kDspPathCount = static_cast<int>(DspPath::Count);

struct DspPathInfo {
  const char* routine;  // the listing's routine (stats.json's key)
  const char* path;
  int counted;   // cycles with RETS, without the CALL and without port accesses; -1: not a listing
  int accesses;  // port accesses inside the routine (charged apart, at the interface's bus time)
  bool called;   // reached by the dispatch loop's CALL (kCallCycles more); else part of a routine
};

// Cycles the simulator counts (docs/c40.md, "Cycles per path"). Read record: the listing's 21,
// 23 and 68 cycles at 0 wait states less its 1, 2 and 6 accesses. Poll: each poll is LDI (the
// access) and a standard BGE (4 cycles), the routine's RETS 4 once.
inline constexpr std::array<DspPathInfo, kDspPathCount> kDspPaths{{
    {"ray_setup", "parallel_hit", 142, 0, true},
    {"ray_setup", "parallel_hit_one_axis_parallel", 146, 0, true},
    {"ray_setup", "parallel_hit_two_axes_parallel", 150, 0, true},
    {"ray_setup", "perspective_hit", 229, 0, true},
    {"ray_setup", "perspective_hit_one_axis_parallel", 226, 0, true},
    {"ray_setup", "perspective_hit_two_axes_parallel", 223, 0, true},
    {"poll", "call_return", 4, 0, true},
    {"poll", "poll", 4, 1, false},
    {"read_record", "dropped", 20, 1, true},
    {"read_record", "end_of_segment", 21, 2, true},
    {"read_record", "point", 62, 6, true},
    {"shade", "transparent", 10, 0, true},
    {"shade", "unlit", 51, 0, true},
    {"shade", "diffuse", 56, 0, true},
    {"shade", "specular", 65, 0, true},
    {"composite", "step", 21, 0, true},
    {"message", "leaves", 28, 0, true},
    {"message", "to_ring", 62, 0, true},
    {"message", "own_subcube", 62, 0, true},
    {"unpack", "message", 21, 0, true},
    {"port_access", "access", -1, 1, false},
    {"interrupt", "response", -1, 0, false},
    {"dma", "record", -1, 0, false},
    {"shared_memory", "message_words", -1, 0, false},
    // dispatch.asm. Dispatch: the cycles with RETS at 0 wait states less the STATUS read's 1.
    {"dispatch", "idle", 21, 0, true},
    {"dispatch", "wait", 27, 0, true},
    {"dispatch", "wait_full_ready", 43, 1, true},
    {"dispatch", "wait_full_take", 52, 1, true},
    {"dispatch", "issue_ready", 33, 0, true},
    {"dispatch", "issue_ready_status", 38, 1, true},
    {"dispatch", "take_message", 48, 0, true},
    {"dispatch", "take_message_status", 53, 1, true},
    {"record", "dropped", 21, 0, true},
    {"record", "point", 21, 0, true},
    {"record", "end_forward", 23, 0, true},
    {"record", "end_final", 23, 0, true},
    {"record", "search_end", 23, 0, true},
    {"record", "threshold_issued", 58, 0, true},
    {"record", "threshold_queued", 62, 0, true},
    // issue.asm: 23 and 24 cycles less its 7 and 8 port writes; final.asm: 16 less its 5 stores.
    {"issue", "instruction", 16, 7, true},
    {"issue", "load_threshold", 16, 8, true},
    {"final", "value", 11, 5, true},
    // interrupt.asm: RETSLT 4, IDLE 1, RETIU 4, BR 4 an interrupt beside its read; RETSLT 4 once.
    {"interrupt", "wait", 13, 0, false},
    {"interrupt", "call_return", 4, 0, true},
}};

constexpr const DspPathInfo& info(DspPath p) { return kDspPaths[static_cast<std::size_t>(p)]; }

// The dispatch loop reaches each routine by a standard CALL: 4 cycles (SPRU031 7.2).
inline constexpr int kCallCycles = 4;

}  // namespace div2a::machine
