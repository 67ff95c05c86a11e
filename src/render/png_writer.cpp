#include "render/png_writer.h"

#include <png.h>
#include <unistd.h>

#include <cerrno>
#include <csetjmp>
#include <cstdio>
#include <cstring>
#include <vector>

#include "core/error.h"

namespace drumsim {
namespace {

// libpng reports errors by longjmp; these two functions hold no C++ objects with destructors
// across setjmp, and copy libpng's message into a plain buffer.
struct PngError {
  char message[256] = "libpng error";
};

void on_png_error(png_structp png, png_const_charp msg) {
  auto* err = static_cast<PngError*>(png_get_error_ptr(png));
  std::snprintf(err->message, sizeof err->message, "%s", msg);
  png_longjmp(png, 1);
}
void on_png_warning(png_structp, png_const_charp) {}

bool encode(std::FILE* f, const Image& img, int level, png_bytep* rows, PngError* err) {
  png_structp png =
      png_create_write_struct(PNG_LIBPNG_VER_STRING, err, on_png_error, on_png_warning);
  if (!png) return false;
  png_infop info = png_create_info_struct(png);
  if (!info) {
    png_destroy_write_struct(&png, nullptr);
    return false;
  }
  if (setjmp(png_jmpbuf(png))) {
    png_destroy_write_struct(&png, &info);
    return false;
  }
  png_init_io(png, f);
  png_set_compression_level(png, level);
  // Sub filter only at the fast levels: adaptive filtering costs more than it saves there.
  if (level <= 3) png_set_filter(png, 0, PNG_FILTER_SUB);
  png_set_IHDR(png, info, img.width, img.height, 8, PNG_COLOR_TYPE_RGB, PNG_INTERLACE_NONE,
               PNG_COMPRESSION_TYPE_DEFAULT, PNG_FILTER_TYPE_DEFAULT);
  png_write_info(png, info);
  png_write_image(png, rows);
  png_write_end(png, nullptr);
  png_destroy_write_struct(&png, &info);
  return true;
}

bool decode(std::FILE* f, Image* out, std::vector<std::uint8_t>* rgba, PngError* err) {
  png_structp png =
      png_create_read_struct(PNG_LIBPNG_VER_STRING, err, on_png_error, on_png_warning);
  if (!png) return false;
  png_infop info = png_create_info_struct(png);
  if (!info) {
    png_destroy_read_struct(&png, nullptr, nullptr);
    return false;
  }
  if (setjmp(png_jmpbuf(png))) {
    png_destroy_read_struct(&png, &info, nullptr);
    return false;
  }
  png_init_io(png, f);
  png_read_info(png, info);
  png_set_expand(png);
  png_set_strip_16(png);
  png_set_gray_to_rgb(png);
  png_set_add_alpha(png, 0xff, PNG_FILLER_AFTER);
  png_read_update_info(png, info);
  const int w = static_cast<int>(png_get_image_width(png, info));
  const int h = static_cast<int>(png_get_image_height(png, info));
  out->width = w;
  out->height = h;
  rgba->resize(4 * static_cast<std::size_t>(w) * h);
  for (int y = 0; y < h; ++y)
    png_read_row(png, rgba->data() + 4 * static_cast<std::size_t>(y) * w, nullptr);
  png_read_end(png, nullptr);
  png_destroy_read_struct(&png, &info, nullptr);
  return true;
}

}  // namespace

void write_png(const std::string& path, const Image& img, int level) {
  if (img.width <= 0 || img.height <= 0 ||
      img.rgb.size() != 3 * static_cast<std::size_t>(img.width) * img.height)
    throw RunError("internal: bad image for " + path);
  const std::string tmp = path + ".tmp";
  std::FILE* f = std::fopen(tmp.c_str(), "wb");
  if (!f) throw RunError("cannot write " + path + ": " + std::strerror(errno));
  std::vector<png_bytep> rows(img.height);
  for (int y = 0; y < img.height; ++y)
    rows[y] = const_cast<png_bytep>(&img.rgb[3 * static_cast<std::size_t>(y) * img.width]);
  PngError err;
  const bool ok = encode(f, img, level, rows.data(), &err);
  const bool flushed = ok && std::fflush(f) == 0 && !std::ferror(f);
  const int e = errno;
  std::fclose(f);
  if (!flushed) {
    std::remove(tmp.c_str());
    throw RunError("write failed for " + path + ": " +
                   (ok ? std::strerror(e ? e : EIO) : err.message));
  }
  if (std::rename(tmp.c_str(), path.c_str()) != 0) {
    const int re = errno;
    std::remove(tmp.c_str());
    throw RunError("cannot rename " + tmp + " to " + path + ": " + std::strerror(re));
  }
}

Image read_png(const std::string& path) {
  std::FILE* f = std::fopen(path.c_str(), "rb");
  if (!f) throw InputError(path + ": cannot open PNG: " + std::strerror(errno));
  Image img;
  std::vector<std::uint8_t> rgba;
  PngError err;
  const bool ok = decode(f, &img, &rgba, &err);
  std::fclose(f);
  if (!ok) throw InputError(path + ": not a readable PNG: " + err.message);
  Image out(img.width, img.height);
  for (std::size_t i = 0, n = static_cast<std::size_t>(img.width) * img.height; i < n; ++i)
    for (int k = 0; k < 3; ++k) out.rgb[3 * i + k] = rgba[4 * i + k];
  return out;
}

}  // namespace drumsim
