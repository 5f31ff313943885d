// Helpers shared by the fuzz targets: the model's readers take paths, so each input is written to
// a per-process temporary file first; gzip in memory; a crash that names what was violated.
#pragma once

#include <unistd.h>
#include <zlib.h>

#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <string>
#include <vector>

namespace div2a_fuzz {

// /tmp/div2a_fuzz_<pid>_<name> (or under $TMPDIR), removed when the process exits.
class TempFile {
 public:
  explicit TempFile(const std::string& name) {
    const char* dir = std::getenv("TMPDIR");
    path_ = std::string(dir && *dir ? dir : "/tmp") + "/div2a_fuzz_" + std::to_string(::getpid()) + "_" + name;
  }
  ~TempFile() { std::remove(path_.c_str()); }
  TempFile(const TempFile&) = delete;
  TempFile& operator=(const TempFile&) = delete;
  const std::string& path() const { return path_; }

 private:
  std::string path_;
};

inline void write_file(const std::string& path, const std::uint8_t* data, std::size_t size) {
  std::FILE* f = std::fopen(path.c_str(), "wb");
  if (!f || (size && std::fwrite(data, 1, size, f) != size) || std::fclose(f) != 0) {
    std::perror(path.c_str());
    std::abort();  // the harness, not the model: stop rather than fuzz stale files
  }
}

// A gzip stream (header, deflate, trailer), as gzwrite would write it.
inline std::vector<std::uint8_t> gzip(const std::uint8_t* data, std::size_t size, int level) {
  z_stream s{};
  if (deflateInit2(&s, level, Z_DEFLATED, 15 + 16, 8, Z_DEFAULT_STRATEGY) != Z_OK) std::abort();
  std::vector<std::uint8_t> out(deflateBound(&s, size) + 32);
  s.next_in = const_cast<Bytef*>(data);
  s.avail_in = static_cast<uInt>(size);
  s.next_out = out.data();
  s.avail_out = static_cast<uInt>(out.size());
  if (deflate(&s, Z_FINISH) != Z_STREAM_END) std::abort();
  out.resize(s.total_out);
  deflateEnd(&s);
  return out;
}

// A property of the model's result that does not hold: as much a finding as a sanitizer report.
[[noreturn]] inline void violated(const char* what) {
  std::fprintf(stderr, "div2a fuzz: property violated: %s\n", what);
  std::abort();
}

}  // namespace div2a_fuzz
