#include "output/vcd_writer.hpp"

#include <cerrno>
#include <cstring>
#include <stdexcept>

namespace div2a {

VcdWriter::VcdWriter(const std::string& path, const std::string& top_scope, const std::string& time_origin) : path_(path) {
  if (!path.empty()) {
    file_ = std::fopen(path.c_str(), "w");
    if (!file_) throw std::runtime_error(path + ": cannot open for writing");
  }
  // A fixed date: the same scenario gives the same file (and vcd2fst copies it into the FST's
  // header, which would otherwise hold the time of the conversion).
  const std::string head =
      "$date none: the same scenario gives the same file $end\n$version div2a voxel processor model $end\n"
      "$timescale 1ps $end\n"
      // The origin in the file itself (docs/traces.md, "One time axis"), in the header's comment.
      "$comment time 0 is " +
      time_origin + " $end\n";
  write(head.data(), head.size());
  begin_scope(top_scope);
}

VcdWriter::~VcdWriter() {
  try {
    close();
  } catch (const std::exception&) {  // an unwinding run: its own error is the one to report
  }
}

void VcdWriter::begin_scope(const std::string& name) {
  scopes_.push_back(name);
  const std::string s = "$scope module " + name + " $end\n";
  write(s.data(), s.size());
}
void VcdWriter::end_scope() {
  scopes_.pop_back();
  static const std::string s = "$upscope $end\n";
  write(s.data(), s.size());
}

int VcdWriter::add(const std::string& name, int width) {
  if (width < 1 || width > 64) throw std::logic_error(path_ + ": " + name + ": a VCD variable is 1 to 64 bits wide here");
  // Identifiers from the printable range '!'..'~', shortest first.
  std::string id;
  int n = static_cast<int>(vars_.size());
  do {
    id.push_back(static_cast<char>('!' + n % 94));
    n /= 94;
  } while (n > 0);
  std::string path;
  for (const std::string& s : scopes_) path += s + ".";
  const std::uint64_t mask = width == 64 ? ~0ull : (1ull << width) - 1;
  vars_.push_back(Var{id, path + name, width, mask, 0, false});
  const std::string s = "$var wire " + std::to_string(width) + " " + id + " " + name + " $end\n";
  write(s.data(), s.size());
  return static_cast<int>(vars_.size()) - 1;
}

std::string VcdWriter::viewer_name(int handle) const {
  const Var& v = vars_[static_cast<std::size_t>(handle)];
  return v.width == 1 ? v.path : v.path + "[" + std::to_string(v.width - 1) + ":0]";
}

void VcdWriter::time(std::uint64_t ps) {
  if (!header_done_) {
    static const std::string end = "$upscope $end\n$enddefinitions $end\n";
    write(end.data(), end.size());
    header_done_ = true;
  }
  // No string per sample: the digits go into a fixed buffer, written with the first change.
  char digits[21];
  std::size_t n = 0;
  do {
    digits[n++] = static_cast<char>('0' + ps % 10);
    ps /= 10;
  } while (ps > 0);
  pending_time_[0] = '#';
  for (std::size_t i = 0; i < n; ++i) pending_time_[1 + i] = digits[n - 1 - i];
  pending_time_[n + 1] = '\n';
  pending_length_ = n + 2;
}

void VcdWriter::set(int handle, std::uint64_t value) {
  Var& v = vars_[static_cast<std::size_t>(handle)];
  value &= v.mask;
  if (v.known && v.value == value) return;
  v.value = value;
  v.known = true;
  if (pending_length_) {
    write(pending_time_, pending_length_);
    pending_length_ = 0;
  }
  emit(handle);
}

void VcdWriter::emit(int handle) {
  const Var& v = vars_[static_cast<std::size_t>(handle)];
  char buf[96];
  std::size_t n = 0;
  if (v.width == 1) {
    buf[n++] = (v.value & 1) ? '1' : '0';
  } else {
    // Leading zeros left out: IEEE 1364 (18.2.3) extends a shorter vector value with zeros.
    buf[n++] = 'b';
    int top = v.width - 1;
    while (top > 0 && !((v.value >> top) & 1)) --top;
    for (int b = top; b >= 0; --b) buf[n++] = ((v.value >> b) & 1) ? '1' : '0';
    buf[n++] = ' ';
  }
  for (char c : v.id) buf[n++] = c;
  buf[n++] = '\n';
  write(buf, n);
}

void VcdWriter::write(const char* s, std::size_t n) {
  bytes_ += n;
  if (!file_) return;
  // Written from inside the simulation's processes, where an exception would become SystemC's
  // own multi-line report: the first failure is kept, the file closed, and close() says it.
  if (std::fwrite(s, 1, n, file_) != n) {
    failure_ = path_ + ": write failed (" + std::strerror(errno) + ")";
    std::fclose(file_);
    file_ = nullptr;
  }
}

std::uint64_t VcdWriter::max_bytes(std::uint64_t times, std::uint64_t changes_per_time) const {
  std::uint64_t change = 0;  // every variable once, as emit() writes it at its widest
  for (const Var& v : vars_) change += (v.width == 1 ? 1 : 1 + static_cast<std::uint64_t>(v.width) + 1) + v.id.size() + 1;
  const std::uint64_t time_line = 22, end = 64;  // "#" 20 digits "\n"; the end of the definitions
  return bytes_ + end + times * (time_line + changes_per_time * change);
}

void VcdWriter::close() {
  if (!failure_.empty()) {  // said once
    std::string f;
    f.swap(failure_);
    throw std::runtime_error(f);
  }
  if (!file_) return;
  if (!header_done_) time(0);
  // The last buffered bytes go out here: a full disk is said now, not left as a short file.
  const bool flushed = std::fflush(file_) == 0;
  const int e = errno;
  const bool closed = std::fclose(file_) == 0;
  file_ = nullptr;
  if (!flushed || !closed) throw std::runtime_error(path_ + ": write failed (" + std::strerror(flushed ? errno : e) + ")");
}

}  // namespace div2a
