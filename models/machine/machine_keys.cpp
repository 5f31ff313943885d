#include "machine/machine_keys.hpp"

#include "common/formats.hpp"

namespace div2a::machine {

using namespace keys;
using M = MachineParams;

namespace {

double last_processor(const M& m) { return m.vp.memory.p - 1; }

void declare_machine(std::vector<MachineKey>& k) {
  // machine
  k.push_back(integer<M>(
                  "machine.p", [](auto& m) -> auto& { return m.vp.memory.p; }, 1, 128, "image processors",
                  "image processors in the ring (2.3); a power of two")
                  .fact()
                  .constrain(powers_of_two(1, 128)));
  k.push_back(integer<M>(
                  "machine.ilv", [](auto& m) -> auto& { return m.vp.memory.ilv; }, 1, 64, "",
                  "interleaving factor (2.4); a power of two, sclen = clen / (p ilv) at least 4")
                  .constrain(powers_of_two(1, 64)));
}

void declare_voxel_processor(std::vector<MachineKey>& k) {
  // voxel_processor (the order the loader reads them in: the derived clock needs the others)
  k.push_back(integer<M>(
                  "voxel_processor.instruction_fifo_depth", [](auto& m) -> auto& { return m.vp.instruction_fifo_depth; }, 1,
                  kMaxInstructionFifoDepth, "instructions", "3.1; 15 is what the status register's 4-bit count reports")
                  .fact());
  k.push_back(integer<M>(
                  "voxel_processor.result_fifo_depth", [](auto& m) -> auto& { return m.vp.result_fifo_depth; }, 1,
                  kMaxResultFifoDepth, "records", "3.1; 63 is what the status register's 6-bit count reports")
                  .fact());
  {
    MachineKey c = special<M>(
        "voxel_processor.clock_period_ns", [](const M& m) { return json(m.vp.clock_period_ns); },
        json{{"oneOf", json::array({json{{"type", "number"}, {"minimum", 1}, {"maximum", 1000}}, json{{"const", "tmin"}}})}},
        "ns",
        "the voxel processors' clock; refused below Tmin; \"tmin\" derives it from the placement, corner and SRAM "
        "(docs/clocking.md)");
    c.lo = 1;
    c.hi = 1000;
    k.push_back(c.fact());
  }
  k.push_back(number<M>(
                  "voxel_processor.sram_access_ns", [](auto& m) -> auto& { return m.vp.sram_access_ns; }, 1, 1000, "ns",
                  "the SRAM parts' access time (3.3, 3.7)")
                  .fact());
  k.push_back(choice<M>(
      "voxel_processor.r3", [](auto& m) -> auto& { return m.vp.r3; },
      "register R3: external (figure 3.8) or inside the address generator (figure 3.7)"));
  k.push_back(choice<M>(
      "voxel_processor.corner", [](auto& m) -> auto& { return m.vp.corner; }, "the process corner the period must meet"));
  k.push_back(choice<M>(
      "voxel_processor.evaluation", [](auto& m) -> auto& { return m.vp.evaluation; },
      "how every voxel processor is evaluated (docs/scheduler.md, \"Evaluation levels\"): fast, per_cycle (its "
      "reference), loosely_timed (the golden's records, the blocking formulas' time)"));
}

void declare_view(std::vector<MachineKey>& k) {
  // view
  k.push_back(integer<M>(
      "view.pixels", [](auto& m) -> auto& { return m.render.view.width; }, 1, 4096, "pixels",
      "the square image's edge (section 4: 256)"));
  k.back().set = [](M& m, const json& v) { m.render.view.width = m.render.view.height = v.get<int>(); };
  k.push_back(boolean<M>(
      "view.perspective", [](auto& m) -> auto& { return m.render.view.perspective; }, "a perspective view (else parallel)"));
  k.push_back(number<M>(
      "view.azimuth_deg", [](auto& m) -> auto& { return m.render.view.azimuth_deg; }, -360, 360, "degrees",
      "the eye's rotation around the volume's z axis"));
  k.push_back(number<M>(
      "view.elevation_deg", [](auto& m) -> auto& { return m.render.view.elevation_deg; }, -90, 90, "degrees",
      "the eye above the x-y plane"));
  k.push_back(number<M>(
                  "view.eye_distance", [](auto& m) -> auto& { return m.render.view.eye_distance; }, 0.75, 100, "cube diagonals",
                  "perspective: the eye's distance")
                  .when([](const M& m) { return m.render.view.perspective; }));
  k.push_back(number<M>(
      "view.step", [](auto& m) -> auto& { return m.render.view.step; }, 1.0 / 64, 4, "voxels", "between resampling points"));
}

void declare_render(std::vector<MachineKey>& k) {
  // render
  k.push_back(boolean<M>(
      "render.previewing", [](auto& m) -> auto& { return m.render.previewing; },
      "skip points below the threshold by search (2.1)"));
  k.push_back(integer<M>(
      "render.threshold", [](auto& m) -> auto& { return m.render.threshold; }, 0, kValueMax, "value",
      "the previewing threshold (a classified volume's first edge when left out)"));
  k.push_back(boolean<M>(
      "render.early_termination", [](auto& m) -> auto& { return m.render.early_termination; },
      "stop a ray once its opacity reaches termination_opacity"));
  k.push_back(number<M>(
                  "render.termination_opacity", [](auto& m) -> auto& { return m.render.termination_opacity; }, 0.01, 1, "",
                  "the opacity that ends a ray")
                  .when([](const M& m) { return m.render.early_termination; }));
}

void declare_dsp(std::vector<MachineKey>& k) {
  // dsp
  k.push_back(indexed_choice<M>(
      "dsp.grade", [](auto& m) -> auto& { return m.dsp.grade; }, {"none", "40", "50", "60"},
      "the 'C40's speed grade (SPRS038): 40, 50 or 60 set dsp.cycle_ns to 50, 40 or 33 ns and, unless given, "
      "link.bytes_per_second to the grade's port rate, 16, 20 or 24 Mbyte/s (machine_params.hpp); none: both as given"));
  k.push_back(number<M>(
                  "dsp.cycle_ns", [](auto& m) -> auto& { return m.dsp.cycle_ns; }, 1, 10000, "ns",
                  "the C40's instruction cycle (SPRS038: 'C40-40 50 ns)")
                  .fact());
  k.push_back(choice<M>(
      "dsp.cost_model", [](auto& m) -> auto& { return m.dsp.cost_model; },
      "what the software costs: counted (each routine's path counted on its C40 listing, docs/c40.md) or estimated "
      "(the table of ray_setup_cycles, shade_cycles, composite_cycles, message_cycles; docs/machine.md)"));
  // The estimated table's keys do something only with dsp.cost_model estimated (a sensitivity study
  // varies only what applies).
  const auto estimated_table = [](const M& m) { return m.dsp.cost_model == DspCostModelKind::Estimated; };
  k.push_back(
      integer<M>(
          "dsp.ray_setup_cycles", [](auto& m) -> auto& { return m.dsp.ray_setup_cycles; }, 0, 1000000, "cycles",
          "estimated: view transform, box clipping, fixed-point conversion per ray (docs/machine.md)")
          .estimate(75, 300, "our estimate until counted: half to twice, set-up's divisions and clipping being the least known")
          .when(estimated_table));
  k.push_back(
      integer<M>(
          "dsp.shade_cycles", [](auto& m) -> auto& { return m.dsp.shade_cycles; }, 0, 1000000, "cycles",
          "estimated: one trace1 record: normal, Phong terms, surface probability")
          .estimate(45, 135, "our estimate until counted: 0.5 to 1.5 times, the span hand-written C40 code plausibly needs")
          .when(estimated_table));
  k.push_back(integer<M>(
                  "dsp.composite_cycles", [](auto& m) -> auto& { return m.dsp.composite_cycles; }, 0, 1000000, "cycles",
                  "estimated: one front-to-back compositing step")
                  .estimate(10, 30, "our estimate until counted: 0.5 to 1.5 times")
                  .when(estimated_table));
  k.push_back(integer<M>(
                  "dsp.message_cycles", [](auto& m) -> auto& { return m.dsp.message_cycles; }, 0, 1000000, "cycles",
                  "estimated: build or unpack a ray message")
                  .estimate(30, 90, "our estimate until counted: 0.5 to 1.5 times")
                  .when(estimated_table));
  k.push_back(integer<M>(
                  "dsp.port_access_cycles", [](auto& m) -> auto& { return m.dsp.port_access_cycles; }, 1, 1000, "cycles",
                  "estimated: one access to the voxel processor's registers, in DSP cycles")
                  .estimate(1, 3, "our estimate: one access with 0 to 2 wait states")
                  .when(estimated_table));
  k.push_back(number<M>(
                  "dsp.port_access_ns", [](auto& m) -> auto& { return m.dsp.port_access_ns; }, 1, 10000, "ns",
                  "counted: one access to the voxel processor's registers (P0/P1), its interface's bus time whatever the "
                  "DSP's speed (at least one DSP cycle)")
                  .estimate(25, 100,
                            "our estimate: a 'C40-40 bus cycle with no wait state (50 ns); from one voxel-processor clock "
                            "(25 ns) to a bus cycle with a wait state")
                  .when([](const M& m) { return m.dsp.cost_model == DspCostModelKind::Counted; }));
  // Where code, data and messages live (docs/c40.md, "Where code, data and messages live"): only
  // the counted model has fetches and data accesses to charge.
  const auto counted = [](const M& m) { return m.dsp.cost_model == DspCostModelKind::Counted; };
  k.push_back(choice<M>(
                  "dsp.code_memory", [](auto& m) -> auto& { return m.dsp.code_memory; },
                  "counted: where the listings' code lives: on-chip RAM, or the local or global bus's external memory "
                  "(each instruction fetch pays its wait states)")
                  .when(counted));
  k.push_back(choice<M>(
                  "dsp.data_memory", [](auto& m) -> auto& { return m.dsp.data_memory; },
                  "counted: where the software's tables, record, segment slots and stack live (each data access pays "
                  "its memory's wait states)")
                  .when(counted));
  k.push_back(choice<M>(
                  "dsp.inbox_memory", [](auto& m) -> auto& { return m.dsp.inbox_memory; },
                  "counted: where the ray messages beyond what on-chip RAM holds wait: the local or global bus's "
                  "external memory (each word the software writes or reads there pays its wait states)")
                  .when(counted));
  k.push_back(integer<M>(
                  "dsp.local_wait_states", [](auto& m) -> auto& { return m.dsp.local_wait_states; }, 0, 7, "cycles",
                  "counted: wait states of an access to the DSP board's local-bus memory")
                  .estimate(0, 2,
                            "our estimate: 25-35 ns SRAM of the early 1990s behind the 'C40-40's 50 ns bus cycle; 0 with "
                            "the fastest parts, 2 with slow ones (docs/c40.md)")
                  .when(counted));
  k.push_back(integer<M>(
                  "dsp.global_wait_states", [](auto& m) -> auto& { return m.dsp.global_wait_states; }, 0, 7, "cycles",
                  "counted: wait states of an access to the DSP board's global-bus memory")
                  .estimate(1, 3,
                            "our estimate: the local bus's SRAM behind the global bus's buffers and decoding, one more "
                            "wait state; up to 3 (docs/c40.md)")
                  .when(counted));
  k.push_back(number<M>(
      "dsp.quantum_ns", [](auto& m) -> auto& { return m.dsp.quantum_ns; }, 1, 1e6, "ns",
      "how far a DSP's software runs ahead of the machine before it synchronises (the TLM quantum)"));
  k.push_back(number<M>(
      "dsp.speed_factor", [](auto& m) -> auto& { return m.dsp.speed_factor; }, 0.01, 1000, "",
      "a DSP k times faster: every task's time is cycle_ns / k (docs/machine.md, \"The DSP's time\")"));
  k.push_back(integer<M>(
      "dsp.rays_in_flight", [](auto& m) -> auto& { return m.dsp.rays_in_flight; }, 1, kMaxRaysInFlight, "segments",
      "segments (each of a different ray) issued and not yet read; 1 is the paper's serial software"));
  k.push_back(choice<M>(
      "dsp.result_reading", [](auto& m) -> auto& { return m.dsp.result_reading; },
      "how the DSP learns of a record: polling, the result-valid interrupt, or that interrupt starting a DMA "
      "channel (docs/machine.md, \"Reading the results\")"));
  k.push_back(
      integer<M>(
          "dsp.interrupt_cycles", [](auto& m) -> auto& { return m.dsp.interrupt_cycles; }, 0, 1000000, "cycles",
          "interrupt, estimated: response, context save and restore per interrupt waited for")
          .estimate(10, 40, "our estimate: the C40's interrupt response and a context save of a few registers to a full one")
          .when([](const M& m) {
            return m.dsp.cost_model == DspCostModelKind::Estimated && m.dsp.result_reading == ResultReading::Interrupt;
          }));
  k.push_back(
      integer<M>(
          "dsp.interrupt_latency_cycles", [](auto& m) -> auto& { return m.dsp.interrupt_latency_cycles; }, 0, 1000000, "cycles",
          "interrupt or dma, counted: the response from the result-valid line (dma: the DMA channel's interrupt) to the "
          "handler's first instruction (the handler, IDLE and the rest are interrupt.asm's or dma.asm's, counted; docs/c40.md)")
          .estimate(4, 16,
                    "our estimate: a standard branch's pipeline flush (4, SPRU031 7.2), the PC's push, the vector's fetch and "
                    "the IIOF pin's synchronisation; SPRU063's latency figure was not in the searchable sources")
          .when([](const M& m) {
            return m.dsp.cost_model == DspCostModelKind::Counted && m.dsp.result_reading != ResultReading::Polling;
          }));
  k.push_back(integer<M>(
                  "dsp.dma_record_cycles", [](auto& m) -> auto& { return m.dsp.dma_record_cycles; }, 0, 1000000, "cycles",
                  "dma, estimated: the CPU takes a record from the memory the DMA wrote it to (counted: dma.asm's paths)")
                  .estimate(2, 8, "our estimate: reading a record the DMA wrote, from on-chip to external memory")
                  .when([](const M& m) {
                    return m.dsp.cost_model == DspCostModelKind::Estimated && m.dsp.result_reading == ResultReading::Dma;
                  }));
}

void declare_link(std::vector<MachineKey>& k) {
  // link
  k.push_back(number<M>(
                  "link.bytes_per_second", [](auto& m) -> auto& { return m.link.bytes_per_second; }, 1e3, 1e12, "bytes/s",
                  "a C40 communication port (SPRS038: 20 Mbyte/s)")
                  .fact());
  k.push_back(
      number<M>(
          "link.latency_ns", [](auto& m) -> auto& { return m.link.latency_ns; }, 0, 1e9, "ns", "after a message has crossed")
          .estimate(50, 200, "our estimate: half to twice, a few port clocks and the cable"));
  k.push_back(integer<M>(
      "link.buffer_messages", [](auto& m) -> auto& { return m.link.buffer_messages; }, 0, 1 << 20, "messages",
      "receive buffer per direction in the I/O processor's memory; 0: the port FIFOs' one message only (can "
      "deadlock the ring, docs/faults.md)"));
  k.push_back(integer<M>(
      "link.ports_per_neighbour", [](auto& m) -> auto& { return m.link.ports_per_neighbour; }, 1, 2, "ports",
      "2: one port each way, both directions at once (2.3); 1: one half-duplex port, its token handed over"));
  k.push_back(number<M>(
                  "link.token_transfer_ns", [](auto& m) -> auto& { return m.link.token_transfer_ns; }, 0, 1e6, "ns",
                  "one port per neighbour: the token's hand-over")
                  .estimate(50, 200, "our estimate: half to twice (the CREQ/CACK handshake of SPRS038's port timing)"));
}

void declare_io(std::vector<MachineKey>& k) {
  // io: what the paper leaves open (2.3), so every cost here is an estimate (docs/machine.md "The
  // I/O processor"); an engine's keys do something only when io.kind names it.
  k.push_back(choice<M>(
      "io.kind", [](auto& m) -> auto& { return m.io.kind; },
      "what the I/O processor is (docs/machine.md, \"The I/O processor\"): router (routing hardware with its own "
      "clock), c40 (a second C40 running routing code, a cycle table) or free (it takes no time, for comparison)"));
  const auto router = [](const M& m) { return m.io.kind == IoKind::Router; };
  const auto c40 = [](const M& m) { return m.io.kind == IoKind::C40; };
  k.push_back(
      number<M>(
          "io.router.cycle_ns", [](auto& m) -> auto& { return m.io.router.cycle_ns; }, 1, 10000, "ns", "router: its clock period")
          .estimate(20, 50, "our estimate: the voxel processor's 40 MHz (25 ns) in the same process; 50 MHz to 20 MHz")
          .when(router));
  k.push_back(integer<M>(
                  "io.router.route_cycles", [](auto& m) -> auto& { return m.io.router.route_cycles; }, 0, 100000, "cycles",
                  "router: one routing decision (the flag word's destination against this processor, a port)")
                  .estimate(2, 16, "our estimate: a compare and a select of a few clocks; up to a small microprogram")
                  .when(router));
  k.push_back(integer<M>(
                  "io.router.word_cycles", [](auto& m) -> auto& { return m.io.router.word_cycles; }, 0, 100000, "cycles",
                  "router: one 32-bit word moved between a port's FIFO and the memory")
                  .estimate(1, 2, "our estimate: a word a clock, or two with a memory that needs a wait state")
                  .when(router));
  k.push_back(number<M>(
                  "io.c40.cycle_ns", [](auto& m) -> auto& { return m.io.c40.cycle_ns; }, 1, 10000, "ns",
                  "c40: its instruction cycle (SPRS038: 'C40-40 50 ns)")
                  .fact()
                  .when(c40));
  k.push_back(integer<M>(
                  "io.c40.route_cycles", [](auto& m) -> auto& { return m.io.c40.route_cycles; }, 0, 100000, "cycles",
                  "c40: the routing code per message: the port's interrupt, the flag word read and compared, a DMA "
                  "channel set up")
                  .estimate(20, 80,
                            "our estimate until counted: an interrupt response and context save (about 10 to 20 "
                            "cycles) and 10 to 60 instructions of routing and DMA set-up")
                  .when(c40));
  k.push_back(integer<M>(
                  "io.c40.word_cycles", [](auto& m) -> auto& { return m.io.c40.word_cycles; }, 0, 100000, "cycles",
                  "c40: one 32-bit word moved by its DMA coprocessor")
                  .estimate(1, 3,
                            "our estimate: the DMA's one transfer a cycle with no conflict, to three with "
                            "the CPU on the same bus")
                  .when(c40));
  k.push_back(number<M>(
                  "io.dsp_access_ns", [](auto& m) -> auto& { return m.io.dsp_access_ns; }, 0, 10000, "ns",
                  "router or c40: one word of a message through the memory the DSP and the I/O processor share, the "
                  "DSP's write of what it sends and read of what it receives (at least one DSP cycle)")
                  .estimate(25, 100,
                            "our estimate: a 'C40-40 bus cycle with no wait state (50 ns); from a fast dual-ported RAM "
                            "(25 ns) to one wait state")
                  .when([](const M& m) { return m.io.kind != IoKind::Free; }));
}

void declare_bus(std::vector<MachineKey>& k) {
  // bus
  k.push_back(integer<M>(
      "bus.width_bytes", [](auto& m) -> auto& { return m.bus.width_bytes; }, 1, 64, "bytes",
      "a transfer takes ceil(bytes / width) bus clocks"));
  k.push_back(number<M>(
      "bus.clock_mhz", [](auto& m) -> auto& { return m.bus.clock_mhz; }, 0.001, 10000, "MHz", "the central bus's clock"));
  k.push_back(choice<M>(
      "bus.arbitration", [](auto& m) -> auto& { return m.bus.arbitration; },
      "who goes next when several wait; fixed-priority: the lower image processor first"));
}

void declare_checks(std::vector<MachineKey>& k) {
  // checks
  k.push_back(boolean<M>(
      "checks.lockstep", [](auto& m) -> auto& { return m.checks.lockstep; },
      "compare the three controller copies every cycle (docs/faults.md); off by default at loosely_timed"));
  k.push_back(number<M>(
      "checks.watchdog_us", [](auto& m) -> auto& { return m.checks.watchdog_us; }, 0, 1e9, "us",
      "progress watchdog period in simulated time: 0 (off) or from 0.001"));
  k.push_back(boolean<M>(
      "checks.memory", [](auto& m) -> auto& { return m.checks.memory; },
      "check every bank word against the golden addressing after the frame"));
  k.push_back(boolean<M>(
      "checks.protocol", [](auto& m) -> auto& { return m.checks.protocol; },
      "put a base-protocol checker on every socket binding: IEEE 1666-2011's rules for the generic payload and the "
      "base protocol, a broken one stops the frame with the rule (docs/machine.md); for debugging, it costs wall time"));
}

void declare_faults(std::vector<MachineKey>& k) {
  // faults (docs/faults.md): a sub-object present turns its fault on
  k.push_back(integer<M>(
                  "faults.sram_bit_flip.processor", [](auto& m) -> auto& { return m.faults.sram_bit_flip.processor; }, 0, 127, "",
                  "the image processor whose bank word flips")
                  .upper_bound(last_processor, "p-1"));
  k.push_back(special<M>(
      "faults.sram_bit_flip.voxel",
      [](const M& m) {
        const auto& v = m.faults.sram_bit_flip.voxel;
        return json::array({v[0], v[1], v[2]});
      },
      json{{"type", "array"},
           {"items", json{{"type", "integer"}, {"minimum", 0}, {"maximum", 511}}},
           {"minItems", 3},
           {"maxItems", 3}},
      "voxels", "[x, y, z], each from 0 to clen-1 (required)"));
  k.push_back(integer<M>(
      "faults.sram_bit_flip.bit", [](auto& m) -> auto& { return m.faults.sram_bit_flip.bit; }, 0, kValueBits + kSegmentBits - 1,
      "", "0-11 the value, 12-19 the segment (3.3)"));
  k.push_back(integer<M>(
                  "faults.controller_upset.processor", [](auto& m) -> auto& { return m.faults.controller_upset.processor; }, 0,
                  127, "", "the image processor whose controller copy is upset")
                  .upper_bound(last_processor, "p-1"));
  k.push_back(indexed_choice<M>(
      "faults.controller_upset.chip", [](auto& m) -> auto& { return m.faults.controller_upset.chip; }, {"ag", "vi", "si"},
      "which chip's controller copy"));
  k.push_back(integer<M>(
      "faults.controller_upset.cycle", [](auto& m) -> auto& { return m.faults.controller_upset.cycle; }, 0, 2000000000, "cycles",
      "the frame's cycle"));
  k.push_back(integer<M>(
      "faults.controller_upset.bit", [](auto& m) -> auto& { return m.faults.controller_upset.bit; }, 0, 4, "",
      "busy, op, phase, tag, issued"));
  for (const char* name : {"drop_message", "duplicate_message"}) {
    const bool drop = std::string(name) == "drop_message";
    const std::string s = std::string("faults.") + name + ".";
    auto msg = [drop](auto& m) -> auto& { return drop ? m.faults.drop_message : m.faults.duplicate_message; };
    k.push_back(integer<M>(
                    s + "link", [msg](auto& m) -> auto& { return msg(m).link; }, 0, 127, "", "link i joins Pi and Pi+1 (mod p)")
                    .upper_bound(last_processor, "p-1"));
    k.push_back(indexed_choice<M>(
        s + "direction", [msg](auto& m) -> auto& { return msg(m).direction; }, {"up", "down"}, "the link's direction"));
    k.push_back(integer<M>(
        s + "message", [msg](auto& m) -> auto& { return msg(m).message; }, 1, 2000000000, "",
        "the n-th message on the link, from 1"));
  }
  k.push_back(integer<M>(
                  "faults.stuck_link.link", [](auto& m) -> auto& { return m.faults.stuck_link.link; }, 0, 127, "",
                  "link i joins Pi and Pi+1 (mod p)")
                  .upper_bound(last_processor, "p-1"));
  k.push_back(indexed_choice<M>(
      "faults.stuck_link.direction", [](auto& m) -> auto& { return m.faults.stuck_link.direction; }, {"up", "down"},
      "the link's direction"));
  k.push_back(scaled_number<M>(
      "faults.stuck_link.at_us", [](auto& m) -> auto& { return m.faults.stuck_link.at_ns; }, 1e3, 0, 1e9, "us",
      "from the frame's start, the direction carries nothing more"));
  k.push_back(integer<M>(
                  "faults.misroute.processor", [](auto& m) -> auto& { return m.faults.misroute.processor; }, 0, 127, "",
                  "whose I/O processor sends every message the other way round")
                  .upper_bound(last_processor, "p-1"));
  k.push_back(integer<M>(
                  "faults.stuck_result_fifo.processor", [](auto& m) -> auto& { return m.faults.stuck_result_fifo.processor; }, 0,
                  127, "", "whose result FIFO stops accepting records")
                  .upper_bound(last_processor, "p-1"));
  k.push_back(scaled_number<M>(
      "faults.stuck_result_fifo.at_us", [](auto& m) -> auto& { return m.faults.stuck_result_fifo.at_ns; }, 1e3, 0, 1e9, "us",
      "from the frame's start"));
}

std::vector<MachineKey> declare() {
  std::vector<MachineKey> k;
  declare_machine(k);
  declare_voxel_processor(k);
  declare_view(k);
  declare_render(k);
  declare_dsp(k);
  declare_link(k);
  declare_io(k);
  declare_bus(k);
  declare_checks(k);
  declare_faults(k);
  return k;
}

}  // namespace

const std::vector<MachineKey>& machine_keys() {
  static const std::vector<MachineKey> k = declare();
  return k;
}

void check_ranges(const MachineParams& p) {
  for (const MachineKey& k : machine_keys()) {
    if (k.kind != Kind::Integer && k.kind != Kind::Number) continue;
    const double v = k.get(p).get<double>();
    const std::string rule = range_violation(k, p, v);
    if (!rule.empty()) throw ConfigError(k.path, rule + " (got " + bound_text(k.kind, v) + ")");
  }
}

}  // namespace div2a::machine
