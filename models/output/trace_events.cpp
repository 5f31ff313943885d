#include "output/trace_events.hpp"

#include <algorithm>
#include <cstdio>
#include <stdexcept>

namespace div2a {

TraceRecorder::TraceRecorder(Filter filter, int processors)
    : filter_(std::move(filter)), processors_(processors), selected_(static_cast<std::size_t>(processors) + 1, 0) {
  if (filter_.processors.empty()) {
    for (auto& s : selected_) s = 1;
  } else {
    for (int p : filter_.processors)
      if (p >= 0 && p < processors) selected_[static_cast<std::size_t>(p)] = 1;
    selected_[static_cast<std::size_t>(processors)] = 1;
  }
}

void TraceRecorder::complete(int processor, int track, const char* name, double start_ns, double duration_ns,
                             const char* arg0, std::uint64_t value0, const char* arg1, std::uint64_t value1) {
  if (!wants(processor, start_ns, start_ns + duration_ns)) return;
  if (events_.size() >= filter_.max_events) {
    ++dropped_;
    return;
  }
  events_.push_back(Event{name, arg0, arg1, value0, value1, start_ns, duration_ns, processor, track});
}

std::uint64_t TraceRecorder::write(const std::string& path) const {
  const std::string tmp = path + ".part";
  FILE* f = std::fopen(tmp.c_str(), "w");
  if (!f) throw std::runtime_error(path + ": cannot write the trace");
  // Timestamps are in microseconds (the format's unit), with nanosecond resolution.
  std::fprintf(f, "{\"displayTimeUnit\":\"ns\",\"otherData\":{\"model\":\"DIV2A\",\"events_dropped\":%llu},\n\"traceEvents\":[\n",
               static_cast<unsigned long long>(dropped_));
  bool first = true;
  auto meta = [&](int pid, int tid, const char* what, const std::string& name) {
    std::fprintf(f, "%s{\"ph\":\"M\",\"pid\":%d,\"tid\":%d,\"name\":\"%s\",\"args\":{\"name\":\"%s\"}}", first ? "" : ",\n",
                 pid, tid, what, name.c_str());
    first = false;
  };
  for (int p = 0; p <= processors_; ++p) {
    if (!selected_[static_cast<std::size_t>(p)]) continue;
    if (p == processors_) {
      meta(p, 0, "process_name", "central bus");
      for (int m = 0; m < processors_; ++m) meta(p, m, "thread_name", "final values from P" + std::to_string(m));
      continue;
    }
    meta(p, 0, "process_name", "image processor " + std::to_string(p));
    meta(p, kDsp, "thread_name", "ray tracing processor (DSP)");
    meta(p, kVoxelProcessor, "thread_name", "voxel processor");
    meta(p, kLinkUp, "thread_name", "link to P" + std::to_string((p + 1) % processors_));
    meta(p, kLinkDown, "thread_name", "link to P" + std::to_string((p + processors_ - 1) % processors_));
  }
  // In order of start time (then processor and track), whatever order the model recorded them
  // in: a voxel processor runs ahead of the DSP lazily, so it records its instructions late.
  std::vector<const Event*> order;
  order.reserve(events_.size());
  for (const Event& e : events_) order.push_back(&e);
  std::stable_sort(order.begin(), order.end(), [](const Event* a, const Event* b) {
    if (a->start_ns != b->start_ns) return a->start_ns < b->start_ns;
    if (a->processor != b->processor) return a->processor < b->processor;
    return a->track < b->track;
  });
  for (const Event* ep : order) {
    const Event& e = *ep;
    std::fprintf(f, ",\n{\"ph\":\"X\",\"pid\":%d,\"tid\":%d,\"name\":\"%s\",\"ts\":%.3f,\"dur\":%.3f", e.processor, e.track,
                 e.name, e.start_ns * 1e-3, e.duration_ns * 1e-3);
    if (e.arg0) {
      std::fprintf(f, ",\"args\":{\"%s\":%llu", e.arg0, static_cast<unsigned long long>(e.value0));
      if (e.arg1) std::fprintf(f, ",\"%s\":%llu", e.arg1, static_cast<unsigned long long>(e.value1));
      std::fputc('}', f);
    }
    std::fputc('}', f);
  }
  std::fprintf(f, "\n]}\n");
  const long bytes = std::ftell(f);
  if (std::ferror(f) || std::fclose(f) != 0 || std::rename(tmp.c_str(), path.c_str()) != 0) {
    std::remove(tmp.c_str());
    throw std::runtime_error(path + ": cannot write the trace");
  }
  return static_cast<std::uint64_t>(bytes);
}

}  // namespace div2a
