#include "output/image_io.hpp"

#include <png.h>

#include <OpenEXR/ImfArray.h>
#include <OpenEXR/ImfRgbaFile.h>

#include <sys/stat.h>

#include <algorithm>
#include <cerrno>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <stdexcept>
#include <vector>

namespace div2a {

namespace {
void commit(const std::string& tmp, const std::string& path) {
  if (std::rename(tmp.c_str(), path.c_str()) != 0) {
    std::remove(tmp.c_str());
    throw std::runtime_error(path + ": cannot write (rename failed)");
  }
}
}  // namespace

void write_exr(const std::string& path, const Image& image) {
  const std::string tmp = path + ".part";
  try {
    std::vector<Imf::Rgba> px(static_cast<std::size_t>(image.width) * image.height);
    for (std::size_t i = 0; i < px.size(); ++i)
      px[i] = Imf::Rgba(image.rgba[4 * i], image.rgba[4 * i + 1], image.rgba[4 * i + 2], image.rgba[4 * i + 3]);
    Imf::RgbaOutputFile file(tmp.c_str(), image.width, image.height, Imf::WRITE_RGBA);
    file.setFrameBuffer(px.data(), 1, static_cast<std::size_t>(image.width));
    file.writePixels(image.height);
  } catch (const std::exception& e) {
    std::remove(tmp.c_str());
    throw std::runtime_error(path + ": cannot write OpenEXR (" + e.what() + ")");
  }
  commit(tmp, path);
}

Image read_exr(const std::string& path) {
  // OpenEXR opens by name and would block on a named pipe, or read a device without end.
  struct stat st {};
  if (stat(path.c_str(), &st) != 0) throw std::runtime_error(path + ": cannot read OpenEXR (" + std::strerror(errno) + ")");
  if (!S_ISREG(st.st_mode))
    throw std::runtime_error(path + ": is not a regular file (a named pipe, a device or a directory): read_exr reads files only");
  try {
    Imf::RgbaInputFile file(path.c_str());
    const Imath::Box2i dw = file.dataWindow();
    // A header may claim any window: the pixels are allocated only for a frame's size.
    const long long wl = static_cast<long long>(dw.max.x) - dw.min.x + 1, hl = static_cast<long long>(dw.max.y) - dw.min.y + 1;
    if (wl < 1 || hl < 1 || wl > kMaxExrSide || hl > kMaxExrSide)
      throw std::runtime_error("its header's data window is " + std::to_string(wl) + " x " + std::to_string(hl) +
                               " pixels, outside 1 to " + std::to_string(kMaxExrSide) + " a side");
    const int w = static_cast<int>(wl), h = static_cast<int>(hl);
    std::vector<Imf::Rgba> px(static_cast<std::size_t>(w) * h);
    file.setFrameBuffer(px.data() - dw.min.x - static_cast<std::ptrdiff_t>(dw.min.y) * w, 1, static_cast<std::size_t>(w));
    file.readPixels(dw.min.y, dw.max.y);
    Image img(w, h);
    for (std::size_t i = 0; i < px.size(); ++i) {
      img.rgba[4 * i] = px[i].r;
      img.rgba[4 * i + 1] = px[i].g;
      img.rgba[4 * i + 2] = px[i].b;
      img.rgba[4 * i + 3] = px[i].a;
    }
    return img;
  } catch (const std::exception& e) {
    throw std::runtime_error(path + ": cannot read OpenEXR (" + e.what() + ")");
  }
}

namespace {
// libpng's error: its text and the errno of the write that failed (a full disk), kept for the one
// line the caller throws; libpng's own handler would print a second line on stderr.
struct PngError {
  std::string what;
  int err = 0;
};
[[noreturn]] void on_png_error(png_structp png, png_const_charp message) {
  auto* e = static_cast<PngError*>(png_get_error_ptr(png));
  e->err = errno;
  e->what = message ? message : "";
  png_longjmp(png, 1);
}
void on_png_warning(png_structp, png_const_charp) {}
}  // namespace

void write_png(const std::string& path, const Image& image) {
  const std::string tmp = path + ".part";
  std::FILE* f = std::fopen(tmp.c_str(), "wb");
  if (!f) throw std::runtime_error(path + ": cannot write PNG (" + std::strerror(errno) + ")");
  PngError error;
  errno = 0;  // what a failed write leaves is the cause; a libpng error without one gives its text
  png_structp png = png_create_write_struct(PNG_LIBPNG_VER_STRING, &error, on_png_error, on_png_warning);
  png_infop info = png ? png_create_info_struct(png) : nullptr;
  if (!png || !info || setjmp(png_jmpbuf(png))) {
    png_destroy_write_struct(&png, &info);
    std::fclose(f);
    std::remove(tmp.c_str());
    throw std::runtime_error(path + ": cannot write PNG (" + (error.err ? std::strerror(error.err) : error.what) + ")");
  }
  png_init_io(png, f);
  png_set_IHDR(png, info, static_cast<png_uint_32>(image.width), static_cast<png_uint_32>(image.height), 8, PNG_COLOR_TYPE_RGBA,
               PNG_INTERLACE_NONE, PNG_COMPRESSION_TYPE_DEFAULT, PNG_FILTER_TYPE_DEFAULT);
  png_write_info(png, info);
  std::vector<png_byte> row(static_cast<std::size_t>(image.width) * 4);
  for (int y = 0; y < image.height; ++y) {
    for (int x = 0; x < image.width; ++x) {
      const float* p = image.pixel(x, y);
      for (int c = 0; c < 4; ++c) {
        const float v = std::clamp(c < 3 ? std::pow(std::max(p[c], 0.0f), 1.0f / 2.2f) : p[c], 0.0f, 1.0f);
        row[static_cast<std::size_t>(x) * 4 + static_cast<std::size_t>(c)] = static_cast<png_byte>(std::lround(v * 255.0f));
      }
    }
    png_write_row(png, row.data());
  }
  png_write_end(png, nullptr);
  png_destroy_write_struct(&png, &info);
  if (std::fclose(f) != 0) {  // a full disk often shows only here, at the last buffer's write
    const int err = errno;
    std::remove(tmp.c_str());
    throw std::runtime_error(path + ": cannot write PNG (" + std::strerror(err) + ")");
  }
  commit(tmp, path);
}

}  // namespace div2a
