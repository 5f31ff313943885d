// Instruction semantics of the golden voxel processor (3.8): stores and reads, the lookup table,
// resampling, gradients, search and trace.
#include <catch2/catch.hpp>

#include <algorithm>
#include <random>

#include "golden/addressing.hpp"
#include "golden/voxel_processor_golden.hpp"
#include "volume/generators.hpp"

using namespace div2a;
using namespace golden;

namespace {
VoxelProcessorConfig cfg(int clen, int p, int ilv) {
  VoxelProcessorConfig c;
  c.clen = clen;
  c.p = p;
  c.ilv = ilv;
  return c;
}
Instruction make(Opcode op) {
  Instruction in;
  in.op = op;
  return in;
}
FixedPoint3 pt(double x, double y, double z) {
  return {static_cast<FixedCoord>(std::lround(x * kCoordOne)), static_cast<FixedCoord>(std::lround(y * kCoordOne)),
          static_cast<FixedCoord>(std::lround(z * kCoordOne))};
}
}  // namespace

TEST_CASE("store value, segment or both, then read at a grid point", "[golden]") {
  GoldenVoxelProcessor vp(cfg(64, 4, 1), 0);
  Instruction st = make(Opcode::StoreBoth);
  st.voxel = Voxel3{1, 2, 1};  // subcube (0,0,0): P0's own
  st.value = 1234;
  st.segment = 7;
  CHECK(vp.execute(st).empty());
  Instruction sv = make(Opcode::StoreValue);
  sv.voxel = st.voxel;
  sv.value = 99;
  sv.segment = 200;  // ignored by store value
  vp.execute(sv);
  Instruction ss = make(Opcode::StoreSegment);
  ss.voxel = Voxel3{3, 3, 3};
  ss.segment = 9;
  ss.value = 4000;  // ignored by store segment
  vp.execute(ss);
  Instruction rd = make(Opcode::ReadVoxel);
  rd.voxel = st.voxel;
  auto r = vp.execute(rd);
  REQUIRE(r.size() == 1);
  CHECK(r[0].value == 99);
  CHECK(r[0].segment == 7);
  CHECK(r[0].flags == 0);
  rd.voxel = Voxel3{3, 3, 3};
  r = vp.execute(rd);
  CHECK(r[0].value == 0);
  CHECK(r[0].segment == 9);
  // A voxel P0 does not hold: subcube (1,0,0) of P1, more than two voxels from any P0 subcube.
  rd.voxel = Voxel3{24, 8, 8};
  r = vp.execute(rd);
  CHECK(r[0].flags == kFlagError);
}

TEST_CASE("lookup table write and read, and the entry in resample records", "[golden]") {
  GoldenVoxelProcessor vp(cfg(64, 1, 1), 0);
  Instruction w = make(Opcode::LutWrite);
  w.lut_index = 7;
  w.lut = LutEntry{10, 20, 30, 40, 50};
  CHECK(vp.execute(w).empty());
  Instruction rl = make(Opcode::LutRead);
  rl.lut_index = 7;
  auto r = vp.execute(rl);
  REQUIRE(r.size() == 1);
  CHECK(r[0].lut == LutEntry{10, 20, 30, 40, 50});
  CHECK(r[0].segment == 7);
  rl.lut_index = 8;
  CHECK(vp.execute(rl)[0].lut == LutEntry{});

  // Nearest neighbour: the voxel at +1 along an axis once the weight reaches one half.
  Instruction st = make(Opcode::StoreBoth);
  st.voxel = Voxel3{11, 10, 10};
  st.segment = 7;
  st.value = 4000;
  vp.execute(st);
  Instruction rs = make(Opcode::Resample);
  rs.point = FixedPoint3{make_coord(10, 2048), make_coord(10, 2047), make_coord(10, 0)};
  r = vp.execute(rs);
  CHECK(r[0].segment == 7);
  CHECK(r[0].lut == LutEntry{10, 20, 30, 40, 50});
  // x: lerp(0, 4000, 1/2) = 2000; y: lerp(2000, 0, 2047/4096) = 2000 - 999.5.. -> 1000; z: weight 0.
  CHECK(r[0].value == 1000);
  rs.point.x = make_coord(10, 2047);
  r = vp.execute(rs);
  CHECK(r[0].segment == 0);
}

TEST_CASE("resample at a grid point returns the voxel, outside the stored region it errors", "[golden]") {
  const Volume vol = make_random_volume(64, 3);
  GoldenVoxelProcessor vp(cfg(64, 4, 1), 2);
  vp.load(vol);
  const Geometry& g = vp.geometry();
  Instruction rs = make(Opcode::Resample);
  long own = 0;
  for (int i = 0; i < 64; i += 3) {
    const Voxel3 v{i, (i * 7) % 64, (i * 13) % 64};
    rs.point = FixedPoint3{make_coord(v.x, 0), make_coord(v.y, 0), make_coord(v.z, 0)};
    const auto r = vp.execute(rs);
    if (in_own_subcube(g, 2, v)) {
      ++own;
      CHECK(r[0].value == vol.value_at(v));
      CHECK(r[0].segment == vol.segment_at(v));
      CHECK(r[0].flags == 0);
    }
  }
  CHECK(own > 0);
  // Subcube (0,0,0) belongs to P0; P2's nearest subcubes (2,0,0), (1,1,0), ... are 16 voxels away.
  rs.point = pt(3.5, 3.5, 3.5);
  const auto r = vp.execute(rs);
  CHECK(r[0].flags == kFlagError);
  CHECK(r[0].value == 0);
}

TEST_CASE("resample with gradient: a linear ramp, and the invalid flag at the shell's edge", "[golden]") {
  Volume ramp(64);
  for (int z = 0; z < 64; ++z)
    for (int y = 0; y < 64; ++y)
      for (int x = 0; x < 64; ++x) ramp.value[ramp.index(Voxel3{x, y, z})] = static_cast<VoxelValue>(10 * x + 20 * y + 30 * z);
  GoldenVoxelProcessor vp(cfg(64, 4, 1), 0);
  vp.load(ramp);
  Instruction in = make(Opcode::ResampleGradient);
  in.point = pt(5.25, 6.5, 7.75);  // subcube (0,0,0) of P0
  const auto r = vp.execute(in);
  REQUIRE(r.size() == 1);
  CHECK(r[0].flags == 0);
  CHECK(r[0].value == 10 * 5 + 20 * 6 + 30 * 7 + 3 + 10 + 23);  // 2.5 + 10 + 22.5, each rounded up
  const GradientDetail gd = vp.gradient(in.point);
  CHECK(gd.gradient.difference == std::array<std::int32_t, 3>{20, 40, 60});
  CHECK(r[0].length == 75);  // sqrt(400 + 1600 + 3600) = 74.83
  CHECK(r[0].normal == gd.gradient.normal);
  CHECK(gd.points[0] == pt(4.25, 6.5, 7.75));
  CHECK(gd.points[5] == pt(5.25, 6.5, 8.75));
  // P0's subcube (0,0,0): its shell reaches x = 17. A point at x = 17.5 (in P1's (1,0,0)) has its
  // octet at 17..18: not stored. At x = 16.5 the octet (16..17) is stored but the +x gradient
  // point's octet (17..18) is not: the value is valid and the gradient invalid.
  in.point = pt(16.5, 6.5, 7.75);
  auto g = vp.execute(in);
  CHECK(g[0].flags == kFlagGradientInvalid);
  CHECK(g[0].value == 10 * 16 + 5 + 20 * 6 + 10 + 30 * 7 + 23);
  CHECK(g[0].length == 0);
  in.point = pt(17.5, 6.5, 7.75);
  g = vp.execute(in);
  CHECK(g[0].flags == (kFlagError | kFlagGradientInvalid));
}

TEST_CASE("search: counts, stop reason and the point after a stop", "[golden][ray]") {
  const Volume vol = make_sphere_volume(64);
  for (const auto& c : {cfg(64, 1, 1), cfg(64, 2, 2), cfg(64, 4, 1)}) {
    for (int k = 0; k < c.p; ++k) {
      GoldenVoxelProcessor vp(c, k);
      vp.load(vol);
      Instruction th = make(Opcode::LoadThreshold);
      th.value = 2000;
      CHECK(vp.execute(th).empty());
      CHECK(vp.threshold() == 2000);
      std::mt19937 rng(static_cast<std::uint32_t>(17 + k));
      std::uniform_int_distribution<int> coord(0, 64 * kCoordOne - 1), d(-kCoordOne / 2, kCoordOne / 2);
      int exceeded = 0, ended = 0;
      for (int i = 0; i < 400; ++i) {
        Instruction s = make(Opcode::Search);
        s.point = FixedPoint3{coord(rng), coord(rng), coord(rng)};
        s.increment = FixedPoint3{d(rng), d(rng), d(rng)};
        const auto r = vp.execute(s);
        REQUIRE(r.size() == 1);
        const ResultRecord& end = r[0];
        REQUIRE((end.flags & kFlagEndOfSegment));
        const std::uint32_t n = vp.segment_length(s.point, s.increment);
        // Every point before the stop is at or below the threshold and inside the own subcubes.
        FixedPoint3 p = s.point;
        for (std::uint32_t j = 1; j < end.count; ++j, p = advance(p, s.increment)) {
          REQUIRE(in_own_subcube(vp.geometry(), k, integer_part(p)));
          REQUIRE(vp.resample(p).value <= 2000);
        }
        if (end.flags & kFlagThresholdExceeded) {
          ++exceeded;
          // The point after the stop is P0 + (m-1) d: its value exceeds and is reported.
          REQUIRE(end.count >= 1);
          REQUIRE(end.count <= n);
          REQUIRE(vp.resample(p).value > 2000);
          REQUIRE(end.value == vp.resample(p).value);
        } else {
          ++ended;
          REQUIRE(end.count == n);
          REQUIRE(!in_own_subcube(vp.geometry(), k, integer_part(n == 0 ? s.point : advance(p, s.increment))));
          REQUIRE(end.value == 0);
        }
      }
      CHECK(exceeded > 0);
      CHECK(ended > 0);
    }
  }
}

TEST_CASE("trace1 and trace2: one record per point, then the end record with n", "[golden][ray]") {
  const Volume vol = make_smooth_volume(64, 5);
  for (const auto& c : {cfg(64, 2, 1), cfg(64, 4, 2), cfg(64, 8, 1)}) {
    GoldenVoxelProcessor vp(c, 1);
    vp.load(vol);
    for (int s = 0; s < 256; ++s) {
      Instruction w = make(Opcode::LutWrite);
      w.lut_index = static_cast<std::uint8_t>(s);
      w.lut = LutEntry{static_cast<std::uint8_t>(s), 1, 2, 3, static_cast<std::uint8_t>(255 - s)};
      vp.execute(w);
    }
    std::mt19937 rng(23);
    std::uniform_int_distribution<int> coord(0, 64 * kCoordOne - 1), d(-kCoordOne / 2, kCoordOne / 2);
    int long_segments = 0;
    for (int i = 0; i < 300; ++i) {
      Instruction t = make(i % 2 ? Opcode::Trace1 : Opcode::Trace2);
      t.point = FixedPoint3{coord(rng), coord(rng), coord(rng)};
      t.increment = FixedPoint3{d(rng), d(rng), d(rng)};
      const auto r = vp.execute(t);
      const std::uint32_t n = vp.segment_length(t.point, t.increment);
      REQUIRE(r.size() == n + 1);
      REQUIRE(r.back().flags == kFlagEndOfSegment);
      REQUIRE(r.back().count == n);
      long_segments += n > 4;
      FixedPoint3 p = t.point;
      for (std::uint32_t j = 0; j < n; ++j, p = advance(p, t.increment)) {
        Instruction one = make(t.op == Opcode::Trace1 ? Opcode::ResampleGradient : Opcode::Resample);
        one.point = p;
        ResultRecord expected = vp.execute(one)[0];
        expected.count = static_cast<std::uint16_t>(j + 1);
        REQUIRE(r[j] == expected);
        REQUIRE(r[j].flags == 0);  // inside own subcubes every gradient is valid
      }
      // The segment ends exactly where the next point leaves the processor's subcubes.
      REQUIRE(!in_own_subcube(vp.geometry(), 1, integer_part(p)));
    }
    CHECK(long_segments > 10);
  }
}

TEST_CASE("a ray whose first point is not own ends at once and a zero increment hits the counter limit", "[golden][ray]") {
  GoldenVoxelProcessor vp(cfg(64, 4, 1), 0);
  Instruction t = make(Opcode::Trace2);
  t.point = pt(20.5, 1.5, 1.5);  // subcube (1,0,0): P1
  t.increment = pt(0.5, 0, 0);
  auto r = vp.execute(t);
  REQUIRE(r.size() == 1);
  CHECK(r[0].flags == kFlagEndOfSegment);
  CHECK(r[0].count == 0);
  t.point = pt(1.5, 1.5, 1.5);
  t.increment = FixedPoint3{};
  t.op = Opcode::Search;
  r = vp.execute(t);
  REQUIRE(r.size() == 1);
  CHECK(r[0].flags == (kFlagEndOfSegment | kFlagCountLimit));
  CHECK(r[0].count == kMaxSegmentPoints);
}

TEST_CASE("the processor number must exist", "[golden]") {
  CHECK_THROWS_AS(GoldenVoxelProcessor(cfg(64, 4, 1), 4), ConfigError);
  CHECK_THROWS_AS(GoldenVoxelProcessor(cfg(64, 4, 1), -1), ConfigError);
}

TEST_CASE("a value equal to the threshold does not exceed it and the reset threshold is never exceeded", "[golden][ray]") {
  Volume flat(64);
  std::fill(flat.value.begin(), flat.value.end(), static_cast<VoxelValue>(kValueMax));
  GoldenVoxelProcessor vp(cfg(64, 1, 1), 0);
  vp.load(flat);
  Instruction s = make(Opcode::Search);
  s.point = pt(1.25, 2.5, 3.75);
  s.increment = pt(0.5, 0.25, 0);
  auto r = vp.execute(s);  // threshold 4095 after reset: 4095 > 4095 is false
  CHECK(r[0].flags == kFlagEndOfSegment);
  CHECK(r[0].count == vp.segment_length(s.point, s.increment));
  Instruction th = make(Opcode::LoadThreshold);
  th.value = 4094;
  vp.execute(th);
  r = vp.execute(s);
  CHECK(r[0].flags == (kFlagEndOfSegment | kFlagThresholdExceeded));
  CHECK(r[0].count == 1);
  CHECK(r[0].value == 4095);
  CHECK(vp.execute(make(Opcode::Reset)).empty());
  CHECK(vp.threshold() == kValueMax);
  r = vp.execute(s);
  CHECK(r[0].flags == kFlagEndOfSegment);
}

TEST_CASE("stores outside the cube are no-ops and the zero border reads as zero", "[golden]") {
  const Volume vol = make_random_volume(64, 8);
  GoldenVoxelProcessor vp(cfg(64, 4, 1), 0);
  vp.load(vol);
  Instruction st = make(Opcode::StoreBoth);
  st.voxel = Voxel3{-1, 5, 5};  // in P0's shell, outside the cube
  st.value = 4000;
  st.segment = 99;
  vp.execute(st);
  Instruction rd = make(Opcode::ReadVoxel);
  rd.voxel = st.voxel;
  auto r = vp.execute(rd);
  CHECK(r[0].flags == 0);
  CHECK(r[0].value == 0);
  CHECK(r[0].segment == 0);
  rd.voxel = Voxel3{63, 4, 5};  // where a flat index of (-1, 5, 5) would land
  r = vp.execute(rd);
  CHECK(r[0].value == 0);  // P1's voxel: not stored at P0
  CHECK(r[0].flags == kFlagError);
  rd.voxel = Voxel3{0, 5, 5};
  CHECK(vp.execute(rd)[0].value == vol.value_at(rd.voxel));
}

TEST_CASE("operands are register values: 12-bit data and 23-bit points wrap", "[golden]") {
  const Volume vol = make_smooth_volume(64, 4);
  GoldenVoxelProcessor vp(cfg(64, 1, 1), 0);
  vp.load(vol);
  Instruction st = make(Opcode::StoreValue);
  st.voxel = Voxel3{3, 3, 3};
  st.value = 0x1ABC;  // bit 12 is not a value bit
  vp.execute(st);
  Instruction rd = make(Opcode::ReadVoxel);
  rd.voxel = Voxel3{3, 3, 3};
  CHECK(vp.execute(rd)[0].value == 0xABC);
  rd.voxel = Voxel3{3 + 2048, 3 - 4096, 3};  // 11-bit registers
  CHECK(vp.execute(rd)[0].value == 0xABC);
  Instruction a = make(Opcode::ResampleGradient), b = a;
  a.point = pt(5.5, 6.25, 7.125);
  b.point = a.point;
  b.point.x += 1 << kCoordBits;
  b.point.y -= 3 << kCoordBits;
  CHECK(vp.execute(a) == vp.execute(b));
}

TEST_CASE("trace2 with a zero increment stops at the counter limit after 65535 records", "[golden][ray]") {
  GoldenVoxelProcessor vp(cfg(64, 2, 1), 0);
  vp.load(make_sphere_volume(64));
  Instruction t = make(Opcode::Trace2);
  t.point = pt(30.5, 30.5, 4.5);  // subcube (1,1,0): P0
  const auto r = vp.execute(t);
  REQUIRE(r.size() == kMaxSegmentPoints + 1);
  CHECK(r[kMaxSegmentPoints - 1].count == kMaxSegmentPoints);
  CHECK(r.back().flags == (kFlagEndOfSegment | kFlagCountLimit));
  CHECK(r.back().count == kMaxSegmentPoints);
  t.op = Opcode::Trace1;
  const auto r1 = vp.execute(t);
  REQUIRE(r1.size() == kMaxSegmentPoints + 1);
  CHECK(r1.front().length == r1[1000].length);
}
