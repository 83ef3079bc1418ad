#include "image_file.hpp"

#include "strider/core/log.hpp"

#include <png.h>

#include <cerrno>
#include <cstdio>
#include <cstring>
#include <memory>

namespace strider::app {

namespace {

bool ends_with(const std::string& s, const char* suffix) {
  const std::size_t n = std::strlen(suffix);
  if (s.size() < n) return false;
  for (std::size_t i = 0; i < n; ++i) {
    const char c = s[s.size() - n + i];
    if ((c >= 'A' && c <= 'Z' ? static_cast<char>(c - 'A' + 'a') : c) != suffix[i]) return false;
  }
  return true;
}

struct FileCloser {
  void operator()(std::FILE* f) const {
    if (f != nullptr) std::fclose(f);
  }
};
using File = std::unique_ptr<std::FILE, FileCloser>;

bool write_pgm(std::FILE* f, const std::uint8_t* pixels, int w, int h, std::size_t stride) {
  if (std::fprintf(f, "P5\n%d %d\n255\n", w, h) < 0) return false;
  for (int r = 0; r < h; ++r) {
    if (std::fwrite(pixels + static_cast<std::size_t>(r) * stride, 1, static_cast<std::size_t>(w),
                    f) != static_cast<std::size_t>(w))
      return false;
  }
  return true;
}

bool write_png(std::FILE* f, const std::uint8_t* pixels, int w, int h, int channels,
               std::size_t stride, std::string& why) {
  png_structp png = png_create_write_struct(PNG_LIBPNG_VER_STRING, nullptr, nullptr, nullptr);
  png_infop info = png != nullptr ? png_create_info_struct(png) : nullptr;
  if (info == nullptr) {
    png_destroy_write_struct(&png, nullptr);
    why = "libpng: out of memory";
    return false;
  }
  // libpng reports errors by longjmp; nothing with a destructor lives in this frame below.
  if (setjmp(png_jmpbuf(png)) != 0) {  // NOLINT(cert-err52-cpp)
    png_destroy_write_struct(&png, &info);
    why = "libpng could not encode the image";
    return false;
  }
  png_init_io(png, f);
  png_set_IHDR(png, info, static_cast<png_uint_32>(w), static_cast<png_uint_32>(h), 8,
               channels == 3 ? PNG_COLOR_TYPE_RGB : PNG_COLOR_TYPE_GRAY, PNG_INTERLACE_NONE,
               PNG_COMPRESSION_TYPE_DEFAULT, PNG_FILTER_TYPE_DEFAULT);
  png_write_info(png, info);
  if (channels == 3) png_set_bgr(png);
  for (int r = 0; r < h; ++r) {
    png_write_row(png, pixels + static_cast<std::size_t>(r) * stride);
  }
  png_write_end(png, nullptr);
  png_destroy_write_struct(&png, &info);
  return true;
}

bool read_pgm(std::FILE* f, Image8& out, std::string& why) {
  char magic[3] = {};
  int w = 0, h = 0, maxval = 0;
  // Comments (#...) may stand between the header's fields.
  auto field = [&](int& v) {
    int c = std::fgetc(f);
    while (c == '#' || c == ' ' || c == '\n' || c == '\r' || c == '\t') {
      if (c == '#') {
        while (c != '\n' && c != EOF) c = std::fgetc(f);
      }
      c = std::fgetc(f);
    }
    if (c == EOF) return false;
    std::ungetc(c, f);
    return std::fscanf(f, "%d", &v) == 1;
  };
  if (std::fread(magic, 1, 2, f) != 2 || std::strcmp(magic, "P5") != 0 || !field(w) || !field(h) ||
      !field(maxval)) {
    why = "not a binary PGM (P5)";
    return false;
  }
  if (w <= 0 || h <= 0 || w > 100000 || h > 100000 || maxval != 255) {
    why = "expected an 8-bit PGM of sane size";
    return false;
  }
  (void)std::fgetc(f);  // the single whitespace after maxval
  out.width = w;
  out.height = h;
  out.channels = 1;
  out.pixels.resize(static_cast<std::size_t>(w) * static_cast<std::size_t>(h));
  if (std::fread(out.pixels.data(), 1, out.pixels.size(), f) != out.pixels.size()) {
    why = "truncated PGM";
    return false;
  }
  return true;
}

bool read_png(std::FILE* f, Image8& out, std::string& why) {
  png_structp png = png_create_read_struct(PNG_LIBPNG_VER_STRING, nullptr, nullptr, nullptr);
  png_infop info = png != nullptr ? png_create_info_struct(png) : nullptr;
  if (info == nullptr) {
    png_destroy_read_struct(&png, nullptr, nullptr);
    why = "libpng: out of memory";
    return false;
  }
  Image8 img;
  if (setjmp(png_jmpbuf(png)) != 0) {  // NOLINT(cert-err52-cpp)
    png_destroy_read_struct(&png, &info, nullptr);
    why = "not a readable PNG";
    return false;
  }
  png_init_io(png, f);
  png_read_info(png, info);
  const png_uint_32 w = png_get_image_width(png, info);
  const png_uint_32 h = png_get_image_height(png, info);
  const int type = png_get_color_type(png, info);
  // Everything to 8-bit grey, without alpha.
  png_set_strip_16(png);
  png_set_packing(png);
  if (type == PNG_COLOR_TYPE_PALETTE) png_set_palette_to_rgb(png);
  if (type == PNG_COLOR_TYPE_GRAY && png_get_bit_depth(png, info) < 8) {
    png_set_expand_gray_1_2_4_to_8(png);
  }
  if ((type & PNG_COLOR_MASK_COLOR) != 0 || type == PNG_COLOR_TYPE_PALETTE) {
    png_set_rgb_to_gray_fixed(png, 1, -1, -1);
  }
  png_set_strip_alpha(png);
  png_read_update_info(png, info);
  if (w == 0 || h == 0 || w > 100000 || h > 100000 || png_get_channels(png, info) != 1) {
    png_destroy_read_struct(&png, &info, nullptr);
    why = "expected a PNG of sane size";
    return false;
  }
  img.width = static_cast<int>(w);
  img.height = static_cast<int>(h);
  img.pixels.resize(static_cast<std::size_t>(w) * h);
  for (png_uint_32 r = 0; r < h; ++r) {
    png_read_row(png, img.pixels.data() + static_cast<std::size_t>(r) * w, nullptr);
  }
  png_read_end(png, nullptr);
  png_destroy_read_struct(&png, &info, nullptr);
  out = std::move(img);
  return true;
}

}  // namespace

bool write_image(const std::string& path, const std::uint8_t* pixels, int width, int height,
                 int channels, std::size_t stride, std::string& why) {
  const bool pgm = ends_with(path, ".pgm");
  if (!pgm && !ends_with(path, ".png")) {
    why = "expected a .pgm or .png file name";
    return false;
  }
  if ((pgm && channels != 1) || (channels != 1 && channels != 3)) {
    why = "PGM takes grey images only";
    return false;
  }
  File f(std::fopen(path.c_str(), "wb"));
  if (!f) {
    why = core::errno_string(errno);
    return false;
  }
  const bool ok = pgm ? write_pgm(f.get(), pixels, width, height, stride)
                      : write_png(f.get(), pixels, width, height, channels, stride, why);
  if (!ok && why.empty()) why = "write failed";
  if (std::fclose(f.release()) != 0 && ok) {
    why = core::errno_string(errno);
    return false;
  }
  return ok;
}

bool read_grey_image(const std::string& path, Image8& out, std::string& why) {
  File f(std::fopen(path.c_str(), "rb"));
  if (!f) {
    why = core::errno_string(errno);
    return false;
  }
  unsigned char sig[8] = {};
  const std::size_t n = std::fread(sig, 1, sizeof sig, f.get());
  std::rewind(f.get());
  if (n == sizeof sig && png_sig_cmp(sig, 0, sizeof sig) == 0) return read_png(f.get(), out, why);
  return read_pgm(f.get(), out, why);
}

}  // namespace strider::app
