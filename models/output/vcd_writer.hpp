// A value-change-dump writer for the voxel processor's cycle loop. SystemC's own sc_trace
// samples signals when the kernel's time advances; the pipeline advances in its own loop without
// kernel time steps, so it records its wires here, cycle by cycle, and only while tracing.
#pragma once

#include <cstdint>
#include <cstdio>
#include <string>
#include <vector>

namespace div2a {

class VcdWriter {
 public:
  // Opens `path` for writing; throws std::runtime_error naming the file if it cannot. An empty
  // path writes nothing and only counts: what a waveform's declarations take (max_bytes).
  // time_origin: what time 0 is ("the first frame's start; ..."), written into the header.
  VcdWriter(const std::string& path, const std::string& top_scope, const std::string& time_origin);
  ~VcdWriter();
  VcdWriter(const VcdWriter&) = delete;
  VcdWriter& operator=(const VcdWriter&) = delete;

  // Declaration phase: scopes and variables, before the first sample.
  void begin_scope(const std::string& name);
  void end_scope();
  int add(const std::string& name, int width);  // returns the variable's handle
  // The name a waveform viewer gives the variable: its scopes and name joined by dots, and for a
  // vector its bit range (GTKWave's "top.scope.name[26:0]").
  std::string viewer_name(int handle) const;
  int width(int handle) const { return vars_[static_cast<std::size_t>(handle)].width; }

  // Sample phase: set values for one time (picoseconds), then the writer emits only changes. A
  // value wider than its variable keeps its low bits.
  void time(std::uint64_t ps);
  void set(int handle, std::uint64_t value);
  // Throws, naming the file, what failed: the first write (a write does not throw: it runs inside
  // the simulation's processes), or the last buffer's flush.
  void close();
  std::uint64_t bytes_written() const { return bytes_; }
  // At most what the file takes after the declarations, for `times` sample times with each
  // variable changing `changes_per_time` times per time at most: each time line at its longest
  // (20 digits), each change at its variable's full width.
  std::uint64_t max_bytes(std::uint64_t times, std::uint64_t changes_per_time = 1) const;

 private:
  void emit(int handle);
  void write(const char* s, std::size_t n);
  struct Var {
    std::string id;
    std::string path;  // scopes and name, joined by dots
    int width;
    std::uint64_t mask;
    std::uint64_t value;
    bool known;
  };
  std::FILE* file_ = nullptr;
  std::string path_;
  std::string failure_;  // the first write that failed, said by close()
  std::vector<std::string> scopes_;
  std::vector<Var> vars_;
  bool header_done_ = false;
  std::uint64_t bytes_ = 0;
  char pending_time_[24] = {};  // "#<ps>\n" until the first change at that time
  std::size_t pending_length_ = 0;
};

}  // namespace div2a
