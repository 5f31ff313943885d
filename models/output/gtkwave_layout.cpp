#include "output/gtkwave_layout.hpp"

#include <fcntl.h>
#include <signal.h>
#include <spawn.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cerrno>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <stdexcept>

#include "common/process_group.hpp"

extern char** environ;

namespace div2a {

namespace {
// GTKWave's trace flags (its analyzer.h): what each "@" line of a save file sets.
constexpr std::uint32_t kHex = 0x2, kDec = 0x4, kBin = 0x8, kRightJustify = 0x20, kBlank = 0x200, kSigned = 0x400, kAscii = 0x800,
                        kCollapsed = 0x1000, kClosed = 0x400000, kGroupBegin = 0x800000, kGroupEnd = 0x1000000;
std::uint32_t flags_of(GtkwaveLayout::Format f) {
  switch (f) {
    case GtkwaveLayout::Format::Hex:
      return kRightJustify | kHex;
    case GtkwaveLayout::Format::Decimal:
      return kRightJustify | kDec;
    case GtkwaveLayout::Format::SignedDecimal:
      return kRightJustify | kDec | kSigned;
    case GtkwaveLayout::Format::Binary:
      return kRightJustify | kBin;
    case GtkwaveLayout::Format::Ascii:
      return kAscii;
  }
  return kRightJustify | kHex;
}
std::string base_name(const std::string& path) {
  const std::size_t slash = path.rfind('/');
  return slash == std::string::npos ? path : path.substr(slash + 1);
}
std::string stem(const std::string& path) {
  const std::size_t dot = path.rfind('.');
  const std::size_t slash = path.rfind('/');
  return dot == std::string::npos || (slash != std::string::npos && dot < slash) ? path : path.substr(0, dot);
}
}  // namespace

void GtkwaveLayout::begin_group(const std::string& name, bool closed) {
  lines_.push_back(Line{kGroupBegin | kBlank | (closed ? kClosed : 0u), "-" + name});
  open_groups_.emplace_back(name, closed);
}

void GtkwaveLayout::end_group() {
  if (open_groups_.empty()) throw std::logic_error("GtkwaveLayout: end_group without a group");
  const auto [name, closed] = open_groups_.back();
  open_groups_.pop_back();
  // The end of a closed group is itself hidden (collapsed) until the group is opened.
  lines_.push_back(Line{kGroupEnd | kBlank | (closed ? kClosed | kCollapsed : 0u), "-" + name});
}

void GtkwaveLayout::signal(const std::string& viewer_name, Format format) {
  lines_.push_back(Line{flags_of(format), viewer_name});
}

void GtkwaveLayout::field(const std::string& viewer_name, int vector_width, const std::string& alias, int lsb, int width,
                          Format format) {
  if (lsb < 0 || width < 1 || lsb + width > vector_width)
    throw std::logic_error("GtkwaveLayout: field " + alias + " is outside " + viewer_name);
  // GTKWave numbers a vector's bits from its most significant one: (0) is bit vector_width - 1.
  auto bit = [&](int b) { return "(" + std::to_string(vector_width - 1 - b) + ")" + viewer_name; };
  if (width == 1) {
    lines_.push_back(Line{flags_of(format), "+{" + alias + "} " + bit(lsb)});
    return;
  }
  std::string text = "#{" + alias + "}";
  for (int b = lsb + width - 1; b >= lsb; --b) text += " " + bit(b);  // most significant first
  lines_.push_back(Line{flags_of(format), text});
}

void GtkwaveLayout::write(const std::string& path, const std::string& dump_file) const {
  if (!open_groups_.empty()) throw std::logic_error("GtkwaveLayout: group " + open_groups_.back().first + " not ended");
  std::ostringstream o;
  o << "[*] div2a voxel processor waveform layout (docs/traces.md)\n";
  o << "[dumpfile] \"" << base_name(dump_file) << "\"\n";
  o << "[savefile] \"" << base_name(path) << "\"\n";
  o << "[timestart] " << start_ps_ << "\n";
  o << "[size] 1600 1000\n[pos] -1 -1\n";
  char zoom[64];
  std::snprintf(zoom, sizeof zoom, "*%.6f %lld", zoom_, static_cast<long long>(marker_ps_));
  o << zoom;
  for (int i = 0; i < 26; ++i) o << " -1";  // the named markers A..Z: none
  o << "\n[sst_width] 220\n[signals_width] 420\n[sst_expanded] 1\n[sst_vpaned_height] 300\n";
  std::uint32_t flags = ~0u;
  for (const Line& l : lines_) {
    if (l.flags != flags) {
      char at[16];
      std::snprintf(at, sizeof at, "@%x\n", l.flags);
      o << at;
      flags = l.flags;
    }
    o << l.text << "\n";
  }
  o << "[pattern_trace] 1\n[pattern_trace] 0\n";
  std::ofstream f(path);
  if (!f) throw std::runtime_error(path + ": cannot open for writing");
  f << o.str();
  if (!f.flush()) throw std::runtime_error(path + ": write failed");
}

std::string gtkwave_layout_path(const std::string& dump_path) {
  const std::string layout = stem(dump_path) + ".gtkw";
  return layout == dump_path ? dump_path + ".gtkw" : layout;  // never the dump itself
}
std::string fst_path_of(const std::string& vcd_path) { return stem(vcd_path) + ".fst"; }

bool vcd2fst_available() {
  const char* path = std::getenv("PATH");
  std::istringstream dirs(path ? path : "");
  std::string dir;
  while (std::getline(dirs, dir, ':'))
    if (!dir.empty() && ::access((dir + "/vcd2fst").c_str(), X_OK) == 0) return true;
  return false;
}

double vcd2fst_timeout_seconds(std::uint64_t vcd_bytes) { return 60.0 + static_cast<double>(vcd_bytes) / 5e6; }

std::uint64_t convert_vcd_to_fst(const std::string& vcd_path, double timeout_s) {
  const std::string fst = fst_path_of(vcd_path);
  std::error_code size_ec;
  if (timeout_s <= 0) timeout_s = vcd2fst_timeout_seconds(std::filesystem::file_size(vcd_path, size_ec));
  // vcd2fst VCD FST, its chatter to /dev/null; spawned without a shell, so no path is quoted.
  posix_spawn_file_actions_t io;
  posix_spawn_file_actions_init(&io);
  posix_spawn_file_actions_addopen(&io, 1, "/dev/null", O_WRONLY, 0);
  posix_spawn_file_actions_addopen(&io, 2, "/dev/null", O_WRONLY, 0);
  std::string a0 = "vcd2fst", a1 = vcd_path, a2 = fst;
  char* argv[] = {a0.data(), a1.data(), a2.data(), nullptr};
  const OwnProcessGroup group;  // a timeout kills what it started too
  pid_t pid = 0;
  const int e = posix_spawnp(&pid, "vcd2fst", &io, group.get(), argv, environ);
  posix_spawn_file_actions_destroy(&io);
  if (e != 0)
    throw std::runtime_error(vcd_path +
                             ": cannot run vcd2fst for trace.format \"fst\" (GTKWave's converter; "
                             "scripts/setup.sh installs Debian's gtkwave)");
  int status = 0;
  // A converter that never ends (a hung NFS, a broken build) is killed, said in one line.
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::duration<double>(timeout_s);
  for (;;) {
    const pid_t w = ::waitpid(pid, &status, WNOHANG);
    if (w == pid) break;
    if (w < 0 && errno != EINTR) throw std::runtime_error(vcd_path + ": vcd2fst: cannot wait for it");
    if (w == 0 && std::chrono::steady_clock::now() > deadline) {
      ::kill(-pid, SIGKILL);
      while (::waitpid(pid, &status, 0) < 0 && errno == EINTR) {
      }
      std::error_code rm;
      std::filesystem::remove(fst, rm);  // nothing half-written left
      char t[32];
      std::snprintf(t, sizeof t, "%g", timeout_s);
      throw std::runtime_error(vcd_path + ": vcd2fst did not finish within " + t + " s (killed) for trace.format \"fst\"");
    }
    ::usleep(5000);
  }
  std::error_code ec;
  const std::uintmax_t bytes = std::filesystem::file_size(fst, ec);
  if (!WIFEXITED(status) || WEXITSTATUS(status) != 0 || ec || bytes == 0)
    throw std::runtime_error(vcd_path + ": vcd2fst failed to write " + fst);
  std::filesystem::remove(vcd_path);
  // The save file beside the dump now names the FST.
  const std::string layout = gtkwave_layout_path(vcd_path);
  std::ifstream in(layout);
  if (in) {
    std::ostringstream text;
    std::string line;
    const std::string key = "[dumpfile] ";
    while (std::getline(in, line)) text << (line.rfind(key, 0) == 0 ? key + "\"" + base_name(fst) + "\"" : line) << "\n";
    in.close();
    std::ofstream out(layout);
    out << text.str();
    if (!out.flush()) throw std::runtime_error(layout + ": write failed");
  }
  return static_cast<std::uint64_t>(bytes);
}

}  // namespace div2a
