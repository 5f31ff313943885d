// libFuzzer target: div2a::read_nifti on .nii and .nii.gz files, then make_volume on what it reads.
// The first input byte chooses how the rest becomes the file:
//   0 (and 3): the bytes as they are (a plain .nii, or the fuzzer's own gzip stream: zlib decides
//              from the content, not the name)
//   1: the bytes gzip-compressed (.nii.gz), so that the fuzzer mutates the header behind the gzip
//   2: gzip-compressed, then cut: the second byte + 1 bytes off the end (broken gzip trailers)
// Bit 2 of the first byte remaps the labels in the make_volume check. Only VolumeError is expected.
#include <cstddef>
#include <cstdint>

#include "fuzz_volume_checks.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  static const div2a_fuzz::TempFile plain("in.nii"), gz("in.nii.gz");
  if (size < 1) return 0;
  const int mode = data[0] & 3;
  const bool remap = (data[0] & 4) != 0;
  const std::string* path = &plain.path();
  if (mode == 1 || mode == 2) {
    std::size_t cut = 0;
    if (mode == 2) {
      if (size < 2) return 0;
      cut = static_cast<std::size_t>(data[1]) + 1;
    }
    const std::size_t skip = mode == 2 ? 2 : 1;
    std::vector<std::uint8_t> z = div2a_fuzz::gzip(data + skip, size - skip, 6);
    z.resize(z.size() > cut ? z.size() - cut : 0);
    div2a_fuzz::write_file(gz.path(), z.data(), z.size());
    path = &gz.path();
  } else {
    div2a_fuzz::write_file(plain.path(), data + 1, size - 1);
  }
  div2a::Samples s;
  try {
    s = div2a::read_nifti(*path);
  } catch (const div2a::VolumeError&) {
    return 0;
  }
  div2a_fuzz::check_samples(s);
  div2a_fuzz::check_make_volume(*path, s, remap);
  return 0;
}
