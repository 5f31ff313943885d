// The energy of a real loading and frame (models/cost/energy_model.cpp, docs/cost.md, "Energy"):
// every energy term a run reports, recomputed here from the run's own action counts (the banks'
// reads and writes, the voxel processors' cycles, the DSPs' busy times, the link crossings, the
// bus transfers, the final values) times the per-action figures of docs/cost.md and the defaults
// of docs/scenario-keys.md (section "parts"), written out below as numbers. The unit test of
// energy() (test_cost.cpp) feeds it made-up counts; this one checks that a frame's real counts
// reach it as docs/cost.md says, and that the figures a run uses are the documented ones.
#include <catch2/catch.hpp>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <string>
#include <vector>

#include "golden/addressing.hpp"
#include "scenario/scenario.hpp"
#include "simulation/simulation.hpp"

using namespace div2a;

namespace {

// The documented figures (docs/cost.md and docs/scenario-keys.md, section "parts"), not the
// model's constants: a change of a default must change the documentation and this test with it.
constexpr double kSupplyV = 5.0;                                 // parts.sram.supply_v (AS7C256, CY7C106 data sheets)
constexpr double kStandbyMa = 2.0;                               // parts.sram.standby_ma (AS7C256 CMOS standby)
constexpr double kGrade20nsMa = 100.0;                           // AS7C256 selection guide: the 20 ns grade's operating current
constexpr int kWordBits = 20;                                    // 3.3: a bank word is a 12-bit value and an 8-bit segment
constexpr int kPartWidth = 4;                                    // parts.sram.part_width: 256K x 4 parts
constexpr std::uint32_t kPartDepth = 262144;                     // parts.sram.part_depth
constexpr double kAgMm2 = 135, kViMm2 = 150, kSiMm2 = 80;        // parts.chip.*_mm2 (3.8, 3.5, 3.6)
constexpr int kIoPerPowerPair = 20;                              // 3.2: one pair of power pins per 20 I/O pins
constexpr double kPadPitchMm = 0.170, kCornerMm = 0.15;          // 3.2's pad pitch; parts.chip.corner_mm
constexpr double kIssuingNjPerMm2 = 0.25, kIdleNjPerMm2 = 0.05;  // parts.chip.issuing_nj_per_mm2, idle_nj_per_mm2
constexpr double kDspBusyNj = 75, kDspIdleNj = 25;               // parts.dsp.busy_nj_per_cycle, idle_nj_per_cycle
constexpr double kLinkNjPerByte = 4, kBusNjPerWord = 40, kFrameBufferNjPerWrite = 50;  // parts.link, .bus, .frame_buffer
constexpr int kMessageBytes = 48;                 // docs/machine.md: a ray message is 12 words
constexpr int kFinalValueBytes = 20;              // docs/machine.md: a final value is 5 words
constexpr double kBoardW = 1.0, kCentralW = 3.0;  // parts.board.static_w, parts.central.static_w (one board each)

// The machine's timing the figures above are worked out for, set rather than left to defaults
// (20 ns SRAM: the AS7C256 grade above).
constexpr int kClockNs = 25, kSramNs = 20, kDspCycleNs = 50, kBusWidthBytes = 4;

// A custom chip's die by 3.2's rules (docs/cost.md, "Custom chips"): the larger of its core and
// the square its package pins need around the edge.
double die_mm2(int signal_pins, double core_mm2) {
  const int pins = signal_pins + 2 * ((signal_pins + kIoPerPowerPair - 1) / kIoPerPowerPair);
  const double side = pins / 4.0 * kPadPitchMm + 2 * kCornerMm;
  return std::max(core_mm2, side * side);
}

struct Want {
  std::string component, action;
  double count, nj_each;
};

}  // namespace

TEST_CASE("energy: a real loading and frame: every term is the run's own counts times the documented figures",
          "[cost][energy][simulation]") {
  const scenario::Scenario sc =
      scenario::load(DIV2A_SOURCE_DIR "/scenarios/small_test.json",
                     {"view.pixels=20", "voxel_processor.clock_period_ns=" + std::to_string(kClockNs),
                      "voxel_processor.sram_access_ns=" + std::to_string(kSramNs), "dsp.cycle_ns=" + std::to_string(kDspCycleNs),
                      "dsp.speed_factor=1", "bus.width_bytes=" + std::to_string(kBusWidthBytes)});
  // Every bank's accesses since its construction, the loading's stores included: what the banks
  // themselves counted, read after the frame.
  std::vector<std::uint64_t> reads, writes;
  simulation::RunOptions o;
  o.inspect = [&](const machine::Div2aMachine& m) {
    for (int i = 0; i < m.geometry().p; ++i)
      for (int b = 0; b < kBankCount; ++b) {
        const vp::SramBank& bank = m.image_processor(i).voxel_processor.bank(b);
        reads.push_back(bank.reads());
        writes.push_back(bank.writes());
      }
  };
  const simulation::RunResult r = simulation::run(sc, o);
  REQUIRE(r.ok());
  REQUIRE(r.frame.complete);
  const Geometry& g = r.geometry;
  const int p = g.p;
  REQUIRE(reads.size() == static_cast<std::size_t>(p * kBankCount));

  // The loading stores every voxel a processor keeps once, into the bank the golden addressing
  // names, and reads nothing; the frame stores nothing. So each bank's writes are its share of the
  // volume, and docs/cost.md's frame counts are the reads and none of the writes.
  std::vector<std::uint64_t> loading_writes(static_cast<std::size_t>(p * kBankCount), 0);
  for (int i = 0; i < p; ++i)
    for (int z = 0; z < g.clen; ++z)
      for (int y = 0; y < g.clen; ++y)
        for (int x = 0; x < g.clen; ++x)
          if (const auto at = golden::locate(g, i, Voxel3{x, y, z}))
            ++loading_writes[static_cast<std::size_t>(i * kBankCount + at->bank)];
  std::uint64_t frame_reads = 0, frame_writes = 0;
  for (std::size_t k = 0; k < writes.size(); ++k) {
    INFO("processor " << k / kBankCount << " bank " << k % kBankCount);
    CHECK(writes[k] == loading_writes[k]);
    frame_reads += reads[k];
    frame_writes += writes[k] - std::min(writes[k], loading_writes[k]);  // what the frame stored (none)
  }
  CHECK(r.activity.sram_reads == frame_reads);
  CHECK(r.activity.sram_writes == frame_writes);
  CHECK(frame_reads > 0);
  // So a frame's write term is always 0 parts times its energy: its energy per part is checked
  // below all the same (nj_each), the one place a run shows it.

  // The other counts, from the frame's statistics.
  std::uint64_t issuing = 0, cycles = 0;
  for (const auto& v : r.frame.vp) {
    issuing += v.issuing;
    cycles += v.cycles();
  }
  const double frame_s = r.frame.frame_time.to_seconds(), frame_ms = frame_s * 1e3;
  double dsp_busy = 0, dsp_idle = 0;  // cycles: busy_ms (work and polls) and the rest of the frame
  for (const auto& d : r.stats["dsps"]) {
    const double busy_ms = d["busy_ms"].get<double>();
    dsp_busy += busy_ms * 1e6 / kDspCycleNs;
    dsp_idle += std::max(0.0, frame_ms - busy_ms) * 1e6 / kDspCycleNs;  // busy_ms is rounded: never below 0
  }
  std::uint64_t crossings = 0;  // messages taken by every link direction: one 48-byte crossing each
  for (const auto& l : r.stats["links"])
    for (const auto& d : l["directions"]) crossings += d["messages"].get<std::uint64_t>();
  CHECK(crossings == r.frame.hops);
  const std::uint64_t bus_transfers = r.stats["bus"]["transfers"].get<std::uint64_t>();
  const double words_per_transfer = std::ceil(static_cast<double>(kFinalValueBytes) / kBusWidthBytes);

  // The per-action energies. An SRAM part access: V x (operating - standby) mA x the clock (pJ).
  const double parts_per_access = std::ceil(static_cast<double>(kWordBits) / kPartWidth);
  const double sram_nj = kSupplyV * (kGrade20nsMa - kStandbyMa) * kClockNs * 1e-3;  // 12.25 nJ
  const auto& chips = r.stats["parts"]["custom_chips"];
  REQUIRE(chips.size() == 3);  // AG, VI, SI in the pin report's order
  const double chip_mm2 = die_mm2(chips[0]["signal_pins"].get<int>(), kAgMm2) +
                          die_mm2(chips[1]["signal_pins"].get<int>(), kViMm2) +
                          die_mm2(chips[2]["signal_pins"].get<int>(), kSiMm2);

  const std::vector<Want> want = {
      {"SRAM", "part read", static_cast<double>(frame_reads) * parts_per_access, sram_nj},
      {"SRAM", "part write", static_cast<double>(frame_writes) * parts_per_access, sram_nj},
      {"voxel processor chips", "issuing cycle", static_cast<double>(issuing), chip_mm2 * kIssuingNjPerMm2},
      {"voxel processor chips", "idle cycle", static_cast<double>(cycles - issuing), chip_mm2 * kIdleNjPerMm2},
      {"DSP", "busy cycle", dsp_busy, kDspBusyNj},
      {"DSP", "idle cycle", dsp_idle, kDspIdleNj},
      {"ring links", "byte", static_cast<double>(crossings * kMessageBytes), kLinkNjPerByte},
      {"central bus", "word", static_cast<double>(bus_transfers) * words_per_transfer, kBusNjPerWord},
      {"frame buffer", "write", static_cast<double>(r.frame.rays_finished), kFrameBufferNjPerWrite},
  };
  const auto& actions = r.stats["energy"]["actions"];
  REQUIRE(r.energy.actions.size() == want.size());
  REQUIRE(actions.size() == want.size());
  double dynamic_mj = 0;
  for (std::size_t i = 0; i < want.size(); ++i) {
    const Want& w = want[i];
    const double mj = w.count * w.nj_each * 1e-6;
    dynamic_mj += mj;
    INFO(w.component << " " << w.action << ": count " << w.count << ", " << w.nj_each << " nJ each");
    const cost::ActionEnergy& e = r.energy.actions[i];
    CHECK(e.component == w.component);
    CHECK(e.action == w.action);
    CHECK(e.count == Approx(w.count).epsilon(1e-12));
    CHECK(e.nj_each == Approx(w.nj_each).epsilon(1e-12));
    CHECK(e.mj == Approx(mj).epsilon(1e-12));
    // stats.json: the same, to its 6 significant digits.
    CHECK(actions[i]["count"].get<double>() == Approx(w.count).epsilon(1e-5));
    CHECK(actions[i]["nj_each"].get<double>() == Approx(w.nj_each).epsilon(1e-5));
    CHECK(actions[i]["mj"].get<double>() == Approx(mj).epsilon(1e-5));
  }

  // Static power over the frame: every SRAM part's standby, the boards, the central processor.
  const double sram_parts =
      static_cast<double>(p) * kBankCount * std::ceil(static_cast<double>(g.bank_depth) / kPartDepth) * parts_per_access;
  const double static_mj = (sram_parts * kSupplyV * kStandbyMa * 1e-3 + p * kBoardW + kCentralW) * frame_s * 1e3;
  CHECK(r.energy.dynamic_mj == Approx(dynamic_mj).epsilon(1e-12));
  CHECK(r.energy.static_mj == Approx(static_mj).epsilon(1e-12));
  CHECK(r.energy.total_mj == Approx(dynamic_mj + static_mj).epsilon(1e-12));
  CHECK(r.stats["energy"]["dynamic_mj"].get<double>() == Approx(dynamic_mj).epsilon(1e-5));
  CHECK(r.stats["energy"]["static_mj"].get<double>() == Approx(static_mj).epsilon(1e-5));
  CHECK(r.stats["energy_per_frame_mj"].get<double>() == Approx(dynamic_mj + static_mj).epsilon(1e-5));
  CHECK(r.stats["average_power_w"].get<double>() == Approx((dynamic_mj + static_mj) * 1e-3 / frame_s).epsilon(1e-5));
}
