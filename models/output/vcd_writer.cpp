#include "output/vcd_writer.hpp"

#include <stdexcept>

namespace div2a {

VcdWriter::VcdWriter(const std::string& path, const std::string& top_scope) : path_(path) {
  file_ = std::fopen(path.c_str(), "w");
  if (!file_) throw std::runtime_error(path + ": cannot open for writing");
  const std::string head = "$version div2a voxel processor model $end\n$timescale 1ps $end\n$scope module " +
                           top_scope + " $end\n";
  write(head.data(), head.size());
}

VcdWriter::~VcdWriter() { close(); }

void VcdWriter::begin_scope(const std::string& name) {
  const std::string s = "$scope module " + name + " $end\n";
  write(s.data(), s.size());
}
void VcdWriter::end_scope() {
  static const std::string s = "$upscope $end\n";
  write(s.data(), s.size());
}

int VcdWriter::add(const std::string& name, int width) {
  // Identifiers from the printable range '!'..'~', shortest first.
  std::string id;
  int n = static_cast<int>(vars_.size());
  do {
    id.push_back(static_cast<char>('!' + n % 94));
    n /= 94;
  } while (n > 0);
  vars_.push_back(Var{id, width, 0, false});
  const std::string s = "$var wire " + std::to_string(width) + " " + id + " " + name + " $end\n";
  write(s.data(), s.size());
  return static_cast<int>(vars_.size()) - 1;
}

void VcdWriter::time(std::uint64_t ps) {
  if (!header_done_) {
    static const std::string end = "$upscope $end\n$enddefinitions $end\n";
    write(end.data(), end.size());
    header_done_ = true;
  }
  pending_time_ = "#" + std::to_string(ps) + "\n";
}

void VcdWriter::set(int handle, std::uint64_t value) {
  Var& v = vars_[static_cast<std::size_t>(handle)];
  if (v.known && v.value == value) return;
  v.value = value;
  v.known = true;
  if (!pending_time_.empty()) {
    write(pending_time_.data(), pending_time_.size());
    pending_time_.clear();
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
    buf[n++] = 'b';
    for (int b = v.width - 1; b >= 0; --b) buf[n++] = ((v.value >> b) & 1) ? '1' : '0';
    buf[n++] = ' ';
  }
  for (char c : v.id) buf[n++] = c;
  buf[n++] = '\n';
  write(buf, n);
}

void VcdWriter::write(const char* s, std::size_t n) {
  if (!file_) return;
  if (std::fwrite(s, 1, n, file_) != n) throw std::runtime_error(path_ + ": write failed");
  bytes_ += n;
}

void VcdWriter::close() {
  if (!file_) return;
  if (!header_done_) time(0);
  std::fclose(file_);
  file_ = nullptr;
}

}  // namespace div2a
