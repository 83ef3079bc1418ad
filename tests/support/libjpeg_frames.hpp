#pragma once
// JPEG frames made with libjpeg-turbo for the tests, the fuzz seeds and the bench: libjpeg writes
// the standard Huffman tables unless it optimises them, so a frame with its DHT cut out is what
// a UVC camera sends as MJPG.
// clang-format off
#include <cstdio>
#include <jpeglib.h>
// clang-format on

#include <cstddef>
#include <cstdint>
#include <cstdlib>
#include <vector>

namespace strider::test {

struct JpegEncodeOptions {
  int h = 2, v = 1;  // luma sampling; chroma 1 x 1
  int quality = 85;
  unsigned restart = 0;  // MCUs
  bool grey = false;
  bool progressive = false;
  bool baseline = true;  // false lets tables take 16-bit values
};

// `pixels`: w x h x 3 bytes in `colour_space` (JCS_EXT_BGR or JCS_RGB).
inline std::vector<std::uint8_t> encode_jpeg(const std::uint8_t* pixels, int w, int h,
                                             const JpegEncodeOptions& o,
                                             J_COLOR_SPACE colour_space = JCS_EXT_BGR) {
  jpeg_compress_struct c{};
  jpeg_error_mgr err{};
  c.err = jpeg_std_error(&err);
  jpeg_create_compress(&c);
  unsigned char* out = nullptr;
  unsigned long out_size = 0;
  jpeg_mem_dest(&c, &out, &out_size);
  c.image_width = static_cast<JDIMENSION>(w);
  c.image_height = static_cast<JDIMENSION>(h);
  c.input_components = 3;
  c.in_color_space = colour_space;
  jpeg_set_defaults(&c);
  if (o.grey) jpeg_set_colorspace(&c, JCS_GRAYSCALE);
  jpeg_set_quality(&c, o.quality, o.baseline ? TRUE : FALSE);
  if (!o.grey) {
    c.comp_info[0].h_samp_factor = o.h;
    c.comp_info[0].v_samp_factor = o.v;
  }
  c.restart_interval = o.restart;
  if (o.progressive) jpeg_simple_progression(&c);
  jpeg_start_compress(&c, TRUE);
  while (c.next_scanline < c.image_height) {
    JSAMPROW r = const_cast<JSAMPROW>(pixels + static_cast<std::size_t>(c.next_scanline) * w * 3);
    jpeg_write_scanlines(&c, &r, 1);
  }
  jpeg_finish_compress(&c);
  std::vector<std::uint8_t> data(out, out + out_size);
  jpeg_destroy_compress(&c);
  std::free(out);
  return data;
}

// The frame with its DHT segments cut out.
inline std::vector<std::uint8_t> strip_dht(const std::vector<std::uint8_t>& jpg) {
  std::vector<std::uint8_t> out(jpg.begin(), jpg.begin() + 2);
  std::size_t pos = 2;
  while (pos + 4 <= jpg.size()) {
    const std::uint8_t m = jpg[pos + 1];
    const std::size_t len = (static_cast<std::size_t>(jpg[pos + 2]) << 8) | jpg[pos + 3];
    if (m == 0xDA) {
      out.insert(out.end(), jpg.begin() + static_cast<std::ptrdiff_t>(pos), jpg.end());
      break;
    }
    if (m != 0xC4) {
      out.insert(out.end(), jpg.begin() + static_cast<std::ptrdiff_t>(pos),
                 jpg.begin() + static_cast<std::ptrdiff_t>(pos + 2 + len));
    }
    pos += 2 + len;
  }
  return out;
}

}  // namespace strider::test
