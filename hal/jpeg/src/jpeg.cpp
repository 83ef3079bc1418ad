#include "strider/hal/jpeg/jpeg.hpp"

#include <algorithm>
#include <cmath>
#include <cstring>

namespace strider::hal::jpeg {

namespace {

// Zig-zag position k -> natural (row-major) index.
constexpr std::uint8_t kNatural[64] = {
    0,  1,  8,  16, 9,  2,  3,  10, 17, 24, 32, 25, 18, 11, 4,  5,  12, 19, 26, 33, 40, 48,
    41, 34, 27, 20, 13, 6,  7,  14, 21, 28, 35, 42, 49, 56, 57, 50, 43, 36, 29, 22, 15, 23,
    30, 37, 44, 51, 58, 59, 52, 45, 38, 31, 39, 46, 53, 60, 61, 54, 47, 55, 62, 63};

// The standard Huffman tables (T.81 Annex K.3), which MJPG frames without DHT assume.
constexpr std::uint8_t kDcLumaCounts[16] = {0, 1, 5, 1, 1, 1, 1, 1, 1, 0, 0, 0, 0, 0, 0, 0};
constexpr std::uint8_t kDcChromaCounts[16] = {0, 3, 1, 1, 1, 1, 1, 1, 1, 1, 1, 0, 0, 0, 0, 0};
constexpr std::uint8_t kDcValues[12] = {0, 1, 2, 3, 4, 5, 6, 7, 8, 9, 10, 11};
constexpr std::uint8_t kAcLumaCounts[16] = {0, 2, 1, 3, 3, 2, 4, 3, 5, 5, 4, 4, 0, 0, 1, 0x7d};
constexpr std::uint8_t kAcLumaValues[162] = {
    0x01, 0x02, 0x03, 0x00, 0x04, 0x11, 0x05, 0x12, 0x21, 0x31, 0x41, 0x06, 0x13, 0x51, 0x61,
    0x07, 0x22, 0x71, 0x14, 0x32, 0x81, 0x91, 0xa1, 0x08, 0x23, 0x42, 0xb1, 0xc1, 0x15, 0x52,
    0xd1, 0xf0, 0x24, 0x33, 0x62, 0x72, 0x82, 0x09, 0x0a, 0x16, 0x17, 0x18, 0x19, 0x1a, 0x25,
    0x26, 0x27, 0x28, 0x29, 0x2a, 0x34, 0x35, 0x36, 0x37, 0x38, 0x39, 0x3a, 0x43, 0x44, 0x45,
    0x46, 0x47, 0x48, 0x49, 0x4a, 0x53, 0x54, 0x55, 0x56, 0x57, 0x58, 0x59, 0x5a, 0x63, 0x64,
    0x65, 0x66, 0x67, 0x68, 0x69, 0x6a, 0x73, 0x74, 0x75, 0x76, 0x77, 0x78, 0x79, 0x7a, 0x83,
    0x84, 0x85, 0x86, 0x87, 0x88, 0x89, 0x8a, 0x92, 0x93, 0x94, 0x95, 0x96, 0x97, 0x98, 0x99,
    0x9a, 0xa2, 0xa3, 0xa4, 0xa5, 0xa6, 0xa7, 0xa8, 0xa9, 0xaa, 0xb2, 0xb3, 0xb4, 0xb5, 0xb6,
    0xb7, 0xb8, 0xb9, 0xba, 0xc2, 0xc3, 0xc4, 0xc5, 0xc6, 0xc7, 0xc8, 0xc9, 0xca, 0xd2, 0xd3,
    0xd4, 0xd5, 0xd6, 0xd7, 0xd8, 0xd9, 0xda, 0xe1, 0xe2, 0xe3, 0xe4, 0xe5, 0xe6, 0xe7, 0xe8,
    0xe9, 0xea, 0xf1, 0xf2, 0xf3, 0xf4, 0xf5, 0xf6, 0xf7, 0xf8, 0xf9, 0xfa};
constexpr std::uint8_t kAcChromaCounts[16] = {0, 2, 1, 2, 4, 4, 3, 4, 7, 5, 4, 4, 0, 1, 2, 0x77};
constexpr std::uint8_t kAcChromaValues[162] = {
    0x00, 0x01, 0x02, 0x03, 0x11, 0x04, 0x05, 0x21, 0x31, 0x06, 0x12, 0x41, 0x51, 0x07, 0x61,
    0x71, 0x13, 0x22, 0x32, 0x81, 0x08, 0x14, 0x42, 0x91, 0xa1, 0xb1, 0xc1, 0x09, 0x23, 0x33,
    0x52, 0xf0, 0x15, 0x62, 0x72, 0xd1, 0x0a, 0x16, 0x24, 0x34, 0xe1, 0x25, 0xf1, 0x17, 0x18,
    0x19, 0x1a, 0x26, 0x27, 0x28, 0x29, 0x2a, 0x35, 0x36, 0x37, 0x38, 0x39, 0x3a, 0x43, 0x44,
    0x45, 0x46, 0x47, 0x48, 0x49, 0x4a, 0x53, 0x54, 0x55, 0x56, 0x57, 0x58, 0x59, 0x5a, 0x63,
    0x64, 0x65, 0x66, 0x67, 0x68, 0x69, 0x6a, 0x73, 0x74, 0x75, 0x76, 0x77, 0x78, 0x79, 0x7a,
    0x82, 0x83, 0x84, 0x85, 0x86, 0x87, 0x88, 0x89, 0x8a, 0x92, 0x93, 0x94, 0x95, 0x96, 0x97,
    0x98, 0x99, 0x9a, 0xa2, 0xa3, 0xa4, 0xa5, 0xa6, 0xa7, 0xa8, 0xa9, 0xaa, 0xb2, 0xb3, 0xb4,
    0xb5, 0xb6, 0xb7, 0xb8, 0xb9, 0xba, 0xc2, 0xc3, 0xc4, 0xc5, 0xc6, 0xc7, 0xc8, 0xc9, 0xca,
    0xd2, 0xd3, 0xd4, 0xd5, 0xd6, 0xd7, 0xd8, 0xd9, 0xda, 0xe2, 0xe3, 0xe4, 0xe5, 0xe6, 0xe7,
    0xe8, 0xe9, 0xea, 0xf2, 0xf3, 0xf4, 0xf5, 0xf6, 0xf7, 0xf8, 0xf9, 0xfa};

constexpr std::uint32_t kMaxSide = 8192;

std::uint16_t be16(const std::uint8_t* p) {
  return static_cast<std::uint16_t>((p[0] << 8) | p[1]);
}

std::uint8_t clamp8(int v) {
  return static_cast<std::uint8_t>(v < 0 ? 0 : (v > 255 ? 255 : v));
}

// The AAN scale factors: the scaled 1-D IDCT below needs coefficient (v, u) multiplied by
// s[v] s[u] / 8, with s[0] = 1 and s[k] = sqrt(2) cos(k pi / 16). Folded into the
// dequantisation table, so the transform itself has 5 multiplications per 8 points.
struct AanScale {
  float s[64];
  AanScale() : s{} {
    double f[8];
    for (int k = 0; k < 8; ++k) f[k] = k == 0 ? 1.0 : std::sqrt(2.0) * std::cos(k * M_PI / 16.0);
    for (int v = 0; v < 8; ++v) {
      for (int u = 0; u < 8; ++u) s[v * 8 + u] = static_cast<float>(f[v] * f[u] / 8.0);
    }
  }
};
const AanScale kAan;

// One scaled 8-point IDCT (Arai, Agui and Nakajima's factorisation): input and output
// `step` floats apart.
inline void idct_1d(const float* in, std::ptrdiff_t is, float* out, std::ptrdiff_t os) {
  // Even part.
  float t0 = in[0], t1 = in[2 * is], t2 = in[4 * is], t3 = in[6 * is];
  const float t10 = t0 + t2, t11 = t0 - t2;
  const float t13 = t1 + t3, t12 = (t1 - t3) * 1.414213562F - t13;
  t0 = t10 + t13;
  t3 = t10 - t13;
  t1 = t11 + t12;
  t2 = t11 - t12;
  // Odd part.
  const float i1 = in[is], i3 = in[3 * is], i5 = in[5 * is], i7 = in[7 * is];
  const float z13 = i5 + i3, z10 = i5 - i3, z11 = i1 + i7, z12 = i1 - i7;
  const float t7 = z11 + z13;
  const float o11 = (z11 - z13) * 1.414213562F;
  const float z5 = (z10 + z12) * 1.847759065F;
  const float o10 = z5 - z12 * 1.082392200F;
  const float o12 = z5 - z10 * 2.613125930F;
  const float t6 = o12 - t7, t5 = o11 - t6, t4 = o10 - t5;
  out[0] = t0 + t7;
  out[7 * os] = t0 - t7;
  out[os] = t1 + t6;
  out[6 * os] = t1 - t6;
  out[2 * os] = t2 + t5;
  out[5 * os] = t2 - t5;
  out[3 * os] = t3 + t4;
  out[4 * os] = t3 - t4;
}

// The IDCT of one block of AAN-scaled coefficients (natural order) into 8 rows of `stride`
// samples. `dc_only`: every AC coefficient is zero, the block is flat.
void idct_block(const float* coef, bool dc_only, std::uint8_t* out, std::uint32_t stride) {
  if (dc_only) {
    const std::uint8_t v = clamp8(static_cast<int>(coef[0] + 128.5F));
    for (int y = 0; y < 8; ++y) std::memset(out + static_cast<std::size_t>(y) * stride, v, 8);
    return;
  }
  float tmp[64];
  for (int u = 0; u < 8; ++u) {
    const float* c = coef + u;
    if (c[8] == 0.0F && c[16] == 0.0F && c[24] == 0.0F && c[32] == 0.0F && c[40] == 0.0F &&
        c[48] == 0.0F && c[56] == 0.0F) {
      for (int y = 0; y < 8; ++y) tmp[y * 8 + u] = c[0];  // a column without AC is flat
      continue;
    }
    idct_1d(c, 8, tmp + u, 8);
  }
  float row[8];
  for (int y = 0; y < 8; ++y) {
    idct_1d(tmp + static_cast<std::ptrdiff_t>(y) * 8, 1, row, 1);
    std::uint8_t* o = out + static_cast<std::size_t>(y) * stride;
    // Truncating x + 128.5 rounds to nearest; below 0 it truncates towards 0, which clamps.
    for (int x = 0; x < 8; ++x) o[x] = clamp8(static_cast<int>(row[x] + 128.5F));
  }
}

// MSB-first bit reader over entropy-coded data: stuffed 0xFF00 bytes unstuffed, and zero bytes
// fed past a marker or the end so a decoder reading too far is caught by padded_past().
class BitReader {
 public:
  BitReader(const std::uint8_t* data, std::size_t size, std::size_t pos)
      : data_(data), size_(size), pos_(pos) {}

  void fill() {
    while (bits_ <= 56) {
      std::uint8_t b = 0;
      if (!at_marker_ && pos_ < size_) {
        b = data_[pos_];
        if (b == 0xFF) {
          if (pos_ + 1 < size_ && data_[pos_ + 1] == 0x00) {
            pos_ += 2;
          } else {
            at_marker_ = true;  // a marker (or the end): not consumed
            b = 0;
            ++padded_;
          }
        } else {
          ++pos_;
        }
      } else {
        at_marker_ = true;
        ++padded_;
      }
      buf_ |= static_cast<std::uint64_t>(b) << (56 - bits_);
      bits_ += 8;
    }
  }
  [[nodiscard]] std::uint32_t peek(int n) const {
    return static_cast<std::uint32_t>(buf_ >> (64 - n));
  }
  void skip(int n) {
    buf_ <<= n;
    bits_ -= n;
  }
  [[nodiscard]] std::int32_t receive(int n) {
    if (n == 0) return 0;
    const auto v = static_cast<std::int32_t>(peek(n));
    skip(n);
    return v;
  }
  // True when bits past the real data have been consumed.
  [[nodiscard]] bool padded_past() const { return bits_ < padded_ * 8; }
  // At a restart: drops the buffered bits and consumes the marker that must follow.
  [[nodiscard]] bool restart(std::uint8_t expect) {
    buf_ = 0;
    bits_ = 0;
    padded_ = 0;
    at_marker_ = false;
    while (pos_ < size_ && data_[pos_] != 0xFF) ++pos_;  // tolerate junk before the marker
    while (pos_ + 1 < size_ && data_[pos_ + 1] == 0xFF) ++pos_;
    if (pos_ + 1 >= size_ || data_[pos_ + 1] != expect) return false;
    pos_ += 2;
    return true;
  }

 private:
  const std::uint8_t* data_;
  std::size_t size_;
  std::size_t pos_;
  std::uint64_t buf_ = 0;
  int bits_ = 0;
  int padded_ = 0;
  bool at_marker_ = false;
};

// One Huffman symbol, or -1 for a code not in the table. The reader must hold >= 16 bits.
int decode_symbol(BitReader& br, const JpegDecoder::Huffman& h) {
  const std::uint32_t idx = br.peek(9);
  if (h.fast_len[idx] != 0) {
    br.skip(h.fast_len[idx]);
    return h.fast_val[idx];
  }
  for (int len = 10; len <= 16; ++len) {
    const auto code = static_cast<std::int32_t>(br.peek(len));
    if (code <= h.max_code[len]) {
      br.skip(len);
      return h.values[h.val_offset[len] + code];
    }
  }
  return -1;
}

std::int32_t extend(std::int32_t v, int s) {
  return s == 0 || v >= (1 << (s - 1)) ? v : v - (1 << s) + 1;
}

struct Defaults {
  JpegDecoder::Huffman dc[2], ac[2];
  Defaults() : dc{}, ac{} {
    (void)build_huffman(kDcLumaCounts, kDcValues, 12, dc[0]);
    (void)build_huffman(kDcChromaCounts, kDcValues, 12, dc[1]);
    (void)build_huffman(kAcLumaCounts, kAcLumaValues, 162, ac[0]);
    (void)build_huffman(kAcChromaCounts, kAcChromaValues, 162, ac[1]);
  }
};
const Defaults kDefaults;

}  // namespace

const char* to_string(JpegError e) {
  switch (e) {
    case JpegError::kNone:
      return "none";
    case JpegError::kNotJpeg:
      return "not_jpeg";
    case JpegError::kTruncated:
      return "truncated";
    case JpegError::kBadSegment:
      return "bad_segment";
    case JpegError::kUnsupported:
      return "unsupported";
    case JpegError::kSize:
      return "size";
    case JpegError::kMissingTable:
      return "missing_table";
    case JpegError::kBadTable:
      return "bad_table";
    case JpegError::kBadCode:
      return "bad_code";
    case JpegError::kBadRestart:
      return "bad_restart";
    case JpegError::kCount:
      break;
  }
  return "?";
}

bool build_huffman(const std::uint8_t counts[16], const std::uint8_t* values, std::size_t n_values,
                   JpegDecoder::Huffman& out) {
  std::size_t total = 0;
  for (int i = 0; i < 16; ++i) total += counts[i];
  if (total > 256 || total != n_values) return false;
  std::memset(out.fast_len, 0, sizeof out.fast_len);
  std::memcpy(out.values, values, total);
  std::int32_t code = 0;
  std::int32_t k = 0;
  for (int len = 1; len <= 16; ++len) {
    const int n = counts[len - 1];
    if (code + n > (1 << len)) return false;  // over-subscribed: checked before any write
    out.val_offset[len] = k - code;
    for (int i = 0; i < n; ++i, ++code, ++k) {
      if (len <= 9) {
        // Every 9-bit prefix starting with this code.
        const int shift = 9 - len;
        for (int f = 0; f < (1 << shift); ++f) {
          const auto idx = static_cast<std::size_t>((code << shift) | f);
          out.fast_len[idx] = static_cast<std::uint8_t>(len);
          out.fast_val[idx] = values[k];
        }
      }
    }
    out.max_code[len] = n > 0 ? code - 1 : -1;
    code <<= 1;
  }
  out.max_code[0] = -1;
  out.max_code[17] = 0x7fffffff;
  out.defined = true;
  return true;
}

bool JpegDecoder::init(core::Arena& arena, std::uint32_t max_width, std::uint32_t max_height) {
  if (max_width == 0 || max_height == 0 || max_width > kMaxSide || max_height > kMaxSide) {
    return false;
  }
  max_width_ = max_width;
  max_height_ = max_height;
  // Each component's MCU row: at most (width rounded up to 16) x 16 samples.
  const std::size_t row = static_cast<std::size_t>((max_width + 15) / 16 * 16) * 16;
  rows_bytes_ = 3 * row;
  rows_ = arena.allocate<std::uint8_t>(rows_bytes_);
  return rows_ != nullptr;
}

JpegError JpegDecoder::fail(JpegError e, const char* why) {
  detail_ = why;
  return e;
}

JpegError JpegDecoder::parse_headers(const std::uint8_t* data, std::size_t size,
                                     std::size_t& scan_start) {
  info_ = JpegInfo{};
  detail_ = "";
  std::fill(std::begin(quant_defined_), std::end(quant_defined_), false);
  dc_[0] = kDefaults.dc[0];
  dc_[1] = kDefaults.dc[1];
  ac_[0] = kDefaults.ac[0];
  ac_[1] = kDefaults.ac[1];
  dc_[2].defined = dc_[3].defined = ac_[2].defined = ac_[3].defined = false;
  bool saw_dht = false, saw_sof = false;
  if (size < 4 || data[0] != 0xFF || data[1] != 0xD8) return fail(JpegError::kNotJpeg, "no SOI");
  std::size_t pos = 2;
  for (;;) {
    if (pos >= size) return fail(JpegError::kTruncated, "the data ends before a scan");
    if (data[pos] != 0xFF) return fail(JpegError::kBadSegment, "expected a marker");
    while (pos < size && data[pos] == 0xFF) ++pos;  // fill bytes
    if (pos >= size) return fail(JpegError::kTruncated, "the data ends in a marker");
    const std::uint8_t m = data[pos++];
    if (m == 0x01 || (m >= 0xD0 && m <= 0xD7)) continue;  // no length
    if (m == 0xD8) return fail(JpegError::kBadSegment, "a second SOI");
    if (m == 0xD9) return fail(JpegError::kBadSegment, "EOI before any scan");
    if (pos + 2 > size) return fail(JpegError::kTruncated, "the data ends in a segment length");
    const std::size_t len = be16(data + pos);
    if (len < 2) return fail(JpegError::kBadSegment, "a segment length below 2");
    if (pos + len > size) return fail(JpegError::kTruncated, "the data ends inside a segment");
    const std::uint8_t* s = data + pos + 2;
    const std::size_t n = len - 2;
    switch (m) {
      case 0xC0:
      case 0xC1: {
        if (saw_sof) return fail(JpegError::kBadSegment, "a second SOF");
        saw_sof = true;
        if (n < 6) return fail(JpegError::kBadSegment, "SOF too short");
        if (s[0] != 8) return fail(JpegError::kUnsupported, "samples of other than 8 bits");
        info_.height = be16(s + 1);
        info_.width = be16(s + 3);
        info_.components = s[5];
        if (info_.height == 0) return fail(JpegError::kUnsupported, "a height given by DNL");
        if (info_.width == 0) return fail(JpegError::kBadSegment, "SOF width 0");
        if (info_.components != 1 && info_.components != 3) {
          return fail(JpegError::kUnsupported, "other than 1 or 3 components");
        }
        if (n != 6 + 3u * info_.components) return fail(JpegError::kBadSegment, "SOF length");
        for (std::size_t c = 0; c < info_.components; ++c) {
          Component& k = comp_[c];
          k.id = s[6 + 3 * c];
          k.h = static_cast<std::uint8_t>(s[7 + 3 * c] >> 4);
          k.v = static_cast<std::uint8_t>(s[7 + 3 * c] & 15);
          k.tq = s[8 + 3 * c];
          if (k.h == 0 || k.v == 0 || k.tq > 3) {
            return fail(JpegError::kBadSegment, "SOF sampling factor 0 or table above 3");
          }
          if (k.h > 2 || k.v > 2) return fail(JpegError::kUnsupported, "sampling factors above 2");
          for (std::size_t o = 0; o < c; ++o) {
            if (comp_[o].id == k.id) return fail(JpegError::kBadSegment, "a repeated component id");
          }
          if (info_.components == 1) k.h = k.v = 1;  // one component: one block per MCU
          info_.h[c] = k.h;
          info_.v[c] = k.v;
        }
        break;
      }
      case 0xC2:
      case 0xC6:
      case 0xCA:
      case 0xCE:
        return fail(JpegError::kUnsupported, "progressive coding");
      case 0xC3:
      case 0xC7:
      case 0xCB:
      case 0xCF:
        return fail(JpegError::kUnsupported, "lossless coding");
      case 0xC5:
        return fail(JpegError::kUnsupported, "hierarchical coding");
      case 0xC9:
      case 0xCD:
        return fail(JpegError::kUnsupported, "arithmetic coding");
      case 0xCC:
        return fail(JpegError::kUnsupported, "arithmetic coding tables");
      case 0xC4: {
        saw_dht = true;
        std::size_t i = 0;
        while (i < n) {
          if (i + 17 > n) return fail(JpegError::kBadSegment, "DHT too short");
          const std::uint8_t tc = s[i] >> 4, th = s[i] & 15;
          if (tc > 1 || th > 3) return fail(JpegError::kBadSegment, "DHT class or id");
          std::size_t total = 0;
          for (int b = 0; b < 16; ++b) total += s[i + 1 + b];
          if (total > 256 || i + 17 + total > n) {
            return fail(JpegError::kBadSegment, "DHT value count");
          }
          Huffman& h = tc == 0 ? dc_[th] : ac_[th];
          if (!build_huffman(s + i + 1, s + i + 17, total, h)) {
            h.defined = false;
            return fail(JpegError::kBadTable, "a Huffman table over-subscribes its codes");
          }
          i += 17 + total;
        }
        break;
      }
      case 0xDB: {
        std::size_t i = 0;
        while (i < n) {
          const std::uint8_t pq = s[i] >> 4, tq = s[i] & 15;
          if (pq > 1 || tq > 3) return fail(JpegError::kBadSegment, "DQT precision or id");
          const std::size_t bytes = pq == 0 ? 64 : 128;
          if (i + 1 + bytes > n) return fail(JpegError::kBadSegment, "DQT too short");
          for (std::size_t k = 0; k < 64; ++k) {
            const std::uint16_t q = pq == 0 ? s[i + 1 + k] : be16(s + i + 1 + 2 * k);
            quant_[tq][kNatural[k]] = static_cast<float>(q) * kAan.s[kNatural[k]];
          }
          quant_defined_[tq] = true;
          i += 1 + bytes;
        }
        break;
      }
      case 0xDD:
        if (n != 2) return fail(JpegError::kBadSegment, "DRI length");
        info_.restart_interval = be16(s);
        break;
      case 0xDA: {
        if (!saw_sof) return fail(JpegError::kBadSegment, "SOS before SOF");
        if (n < 1 || n != 4 + 2u * s[0]) return fail(JpegError::kBadSegment, "SOS length");
        if (s[0] != info_.components) {
          return fail(JpegError::kUnsupported, "a scan of fewer components (multi-scan)");
        }
        bool seen[3] = {};
        for (std::size_t c = 0; c < s[0]; ++c) {
          const std::uint8_t id = s[1 + 2 * c];
          std::size_t k = 0;
          while (k < info_.components && comp_[k].id != id) ++k;
          if (k == info_.components || seen[k]) {
            return fail(JpegError::kBadSegment, "SOS names an unknown or repeated component");
          }
          seen[k] = true;
          comp_[k].td = s[2 + 2 * c] >> 4;
          comp_[k].ta = s[2 + 2 * c] & 15;
          if (comp_[k].td > 3 || comp_[k].ta > 3) {
            return fail(JpegError::kBadSegment, "SOS table id");
          }
          if (!quant_defined_[comp_[k].tq]) {
            return fail(JpegError::kMissingTable, "a quantisation table never defined");
          }
          if (!dc_[comp_[k].td].defined || !ac_[comp_[k].ta].defined) {
            return fail(JpegError::kMissingTable, "a Huffman table never defined");
          }
        }
        const std::uint8_t* t = s + 1 + 2 * static_cast<std::size_t>(s[0]);
        if (t[0] != 0 || t[1] != 63 || t[2] != 0) {
          return fail(JpegError::kUnsupported,
                      "a spectral selection or approximation (progressive)");
        }
        info_.default_tables = !saw_dht;
        scan_start = pos + len;
        return JpegError::kNone;
      }
      default:
        // APPn, COM, DNL and the reserved ones: skipped by their length.
        if (m < 0xC0) return fail(JpegError::kBadSegment, "an unknown marker");
        break;
    }
    pos += len;
  }
}

JpegError JpegDecoder::probe(const std::uint8_t* data, std::size_t size, JpegInfo& info) {
  std::size_t start = 0;
  const JpegError e = parse_headers(data, size, start);
  info = info_;
  return e;
}

JpegError JpegDecoder::decode(const std::uint8_t* data, std::size_t size, std::uint8_t* bgr,
                              std::uint32_t width, std::uint32_t height, std::size_t stride) {
  if (rows_ == nullptr) return fail(JpegError::kSize, "the decoder has no memory (init)");
  std::size_t start = 0;
  if (const JpegError e = parse_headers(data, size, start); e != JpegError::kNone) return e;
  if (info_.width != width || info_.height != height) {
    return fail(JpegError::kSize, "the frame's size differs from the image's");
  }
  if (width > max_width_ || height > max_height_ || stride < 3 * static_cast<std::size_t>(width)) {
    return fail(JpegError::kSize, "the frame exceeds the decoder's init size");
  }
  return decode_scan(data, size, start, bgr, stride);
}

JpegError JpegDecoder::decode_scan(const std::uint8_t* data, std::size_t size, std::size_t start,
                                   std::uint8_t* bgr, std::size_t stride) {
  const std::uint32_t w = info_.width, h = info_.height;
  const std::size_t nc = info_.components;
  std::uint8_t hmax = 1, vmax = 1;
  for (std::size_t c = 0; c < nc; ++c) {
    hmax = std::max(hmax, comp_[c].h);
    vmax = std::max(vmax, comp_[c].v);
  }
  const std::uint32_t mcu_w = 8u * hmax, mcu_h = 8u * vmax;
  const std::uint32_t mcux = (w + mcu_w - 1) / mcu_w, mcuy = (h + mcu_h - 1) / mcu_h;
  const std::size_t row_part = rows_bytes_ / 3;
  for (std::size_t c = 0; c < nc; ++c) {
    comp_[c].row = rows_ + c * row_part;
    comp_[c].row_stride = mcux * comp_[c].h * 8u;
    comp_[c].pred = 0;
  }
  BitReader br(data, size, start);
  const std::uint32_t interval = info_.restart_interval;
  std::uint32_t mcu = 0;
  std::uint8_t next_rst = 0;
  float coef[64];
  for (std::uint32_t my = 0; my < mcuy; ++my) {
    for (std::uint32_t mx = 0; mx < mcux; ++mx, ++mcu) {
      if (interval != 0 && mcu != 0 && mcu % interval == 0) {
        if (!br.restart(static_cast<std::uint8_t>(0xD0 + next_rst))) {
          return fail(JpegError::kBadRestart, "a restart marker missing or out of sequence");
        }
        next_rst = static_cast<std::uint8_t>((next_rst + 1) & 7);
        for (std::size_t c = 0; c < nc; ++c) comp_[c].pred = 0;
      }
      for (std::size_t c = 0; c < nc; ++c) {
        Component& k = comp_[c];
        const float* q = quant_[k.tq];
        const Huffman& dc = dc_[k.td];
        const Huffman& ac = ac_[k.ta];
        for (std::uint32_t by = 0; by < k.v; ++by) {
          for (std::uint32_t bx = 0; bx < k.h; ++bx) {
            std::fill(std::begin(coef), std::end(coef), 0.0F);
            br.fill();
            const int t = decode_symbol(br, dc);
            if (t < 0 || t > 15) return fail(JpegError::kBadCode, "a DC code not in its table");
            br.fill();
            k.pred += extend(br.receive(t), t);
            coef[0] = static_cast<float>(k.pred) * q[0];
            bool dc_only = true;
            for (int i = 1; i < 64;) {
              br.fill();
              const int rs = decode_symbol(br, ac);
              if (rs < 0) return fail(JpegError::kBadCode, "an AC code not in its table");
              const int r = rs >> 4, sz = rs & 15;
              if (sz == 0) {
                if (r != 15) break;  // end of block
                i += 16;
                continue;
              }
              i += r;
              if (i > 63) return fail(JpegError::kBadCode, "a coefficient past the block");
              const std::size_t nat = kNatural[i];
              coef[nat] = static_cast<float>(extend(br.receive(sz), sz)) * q[nat];
              dc_only = false;
              ++i;
            }
            idct_block(coef, dc_only,
                       k.row + static_cast<std::size_t>(by) * 8 * k.row_stride +
                           (static_cast<std::size_t>(mx) * k.h + bx) * 8,
                       k.row_stride);
          }
        }
      }
      if (br.padded_past()) return fail(JpegError::kTruncated, "the scan ends early");
    }
    // Colour conversion of this MCU row (JFIF full-range YCbCr, 16-bit fixed point).
    const std::uint32_t y0 = my * mcu_h;
    const std::uint32_t rows = std::min(mcu_h, h - y0);
    for (std::uint32_t r = 0; r < rows; ++r) {
      std::uint8_t* d = bgr + static_cast<std::size_t>(y0 + r) * stride;
      const Component& cy = comp_[0];
      const std::uint8_t* ys = cy.row + static_cast<std::size_t>(r * cy.v / vmax) * cy.row_stride;
      const int ysh = cy.h == hmax ? 0 : 1;
      if (nc == 1) {
        for (std::uint32_t x = 0; x < w; ++x, d += 3) d[0] = d[1] = d[2] = ys[x >> ysh];
        continue;
      }
      const Component& cb = comp_[1];
      const Component& cr = comp_[2];
      const std::uint8_t* bs = cb.row + static_cast<std::size_t>(r * cb.v / vmax) * cb.row_stride;
      const std::uint8_t* rs = cr.row + static_cast<std::size_t>(r * cr.v / vmax) * cr.row_stride;
      const int bsh = cb.h == hmax ? 0 : 1, rsh = cr.h == hmax ? 0 : 1;
      for (std::uint32_t x = 0; x < w; ++x, d += 3) {
        const int yv = ys[x >> ysh];
        const int u = bs[x >> bsh] - 128, v = rs[x >> rsh] - 128;
        d[0] = clamp8(yv + ((116130 * u + 32768) >> 16));
        d[1] = clamp8(yv + ((-22554 * u - 46802 * v + 32768) >> 16));
        d[2] = clamp8(yv + ((91881 * v + 32768) >> 16));
      }
    }
  }
  return JpegError::kNone;
}

}  // namespace strider::hal::jpeg
