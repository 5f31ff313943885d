// libFuzzer target: div2a::read_raw, then make_volume on what it reads. The first four input bytes
// choose the RawSpec, the rest is the file:
//   byte 0, 1, 2: nx, ny, nz = 1 + byte % 16
//   byte 3: bits 0-1 the type (U8, U16, I16, F32), bit 2 big-endian, bit 3 the file gzip-compressed
//           (read_raw reads gzip too), bit 4 nx = (signed byte 0) * 5 instead (-640..635: the
//           1..512 check), bit 5 remaps the labels in the make_volume check.
// Only VolumeError is expected.
#include <cstddef>
#include <cstdint>

#include "fuzz_volume_checks.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  static const div2a_fuzz::TempFile file("in.raw");
  if (size < 4) return 0;
  div2a::RawSpec spec;
  spec.nx = data[3] & 0x10 ? static_cast<std::int8_t>(data[0]) * 5 : 1 + data[0] % 16;
  spec.ny = 1 + data[1] % 16;
  spec.nz = 1 + data[2] % 16;
  spec.type = static_cast<div2a::RawType>(data[3] & 3);
  spec.order = data[3] & 4 ? div2a::ByteOrder::Big : div2a::ByteOrder::Little;
  if (data[3] & 8) {
    const std::vector<std::uint8_t> z = div2a_fuzz::gzip(data + 4, size - 4, 6);
    div2a_fuzz::write_file(file.path(), z.data(), z.size());
  } else {
    div2a_fuzz::write_file(file.path(), data + 4, size - 4);
  }
  div2a::Samples s;
  try {
    s = div2a::read_raw(file.path(), spec);
  } catch (const div2a::VolumeError&) {
    return 0;
  }
  div2a_fuzz::check_samples(s);
  if (s.nx != spec.nx || s.ny != spec.ny || s.nz != spec.nz) div2a_fuzz::violated("the RawSpec's dimensions");
  div2a_fuzz::check_make_volume(file.path(), s, (data[3] & 0x20) != 0);
  return 0;
}
