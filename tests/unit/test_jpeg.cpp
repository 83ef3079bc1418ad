// The baseline JPEG decoder against libjpeg-turbo as the reference: libjpeg encodes synthetic
// frames (every sampling the decoder takes, restart intervals, 16-bit tables, frames without
// DHT as MJPG cameras send them) and decodes them with replicated chroma; Strider's decoder
// must agree within the rounding of two IDCTs. Then every bad input: truncation at each
// length, corrupt bytes, refused codings, wrong sizes.
#include <gtest/gtest.h>

// clang-format off
#include <cstdio>
#include <jpeglib.h>
// clang-format on

#include <cmath>
#include <cstdint>
#include <cstdlib>
#include <vector>

#include "libjpeg_frames.hpp"
#include "strider/core/arena.hpp"
#include "strider/hal/jpeg/jpeg.hpp"

#if STRIDER_COUNT_ALLOCATIONS
#include "counting_allocator.hpp"
#endif

namespace {

using strider::hal::jpeg::JpegDecoder;
using strider::hal::jpeg::JpegError;

using Bytes = std::vector<std::uint8_t>;

// A test picture with edges, gradients and texture in every channel (BGR8).
Bytes picture(int w, int h) {
  Bytes img(static_cast<std::size_t>(w) * h * 3);
  std::uint32_t rng = 12345;
  for (int y = 0; y < h; ++y) {
    for (int x = 0; x < w; ++x) {
      std::uint8_t* p = &img[(static_cast<std::size_t>(y) * w + x) * 3];
      rng = rng * 1664525U + 1013904223U;
      const int noise = static_cast<int>(rng >> 28) - 8;
      const bool disc = (x - w / 3) * (x - w / 3) + (y - h / 2) * (y - h / 2) < (h / 4) * (h / 4);
      p[0] = static_cast<std::uint8_t>(std::clamp(255 * x / w + noise, 0, 255));
      p[1] = static_cast<std::uint8_t>(disc ? 220 : std::clamp(255 * y / h, 0, 255));
      p[2] = static_cast<std::uint8_t>(((x / 7 + y / 5) % 2) != 0 ? 200 : 40);
    }
  }
  return img;
}

using EncodeOptions = strider::test::JpegEncodeOptions;

Bytes encode(const Bytes& bgr, int w, int h, const EncodeOptions& o) {
  return strider::test::encode_jpeg(bgr.data(), w, h, o);
}

// libjpeg's decode with replicated chroma (what Strider's decoder does).
Bytes reference(const Bytes& jpg, int w, int h) {
  jpeg_decompress_struct d{};
  jpeg_error_mgr err{};
  d.err = jpeg_std_error(&err);
  jpeg_create_decompress(&d);
  jpeg_mem_src(&d, jpg.data(), static_cast<unsigned long>(jpg.size()));
  (void)jpeg_read_header(&d, TRUE);
  d.out_color_space = JCS_EXT_BGR;
  d.do_fancy_upsampling = FALSE;
  d.dct_method = JDCT_FLOAT;
  jpeg_start_decompress(&d);
  Bytes img(static_cast<std::size_t>(w) * h * 3);
  while (d.output_scanline < d.output_height) {
    JSAMPROW r = &img[static_cast<std::size_t>(d.output_scanline) * w * 3];
    jpeg_read_scanlines(&d, &r, 1);
  }
  jpeg_finish_decompress(&d);
  jpeg_destroy_decompress(&d);
  return img;
}

using strider::test::strip_dht;

std::size_t find_marker(const Bytes& jpg, std::uint8_t m) {
  for (std::size_t i = 0; i + 1 < jpg.size(); ++i) {
    if (jpg[i] == 0xFF && jpg[i + 1] == m) return i;
  }
  return jpg.size();
}

struct Fixture {
  strider::core::Arena arena{"jpeg-test"};
  JpegDecoder dec;
  Fixture(std::uint32_t w = 1280, std::uint32_t h = 720) { EXPECT_TRUE(dec.init(arena, w, h)); }
};

void expect_close(const Bytes& a, const Bytes& b, const char* what) {
  ASSERT_EQ(a.size(), b.size());
  int worst = 0;
  double sum = 0;
  for (std::size_t i = 0; i < a.size(); ++i) {
    const int d = std::abs(static_cast<int>(a[i]) - static_cast<int>(b[i]));
    worst = std::max(worst, d);
    sum += d;
  }
  EXPECT_LE(worst, 3) << what;
  EXPECT_LT(sum / static_cast<double>(a.size()), 0.3) << what;
}

TEST(Jpeg, MatchesLibjpegForEverySampling) {
  Fixture f;
  struct Case {
    int w, h;
    EncodeOptions o;
    const char* what;
  };
  const Case cases[] = {
      {101, 67, {1, 1, 90}, "4:4:4"},
      {101, 67, {2, 1, 90}, "4:2:2"},
      {101, 67, {2, 2, 90}, "4:2:0"},
      {101, 67, {1, 2, 90}, "4:4:0"},
      {640, 480, {2, 1, 75}, "640x480 4:2:2"},
      {64, 48, {2, 2, 30, 3}, "restart every 3 MCUs"},
      {37, 29, {1, 1, 85, 1}, "restart every MCU"},
      {50, 40, {1, 1, 85, 0, true}, "grey"},
      {48, 40, {2, 2, 3, 0, false, false, false}, "16-bit quantisation (SOF1)"},
  };
  for (const Case& c : cases) {
    const Bytes img = picture(c.w, c.h);
    const Bytes jpg = encode(img, c.w, c.h, c.o);
    const Bytes want = reference(jpg, c.w, c.h);
    Bytes got(want.size(), 0);
    ASSERT_EQ(f.dec.decode(jpg.data(), jpg.size(), got.data(), static_cast<std::uint32_t>(c.w),
                           static_cast<std::uint32_t>(c.h), static_cast<std::size_t>(c.w) * 3),
              JpegError::kNone)
        << c.what << ": " << f.dec.detail();
    EXPECT_FALSE(f.dec.info().default_tables);
    expect_close(got, want, c.what);
    EXPECT_EQ(f.dec.info().restart_interval, c.o.restart);
  }
}

TEST(Jpeg, FramesWithoutDhtUseTheStandardTables) {
  // libjpeg writes the standard tables unless it optimises them, so its frame with DHT cut
  // out is what a UVC camera sends; decoding must not change.
  Fixture f;
  for (const EncodeOptions o : {EncodeOptions{2, 1, 80}, EncodeOptions{2, 2, 60, 4}}) {
    const Bytes img = picture(96, 64);
    const Bytes jpg = encode(img, 96, 64, o);
    const Bytes mjpg = strip_dht(jpg);
    ASSERT_LT(mjpg.size(), jpg.size());
    ASSERT_EQ(find_marker(mjpg, 0xC4), mjpg.size());
    const Bytes want = reference(jpg, 96, 64);
    Bytes got(want.size());
    ASSERT_EQ(f.dec.decode(mjpg.data(), mjpg.size(), got.data(), 96, 64, 96 * 3), JpegError::kNone)
        << f.dec.detail();
    EXPECT_TRUE(f.dec.info().default_tables);
    expect_close(got, want, "no DHT");
  }
}

TEST(Jpeg, WritesRowsAtTheCallersStride) {
  Fixture f;
  const Bytes img = picture(40, 24);
  const Bytes jpg = encode(img, 40, 24, {});
  const Bytes want = reference(jpg, 40, 24);
  const std::size_t stride = 40 * 3 + 17;
  Bytes got(stride * 24, 0xAB);
  ASSERT_EQ(f.dec.decode(jpg.data(), jpg.size(), got.data(), 40, 24, stride), JpegError::kNone);
  Bytes packed;
  for (std::size_t y = 0; y < 24; ++y) {
    packed.insert(packed.end(), got.begin() + static_cast<std::ptrdiff_t>(y * stride),
                  got.begin() + static_cast<std::ptrdiff_t>(y * stride + 120));
    for (std::size_t k = 120; k < stride; ++k) ASSERT_EQ(got[y * stride + k], 0xAB);
  }
  expect_close(packed, want, "strided");
}

TEST(Jpeg, ProbeReadsTheHeaders) {
  Fixture f;
  const Bytes jpg = encode(picture(33, 17), 33, 17, {2, 2, 80, 2});
  strider::hal::jpeg::JpegInfo info;
  ASSERT_EQ(f.dec.probe(jpg.data(), jpg.size(), info), JpegError::kNone);
  EXPECT_EQ(info.width, 33U);
  EXPECT_EQ(info.height, 17U);
  EXPECT_EQ(info.components, 3);
  EXPECT_EQ(info.h[0], 2);
  EXPECT_EQ(info.v[0], 2);
  EXPECT_EQ(info.h[1], 1);
  EXPECT_EQ(info.restart_interval, 2);
}

TEST(Jpeg, RefusesWhatItDoesNotDecodeByName) {
  Fixture f;
  const Bytes img = picture(32, 32);
  Bytes out(32 * 32 * 3);
  EncodeOptions prog;
  prog.progressive = true;
  const Bytes p = encode(img, 32, 32, prog);
  EXPECT_EQ(f.dec.decode(p.data(), p.size(), out.data(), 32, 32, 96), JpegError::kUnsupported);
  EXPECT_STREQ(f.dec.detail(), "progressive coding");

  const Bytes jpg = encode(img, 32, 32, {});
  EXPECT_EQ(f.dec.decode(jpg.data(), jpg.size(), out.data(), 32, 16, 96), JpegError::kSize);
  Bytes big(48 * 48 * 3);
  strider::core::Arena small_arena("small");
  JpegDecoder small;
  ASSERT_TRUE(small.init(small_arena, 16, 16));
  EXPECT_EQ(small.decode(jpg.data(), jpg.size(), out.data(), 32, 32, 96), JpegError::kSize);
  EXPECT_EQ(f.dec.decode(jpg.data(), jpg.size(), out.data(), 32, 32, 95), JpegError::kSize);

  // 12-bit samples: the SOF precision byte.
  Bytes twelve = jpg;
  twelve[find_marker(twelve, 0xC0) + 4] = 12;
  EXPECT_EQ(f.dec.decode(twelve.data(), twelve.size(), out.data(), 32, 32, 96),
            JpegError::kUnsupported);
  // Arithmetic coding: SOF9 in place of SOF0.
  Bytes arith = jpg;
  arith[find_marker(arith, 0xC0) + 1] = 0xC9;
  EXPECT_EQ(f.dec.decode(arith.data(), arith.size(), out.data(), 32, 32, 96),
            JpegError::kUnsupported);
  EXPECT_STREQ(f.dec.detail(), "arithmetic coding");
  // A height left to DNL.
  Bytes dnl = jpg;
  const std::size_t sof = find_marker(dnl, 0xC0);
  dnl[sof + 5] = dnl[sof + 6] = 0;
  EXPECT_EQ(f.dec.decode(dnl.data(), dnl.size(), out.data(), 32, 32, 96), JpegError::kUnsupported);
}

TEST(Jpeg, BadTablesAndMarkers) {
  Fixture f;
  const Bytes jpg = encode(picture(32, 32), 32, 32, {2, 2, 80, 2});
  Bytes out(32 * 32 * 3);
  auto run = [&](const Bytes& b) {
    return f.dec.decode(b.data(), b.size(), out.data(), 32, 32, 96);
  };
  ASSERT_EQ(run(jpg), JpegError::kNone);

  Bytes not_jpeg = jpg;
  not_jpeg[1] = 0xD9;
  EXPECT_EQ(run(not_jpeg), JpegError::kNotJpeg);

  // A DHT whose counts over-subscribe the code space: the luma DC table's one code of length
  // 2 moved to length 1 leaves 4 codes of length 3 for its 5.
  Bytes over = jpg;
  const std::size_t dht = find_marker(over, 0xC4);
  ASSERT_EQ(over[dht + 6], 1);
  over[dht + 5] = 1;
  over[dht + 6] = 0;
  EXPECT_EQ(run(over), JpegError::kBadTable) << f.dec.detail();

  // A scan naming a quantisation table that was never sent.
  Bytes missing = jpg;
  const std::size_t sof = find_marker(missing, 0xC0);
  missing[sof + 12] = 3;  // component 1's Tq
  EXPECT_EQ(run(missing), JpegError::kMissingTable);

  // A restart marker out of sequence.
  Bytes rst = jpg;
  const std::size_t r0 = find_marker(rst, 0xD0);
  ASSERT_LT(r0, rst.size());
  rst[r0 + 1] = 0xD3;
  EXPECT_EQ(run(rst), JpegError::kBadRestart);

  // A segment length that runs past the data, and a scan before any frame header.
  Bytes length = jpg;
  const std::size_t dqt = find_marker(length, 0xDB);
  length[dqt + 2] = 0xFF;
  EXPECT_EQ(run(length), JpegError::kTruncated);
  Bytes sos_first(jpg.begin(), jpg.begin() + 2);
  const std::size_t sos = find_marker(jpg, 0xDA);
  sos_first.insert(sos_first.end(), jpg.begin() + static_cast<std::ptrdiff_t>(sos), jpg.end());
  EXPECT_EQ(run(sos_first), JpegError::kBadSegment);
}

TEST(Jpeg, EveryTruncationIsAnErrorNeverACrash) {
  Fixture f;
  const Bytes jpg = encode(picture(48, 32), 48, 32, {2, 1, 85});
  Bytes out(48 * 32 * 3);
  const std::size_t scan = find_marker(jpg, 0xDA);
  // Cut anywhere before the last few bytes of entropy-coded data: an error. (The final bytes
  // can hold only end-of-block codes and padding, and the EOI is optional.)
  for (std::size_t n = 0; n + 16 < jpg.size(); ++n) {
    const Bytes cut(jpg.begin(), jpg.begin() + static_cast<std::ptrdiff_t>(n));
    const JpegError e = f.dec.decode(cut.data(), cut.size(), out.data(), 48, 32, 48 * 3);
    EXPECT_NE(e, JpegError::kNone) << "cut at " << n;
    if (n > scan + 20) {
      EXPECT_EQ(e, JpegError::kTruncated) << "cut at " << n;
    }
  }
}

TEST(Jpeg, CorruptEntropyDataNeverCrashes) {
  Fixture f;
  const Bytes jpg = encode(picture(64, 48), 64, 48, {2, 2, 70, 4});
  Bytes out(64 * 48 * 3);
  const std::size_t scan = find_marker(jpg, 0xDA) + 14;
  std::uint32_t rng = 7;
  int failed = 0;
  for (int trial = 0; trial < 500; ++trial) {
    Bytes b = jpg;
    for (int k = 0; k < 3; ++k) {
      rng = rng * 1664525U + 1013904223U;
      b[scan + (rng >> 8) % (b.size() - scan)] ^= static_cast<std::uint8_t>(rng >> 24 | 1);
    }
    failed += f.dec.decode(b.data(), b.size(), out.data(), 64, 48, 64 * 3) != JpegError::kNone;
  }
  EXPECT_GT(failed, 0);  // some corruptions are caught, none crash (run under asan too)
}

#if STRIDER_COUNT_ALLOCATIONS
TEST(Jpeg, DecodingAllocatesNothing) {
  Fixture f;
  const Bytes jpg = strip_dht(encode(picture(320, 240), 320, 240, {2, 1, 80, 5}));
  Bytes out(320 * 240 * 3);
  strider::test::g_allocations = 0;
  strider::test::g_count_allocations = true;
  JpegError e = JpegError::kNone;
  for (int i = 0; i < 5; ++i) e = f.dec.decode(jpg.data(), jpg.size(), out.data(), 320, 240, 960);
  strider::test::g_count_allocations = false;
  EXPECT_EQ(e, JpegError::kNone);
  EXPECT_EQ(strider::test::g_allocations.load(), 0U);
}
#endif

}  // namespace
