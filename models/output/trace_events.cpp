#include "output/trace_events.hpp"

#include <algorithm>
#include <cerrno>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <map>
#include <stdexcept>
#include <utility>

namespace div2a {

namespace {
// The thread id of lane k of a track: the track itself, then 1000 k + track (apart from every
// track number and from the bus's per-processor tracks, p <= 128).
int lane_tid(int track, int k) { return k == 0 ? track : 1000 * k + track; }
// Whole nanoseconds as microseconds, the format's unit: "1.235".
void put_us(FILE* f, const char* key, long long ns) {
  std::fprintf(f, ",\"%s\":%s%lld.%03lld", key, ns < 0 ? "-" : "", std::llabs(ns) / 1000, std::llabs(ns) % 1000);
}
}  // namespace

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

void TraceRecorder::complete(int processor, int track, const char* name, double start_ns, double duration_ns, const char* arg0,
                             std::uint64_t value0, const char* arg1, std::uint64_t value1) {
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
  if (!f) throw std::runtime_error(path + ": cannot write the trace (" + std::strerror(errno) + ")");
  // Timestamps are in microseconds (the format's unit), with nanosecond resolution.
  std::fprintf(f,
               "{\"displayTimeUnit\":\"ns\",\"otherData\":{\"model\":\"DIV2A\",\"time_origin\":\"the first frame's start: ts 0 "
               "and cycle 0; the volume's loading is before it\",\"events_dropped\":%llu},\n\"traceEvents\":[\n",
               static_cast<unsigned long long>(dropped_));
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
  // Viewers draw the slices of one track as a stack and expect them to nest; a pipeline's
  // instructions overlap in time without nesting (a new one issues while the last one's records
  // still come out). So each track is split into lanes: a slice goes to the first lane whose last
  // slice has ended, compared in the whole nanoseconds the file holds (docs/traces.md).
  std::vector<int> lane(order.size(), 0);
  std::map<std::pair<int, int>, std::vector<long long>> lane_end;  // (pid, tid) -> each lane's last end
  for (std::size_t i = 0; i < order.size(); ++i) {
    const Event& e = *order[i];
    const long long start = std::llround(e.start_ns), end = start + std::llround(e.duration_ns);
    std::vector<long long>& ends = lane_end[{e.processor, e.track}];
    std::size_t k = 0;
    while (k < ends.size() && ends[k] > start) ++k;
    if (k == ends.size())
      ends.push_back(end);
    else
      ends[k] = end;
    lane[i] = static_cast<int>(k);
  }
  bool first = true;
  auto meta = [&](int pid, int tid, const char* what, const std::string& name) {
    std::fprintf(f, "%s{\"ph\":\"M\",\"pid\":%d,\"tid\":%d,\"name\":\"%s\",\"args\":{\"name\":\"%s\"}}", first ? "" : ",\n", pid,
                 tid, what, name.c_str());
    first = false;
  };
  auto track_name = [&](int p, int tid) -> std::string {
    if (p == processors_) return "final values from P" + std::to_string(tid);
    switch (tid) {
      case kDsp:
        return "ray tracing processor (DSP)";
      case kVoxelProcessor:
        return "voxel processor";
      case kLinkUp:
        return "link to P" + std::to_string((p + 1) % processors_);
      case kLinkDown:
        return "link to P" + std::to_string((p + processors_ - 1) % processors_);
      default:
        return "track " + std::to_string(tid);
    }
  };
  for (int p = 0; p <= processors_; ++p) {
    if (!selected_[static_cast<std::size_t>(p)]) continue;
    if (p == processors_) {
      meta(p, 0, "process_name", "central bus");
      for (int m = 0; m < processors_; ++m) meta(p, m, "thread_name", track_name(p, m));
      continue;
    }
    meta(p, 0, "process_name", "image processor " + std::to_string(p));
    for (int t : {kDsp, kVoxelProcessor, kLinkUp, kLinkDown}) meta(p, t, "thread_name", track_name(p, t));
  }
  for (const auto& [key, ends] : lane_end)  // the extra lanes, named after their track
    for (std::size_t k = 1; k < ends.size(); ++k)
      meta(key.first, lane_tid(key.second, static_cast<int>(k)), "thread_name",
           track_name(key.first, key.second) + " (" + std::to_string(k + 1) + ")");
  for (std::size_t i = 0; i < order.size(); ++i) {
    const Event& e = *order[i];
    const long long start = std::llround(e.start_ns), duration = std::llround(e.duration_ns);
    std::fprintf(f, ",\n{\"ph\":\"X\",\"pid\":%d,\"tid\":%d,\"name\":\"%s\"", e.processor, lane_tid(e.track, lane[i]), e.name);
    put_us(f, "ts", start);
    put_us(f, "dur", duration);
    if (e.arg0) {
      std::fprintf(f, ",\"args\":{\"%s\":%llu", e.arg0, static_cast<unsigned long long>(e.value0));
      if (e.arg1) std::fprintf(f, ",\"%s\":%llu", e.arg1, static_cast<unsigned long long>(e.value1));
      std::fputc('}', f);
    }
    std::fputc('}', f);
  }
  std::fprintf(f, "\n]}\n");
  const long bytes = std::ftell(f);
  // Closed either way; the cause (a full disk: No space left on device) in the one line.
  const bool written = !std::ferror(f);
  int err = written ? 0 : errno;
  const bool closed = std::fclose(f) == 0;
  if (!closed && !err) err = errno;
  if (!written || !closed || std::rename(tmp.c_str(), path.c_str()) != 0) {
    if (!err) err = errno;
    std::remove(tmp.c_str());
    throw std::runtime_error(path + ": cannot write the trace (" + std::strerror(err) + ")");
  }
  return static_cast<std::uint64_t>(bytes);
}

}  // namespace div2a
