// The frame's files on a full disk (models/output/image_io, models/simulation/result_directory):
// each writer gives one line naming the file and the cause, and leaves neither the file nor its
// staging copy. The disk is /dev/full (every write fails with ENOSPC), reached through a symbolic
// link where the writer stages its file.
#include <catch2/catch.hpp>

#include <unistd.h>

#include <filesystem>
#include <functional>
#include <stdexcept>
#include <string>

#include "golden/golden_renderer.hpp"
#include "output/image_io.hpp"
#include "simulation/result_directory.hpp"
#include "testbench/temp_files.hpp"
#include "volume/generators.hpp"

using namespace div2a;
namespace fs = std::filesystem;

namespace {
// What `write` throws when the file it stages, `path`.part, is on a full disk.
std::string full_disk_error(const fs::path& path, const std::function<void(const std::string&)>& write) {
  fs::create_symlink("/dev/full", path.string() + ".part");
  try {
    write(path.string());
  } catch (const std::runtime_error& e) {
    return e.what();
  }
  return "(nothing thrown)";
}
}  // namespace

TEST_CASE("output: a full disk under frame.exr, frame.png or stats.json is one line with its cause, and no file is left",
          "[output]") {
  REQUIRE(fs::exists("/dev/full"));
  testbench::TempDir t("div2a_full");
  render::RenderParams rp;
  rp.view.width = rp.view.height = 64;  // more than a stdio buffer's worth of PNG
  rp.lut = render::default_lut();
  const Image img = golden::render(make_head_phantom(32), rp);
  const std::string nospace = "No space left on device";
  const fs::path exr = t.path / "frame.exr", png = t.path / "frame.png", stats = t.path / "stats.json";

  const std::string e1 = full_disk_error(exr, [&](const std::string& p) { write_exr(p, img); });
  const std::string e2 = full_disk_error(png, [&](const std::string& p) { write_png(p, img); });
  const std::string e3 =
      full_disk_error(stats, [&](const std::string& p) { simulation::write_text_file(p, std::string(100000, ' ')); });
  for (const std::string& e : {e1, e2, e3}) {
    INFO(e);
    CHECK(e.find('\n') == std::string::npos);
    CHECK(e.find(nospace) != std::string::npos);
  }
  CHECK(e1.rfind(exr.string() + ": cannot write", 0) == 0);
  CHECK(e2.rfind(png.string() + ": cannot write", 0) == 0);
  CHECK(e3.rfind(stats.string() + ": cannot write", 0) == 0);
  for (const fs::path& p : {exr, png, stats}) {
    CHECK_FALSE(fs::exists(fs::symlink_status(p)));
    CHECK_FALSE(fs::exists(fs::symlink_status(p.string() + ".part")));
  }
}
