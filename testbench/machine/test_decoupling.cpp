// The ray tracing processor decoupled from its voxel processor (several rays in flight), results
// read by polling, interrupt or DMA, a DSP k times faster, and what bounds the frame. One ray in
// flight with polling must be the paper's serial software exactly: the fixtures are stats.json
// files written by a build that had only the serial software (commit 438d918), not by this code.
#include <catch2/catch.hpp>

#include <fstream>
#include <sstream>
#include <string>

#include "scenario/scenario.hpp"
#include "simulation/simulation.hpp"

using namespace div2a;
using nlohmann::ordered_json;

namespace {
const std::string kSmall = DIV2A_SOURCE_DIR "/scenarios/small_test.json";
const std::string kPaper = DIV2A_SOURCE_DIR "/scenarios/paper_machine.json";

std::string slurp(const std::string& p) {
  std::ifstream in(p, std::ios::binary);
  std::ostringstream s;
  s << in.rdbuf();
  return s.str();
}

// The statistics without the keys of the decoupled software and of the DSP's cost model
// (everything the serial software's build wrote stays, in its order).
std::string without_decoupling_keys(ordered_json j) {
  for (const char* k : {"dsp_cost_model", "dsp_grade", "dsp_speed_factor", "dsp_effective_cycle_ns", "rays_in_flight",
                        "result_reading", "frame_buffer_ms", "bound_fraction", "bounds"})
    j.erase(k);
  for (auto& d : j["dsps"])
    for (const char* k : {"in_flight_peak", "interrupts", "dma_ms", "routines", "beyond_end_ms", "inbox_peak_words",
                          "inbox_external"})  // the keys added since (the estimated table charges no memory)
      d.erase(k);
  return j.dump(2) + "\n";
}

simulation::RunResult run(const std::string& file, std::vector<std::string> set) {
  return simulation::run(scenario::load(file, set));
}

std::uint64_t sum(const ordered_json& list, const char* key) {
  std::uint64_t n = 0;
  for (const auto& x : list) n += x[key].get<std::uint64_t>();
  return n;
}

// Nothing lost: every ray started reaches the frame buffer once, every record written is read,
// every message sent is received, the image is the golden renderer's.
void check_nothing_lost(const simulation::RunResult& r, const std::string& what) {
  INFO(what);
  const ordered_json& j = r.stats;
  CHECK(r.ok());
  CHECK(j["frame_complete"].get<bool>());
  CHECK(r.check.bit_identical);
  CHECK(r.check.values_differing == 0);
  CHECK(r.check.each_pixel_once);
  CHECK(r.check.diagnoses.empty());
  CHECK(j["rays_started"] == j["rays_finished"]);
  CHECK(sum(j["voxel_processors"], "records") == sum(j["dsps"], "records_read"));
  CHECK(sum(j["dsps"], "messages_sent") == sum(j["dsps"], "messages_received"));
  CHECK(sum(j["dsps"], "final_values") == j["rays_finished"].get<std::uint64_t>());
}
}  // namespace

TEST_CASE("decoupling: one ray in flight with polling is the serial software, statistics byte for byte (small_test)",
          "[decoupling]") {
  // The serial software's statistics were written with the estimated cost table.
  const simulation::RunResult r = run(kSmall, {"dsp.cost_model=\"estimated\""});
  check_nothing_lost(r, "small_test");
  CHECK(without_decoupling_keys(r.stats) == slurp(DIV2A_SOURCE_DIR "/testbench/fixtures/small_test_serial_software_stats.json"));
  CHECK(r.stats["rays_in_flight"] == 1);
  CHECK(r.stats["result_reading"] == "polling");
  for (const auto& d : r.stats["dsps"]) CHECK(d["in_flight_peak"] == 1);
}

TEST_CASE("decoupling: one ray in flight with polling is the serial software, statistics byte for byte (the paper's frame)",
          "[decoupling]") {
  const simulation::RunResult r = run(kPaper, {"dsp.cost_model=\"estimated\""});
  CHECK(r.ok());
  CHECK(r.check.bit_identical);
  CHECK(without_decoupling_keys(r.stats) ==
        slurp(DIV2A_SOURCE_DIR "/testbench/fixtures/paper_machine_serial_software_stats.json"));
}

TEST_CASE("decoupling: every setting renders the golden image and loses nothing, for several p", "[decoupling]") {
  for (const char* p : {"1", "2", "8"})
    for (const char* k : {"1", "2", "5"})
      for (const char* reading : {"polling", "interrupt", "dma"}) {
        const std::string what = std::string("p ") + p + ", " + k + " in flight, " + reading;
        const simulation::RunResult r =
            run(kSmall, {"volume.clen=32", std::string("machine.p=") + p, "machine.ilv=1", "view.pixels=24",
                         std::string("dsp.rays_in_flight=") + k, std::string("dsp.result_reading=\"") + reading + "\""});
        check_nothing_lost(r, what);
        INFO(what);
        std::uint64_t peak = 0;
        for (const auto& d : r.stats["dsps"]) {
          CHECK(d["in_flight_peak"].get<std::uint64_t>() <= static_cast<std::uint64_t>(std::stoi(k)));
          peak = std::max(peak, d["in_flight_peak"].get<std::uint64_t>());
          if (std::string(reading) != "polling") CHECK(d["polling_ms"].get<double>() == 0.0);
          if (std::string(reading) == "dma") CHECK(d["dma_ms"].get<double>() > 0.0);
          if (std::string(reading) != "dma") CHECK(d["dma_ms"].get<double>() == 0.0);
          if (std::string(reading) != "interrupt") CHECK(d["interrupts"] == 0);
        }
        CHECK(peak == static_cast<std::uint64_t>(std::stoi(k)));  // the slots are used
      }
}

TEST_CASE("decoupling: more rays in flight than instruction FIFO entries wait for room, lose nothing", "[decoupling]") {
  for (const char* depth : {"1", "2"}) {
    const simulation::RunResult r =
        run(kSmall, {"view.pixels=32", "dsp.rays_in_flight=6", std::string("voxel_processor.instruction_fifo_depth=") + depth,
                     "voxel_processor.result_fifo_depth=2"});
    check_nothing_lost(r, std::string("instruction FIFO ") + depth);
  }
}

TEST_CASE("decoupling: several rays in flight overlap the DSP with its voxel processor", "[decoupling]") {
  // A fast DSP (8 times the C40) so that the voxel processors matter.
  const simulation::RunResult one = run(kSmall, {"dsp.speed_factor=8"});
  const simulation::RunResult four = run(kSmall, {"dsp.speed_factor=8", "dsp.rays_in_flight=4"});
  check_nothing_lost(one, "1 in flight");
  check_nothing_lost(four, "4 in flight");
  CHECK(four.stats["frame_ms"].get<double>() < 0.9 * one.stats["frame_ms"].get<double>());
  // The instruction FIFO now holds more than one instruction at times (with one in flight never).
  std::uint64_t deeper_one = 0, deeper_four = 0;
  for (const auto& v : one.stats["voxel_processors"])
    for (std::size_t i = 2; i < v["instruction_fifo_occupancy"].size(); ++i)
      deeper_one += v["instruction_fifo_occupancy"][i].get<std::uint64_t>();
  for (const auto& v : four.stats["voxel_processors"])
    for (std::size_t i = 2; i < v["instruction_fifo_occupancy"].size(); ++i)
      deeper_four += v["instruction_fifo_occupancy"][i].get<std::uint64_t>();
  CHECK(deeper_one == 0);
  CHECK(deeper_four > 0);
  // The DSP's work is the same software's: the same records shaded, the same messages.
  CHECK(sum(one.stats["dsps"], "records_read") == sum(four.stats["dsps"], "records_read"));
  CHECK(one.stats["messages"] == four.stats["messages"]);
}

TEST_CASE("decoupling: dsp.speed_factor k is a DSP of cycle_ns / k", "[decoupling]") {
  const simulation::RunResult a = run(kSmall, {"dsp.speed_factor=2", "dsp.rays_in_flight=3"});
  const simulation::RunResult b = run(kSmall, {"dsp.cycle_ns=25", "dsp.rays_in_flight=3"});
  CHECK(a.stats["frame_ms"] == b.stats["frame_ms"]);
  CHECK(a.stats["dsps"] == b.stats["dsps"]);
  CHECK(a.stats["dsp_effective_cycle_ns"] == 25.0);
  CHECK(a.stats["cost_usd"] == b.stats["cost_usd"]);  // priced as the part it is (docs/cost.md)
  const simulation::RunResult c = run(kSmall, {});
  CHECK(a.stats["frame_ms"].get<double>() < c.stats["frame_ms"].get<double>());
}

TEST_CASE("decoupling: interrupts spare the polls and cost their service", "[decoupling]") {
  // A DSP 16 times the C40, which waits for its records (the C40 itself, its counted dispatch
  // loop included, reads them slower than small_test's voxel processors write them).
  const std::vector<std::string> fast{"dsp.rays_in_flight=2", "dsp.speed_factor=16"};
  auto with = [&](std::vector<std::string> more) {
    more.insert(more.begin(), fast.begin(), fast.end());
    return run(kSmall, more);
  };
  // The estimated table: without a service cost an interrupt sees the record no later than the next poll would.
  const simulation::RunResult p = with({"dsp.cost_model=\"estimated\""});
  const simulation::RunResult i = with({"dsp.cost_model=\"estimated\"", "dsp.result_reading=\"interrupt\""});
  const simulation::RunResult i0 =
      with({"dsp.cost_model=\"estimated\"", "dsp.result_reading=\"interrupt\"", "dsp.interrupt_cycles=0"});
  std::uint64_t interrupts = 0;
  for (const auto& d : i.stats["dsps"]) interrupts += d["interrupts"].get<std::uint64_t>();
  CHECK(interrupts > 0);
  CHECK(i0.stats["frame_ms"].get<double>() <= p.stats["frame_ms"].get<double>() * 1.001);
  CHECK(i.stats["frame_ms"].get<double>() > i0.stats["frame_ms"].get<double>());
  // Counted: interrupt.asm's handler and wait are charged, and the response's estimate adds to them.
  const simulation::RunResult c = with({"dsp.result_reading=\"interrupt\""});
  const simulation::RunResult c0 = with({"dsp.result_reading=\"interrupt\"", "dsp.interrupt_latency_cycles=0"});
  std::uint64_t waits = 0, wait_cycles = 0;
  for (const auto& d : c0.stats["dsps"]) {
    REQUIRE(d["routines"].contains("interrupt"));
    const auto& paths = d["routines"]["interrupt"]["paths"];
    if (!paths.contains("wait")) continue;  // a DSP that never waited
    waits += paths["wait"]["calls"].get<std::uint64_t>();
    wait_cycles += paths["wait"]["cycles"].get<std::uint64_t>();
  }
  CHECK(waits > 0);
  CHECK(wait_cycles == 13 * waits);  // RETSLT 4, IDLE 1, RETIU 4, BR 4 (docs/c40.md)
  CHECK(c.stats["frame_ms"].get<double>() > c0.stats["frame_ms"].get<double>());
}

TEST_CASE("decoupling: DMA, counted: dma.asm's paths per record instead of the estimate", "[decoupling]") {
  // A DSP 16 times the C40, so that it waits for its records (as the interrupt test above).
  const std::vector<std::string> base{"dsp.rays_in_flight=2", "dsp.speed_factor=16", "dsp.result_reading=\"dma\""};
  const simulation::RunResult c = run(kSmall, base);
  std::vector<std::string> big = base;
  big.push_back("dsp.dma_record_cycles=1000");  // the estimated model's key: no effect when counted
  const simulation::RunResult c1000 = run(kSmall, big);
  CHECK(c.stats["frame_ms"].get<double>() == c1000.stats["frame_ms"].get<double>());
  std::uint64_t records = 0, calls[3] = {0, 0, 0}, cycles[3] = {0, 0, 0}, setups = 0, setup_cycles = 0, responses = 0;
  const char* names[3] = {"dropped", "end_of_segment", "point"};
  // By hand (dma.asm's test): dropped 28, end of segment 30, point 75 with RETS, each + 4 for the CALL;
  // the set-up 10 + 4 once a frame.
  const std::uint64_t per[3] = {32, 34, 79};
  for (const auto& d : c.stats["dsps"]) {
    records += d["records_read"].get<std::uint64_t>();
    REQUIRE(d["routines"].contains("dma"));
    const auto& paths = d["routines"]["dma"]["paths"];
    for (int k = 0; k < 3; ++k)
      if (paths.contains(names[k])) {
        calls[k] += paths[names[k]]["calls"].get<std::uint64_t>();
        cycles[k] += paths[names[k]]["cycles"].get<std::uint64_t>();
      }
    CHECK_FALSE(paths.contains("record"));  // the estimate's path is not charged
    setups += paths["setup"]["calls"].get<std::uint64_t>();
    setup_cycles += paths["setup"]["cycles"].get<std::uint64_t>();
    responses += d["routines"]["interrupt"]["paths"]["response"]["calls"].get<std::uint64_t>();
    CHECK_FALSE(d["routines"].contains("read_record"));  // the decode is dma.asm's
  }
  CHECK(records > 0);
  CHECK(calls[0] + calls[1] + calls[2] == records);
  CHECK(calls[1] > 0);
  CHECK(calls[2] > 0);
  for (int k = 0; k < 3; ++k) CHECK(cycles[k] == per[k] * calls[k]);
  CHECK(setups == c.stats["dsps"].size());
  CHECK(setup_cycles == 14 * setups);
  CHECK(responses == records);  // the channel's interrupt, once a record
  // Estimated: dsp.dma_record_cycles per record, as before.
  std::vector<std::string> est = base;
  est.push_back("dsp.cost_model=\"estimated\"");
  const simulation::RunResult e = run(kSmall, est);
  std::uint64_t e_records = 0, e_calls = 0, e_cycles = 0;
  for (const auto& d : e.stats["dsps"]) {
    e_records += d["records_read"].get<std::uint64_t>();
    e_calls += d["routines"]["dma"]["paths"]["record"]["calls"].get<std::uint64_t>();
    e_cycles += d["routines"]["dma"]["paths"]["record"]["cycles"].get<std::uint64_t>();
  }
  CHECK(e_calls == e_records);
  CHECK(e_cycles == 4 * e_calls);
}

TEST_CASE("decoupling: what bounds the frame, per component", "[decoupling]") {
  const simulation::RunResult r = run(kSmall, {"dsp.rays_in_flight=2"});
  const ordered_json& b = r.stats["bounds"];
  const double frame = r.stats["frame_ms"].get<double>();
  for (const char* c : {"dsp", "voxel_processor", "link_direction", "bus", "frame_buffer"}) {
    INFO(c);
    REQUIRE(b.contains(std::string(c) + "_ms"));
    CHECK(b[std::string(c) + "_ms"].get<double>() <= frame);  // no component is busier than the frame is long
    CHECK(b[std::string(c) + "_fraction"].get<double>() == Approx(b[std::string(c) + "_ms"].get<double>() / frame).epsilon(1e-5));
  }
  CHECK(b["dsp_ms"] == r.stats["busiest_dsp_work_ms"]);
  CHECK(b["voxel_processor_ms"] == r.stats["busiest_voxel_processor_ms"]);
  CHECK(b["link_direction_ms"] == r.stats["busiest_link_ms"]);
  CHECK(b["bus_ms"] == r.stats["bus_ms"]);
}

TEST_CASE("decoupling: scenarios/vp_bound.json is bounded by the voxel processors, as its name says", "[decoupling]") {
  // Its DSPs, their register accesses and links are fast enough; with the register accesses at
  // one voxel-processor clock (25 ns) the counted software's accesses make the DSPs bound it.
  const std::string file = DIV2A_SOURCE_DIR "/scenarios/vp_bound.json";
  const simulation::RunResult r = run(file, {});
  CHECK(r.ok());
  CHECK(r.stats["bound_by"] == "the voxel processors");
  CHECK(run(file, {"dsp.port_access_ns=25"}).stats["bound_by"] == "the ray tracing processors (DSPs)");
}

TEST_CASE("decoupling: with several instructions waiting, structural hazards still do not occur", "[decoupling]") {
  // With one instruction in flight structural_hazard stays 0 trivially. With eight in
  // flight and a fast DSP the instruction FIFO holds several instructions, yet none waits while
  // stage 1 is free: the reservation tables reduce to "stage 1 free" (docs/scheduler.md), and the
  // next instruction starts in the first such cycle. The cycles it waits are its predecessor's
  // (issuing, within_instruction), not the hazard's.
  const simulation::RunResult r = run(kSmall, {"dsp.rays_in_flight=8", "dsp.speed_factor=16"});
  check_nothing_lost(r, "8 in flight");
  std::uint64_t hazard = 0, waiting_behind = 0;
  for (const auto& v : r.stats["voxel_processors"]) {
    hazard += v["cycles_by_cause"]["structural_hazard"].get<std::uint64_t>();
    for (std::size_t i = 1; i < v["instruction_fifo_occupancy"].size(); ++i)
      waiting_behind += v["instruction_fifo_occupancy"][i].get<std::uint64_t>();
  }
  CHECK(waiting_behind > 0);  // instructions did wait in the FIFO
  CHECK(hazard == 0);
}

TEST_CASE("sequence: frames of a rotation on the machine loaded once, each the golden renderer's", "[decoupling][sequence]") {
  const simulation::RunResult one = run(kSmall, {"view.pixels=24", "dsp.rays_in_flight=3"});
  const simulation::RunResult seq =
      run(kSmall, {"view.pixels=24", "dsp.rays_in_flight=3", "sequence.frames=3", "sequence.azimuth_step_deg=40"});
  check_nothing_lost(seq, "sequence");
  const ordered_json& q = seq.stats["sequence"];
  REQUIRE(q["frames"] == 3);
  REQUIRE(q["per_frame"].size() == 3u);
  CHECK(q["all_bit_identical"].get<bool>());
  // Frame 0 is the run's frame, the same as without a sequence.
  CHECK(q["per_frame"][0]["frame_ms"] == one.stats["frame_ms"]);
  CHECK(seq.stats["frame_ms"] == one.stats["frame_ms"]);
  double total = 0;
  for (int n = 0; n < 3; ++n) {
    const auto& f = q["per_frame"][static_cast<std::size_t>(n)];
    INFO("frame " << n);
    CHECK(f["azimuth_deg"].get<double>() == Approx(30.0 + 40.0 * n));
    CHECK(f["bit_identical_to_golden"].get<bool>());
    CHECK(f["each_pixel_once"].get<bool>());
    total += f["frame_ms"].get<double>();
  }
  CHECK(q["frames_per_second"].get<double>() == Approx(3e3 / total).epsilon(1e-5));
  CHECK(q["frame_ms"]["min"].get<double>() <= q["frame_ms"]["mean"].get<double>());
  CHECK(q["frame_ms"]["mean"].get<double>() <= q["frame_ms"]["max"].get<double>());
  // The views differ, so the frames do: another image, other rays.
  CHECK(q["per_frame"][1]["rays_started"] != q["per_frame"][0]["rays_started"]);
}

TEST_CASE("sequence: a frame repeated is the same frame (nothing carried from one frame to the next)", "[decoupling][sequence]") {
  for (const char* k : {"1", "4"}) {
    // The estimated DSP table's timing: with the counted cycles the frames agree to 6 digits, not to
    // the picosecond (requests meeting on the bus at one instant, ordered by the quantum's sync
    // points, whose phase differs from frame to frame: docs/machine.md, "The quantum").
    const simulation::RunResult seq = run(kSmall, {"view.pixels=24", std::string("dsp.rays_in_flight=") + k, "sequence.frames=3",
                                                   "sequence.azimuth_step_deg=0", "dsp.cost_model=\"estimated\""});
    check_nothing_lost(seq, std::string(k) + " in flight");
    const ordered_json& q = seq.stats["sequence"];
    for (std::size_t n = 1; n < 3; ++n) {
      INFO(k << " in flight, frame " << n);
      for (const char* key : {"frame_ms", "bound_by", "bounds", "rays_started", "messages"})
        CHECK(q["per_frame"][n][key] == q["per_frame"][0][key]);
    }
    CHECK(q["frame_ms"]["stddev"].get<double>() == 0.0);
  }
}

TEST_CASE("sequence: the keys' rules", "[decoupling][sequence]") {
  CHECK_THROWS_WITH(scenario::load(kSmall, {"sequence.frames=0"}), Catch::Contains("sequence.frames: must be from 1 to 360"));
  CHECK_THROWS_WITH(scenario::load(kSmall, {"sequence.frames=3", "sequence.elevation_step_deg=40"}),
                    Catch::Contains("sequence.elevation_step_deg: must keep the last frame's elevation from -90 to 90"));
  // Refused by the loader, so that div2a validate and a sweep refuse it before anything runs.
  CHECK_THROWS_WITH(scenario::load(kSmall, {"sequence.frames=2", "faults.misroute.processor=1"}),
                    Catch::Contains("sequence.frames: must be 1 with a fault injected"));
}
