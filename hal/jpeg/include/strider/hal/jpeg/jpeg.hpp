#pragma once
// Baseline JPEG decoding in fixed memory, for MJPG cameras. libjpeg and OpenCV allocate per
// frame; this decoder takes its working memory (one MCU row per component) from an arena at
// init and writes BGR8 into the caller's image.
//
// Supported: SOF0 / SOF1 with 8-bit samples, 1 (grey) or 3 (YCbCr) components in one
// interleaved scan, sampling factors 1 or 2 (4:4:4, 4:2:2, 4:2:0, 4:4:0), DQT 8- and 16-bit,
// DRI / RSTn, and frames without DHT, which MJPG cameras send expecting the standard tables
// (ITU-T T.81 Annex K.3). Refused by name: progressive, lossless, arithmetic and hierarchical
// coding, 12-bit samples, multi-scan baseline, DNL heights. Chroma is upsampled by replication.
#include <cstddef>
#include <cstdint>

#include "strider/core/arena.hpp"

namespace strider::hal::jpeg {

enum class JpegError : std::uint8_t {
  kNone,
  kNotJpeg,       // no SOI at the start
  kTruncated,     // the data ends inside a segment or the entropy-coded scan
  kBadSegment,    // a marker segment's length or fields are inconsistent
  kUnsupported,   // a valid JPEG this decoder does not handle (named in detail())
  kSize,          // the frame's size differs from the caller's image, or exceeds init's
  kMissingTable,  // a scan names a quantisation table that was never defined
  kBadTable,      // a Huffman table that over-subscribes its code space
  kBadCode,       // a Huffman code not in its table, or a coefficient past the block
  kBadRestart,    // a restart marker missing or out of sequence
  kCount
};
[[nodiscard]] const char* to_string(JpegError e);

struct JpegInfo {
  std::uint32_t width = 0;
  std::uint32_t height = 0;
  std::uint8_t components = 0;
  std::uint8_t h[3] = {1, 1, 1};  // sampling factors
  std::uint8_t v[3] = {1, 1, 1};
  std::uint16_t restart_interval = 0;
  bool default_tables = false;  // no DHT came: the standard tables were used
};

class JpegDecoder {
 public:
  // Working memory for frames up to max_width x max_height (at most 8192 x 8192).
  [[nodiscard]] bool init(core::Arena& arena, std::uint32_t max_width, std::uint32_t max_height);

  // Decodes one JPEG into BGR8 rows of `stride` bytes (>= 3 * width); the frame must be exactly
  // width x height. On an error the image may be partly written; detail() names the cause.
  [[nodiscard]] JpegError decode(const std::uint8_t* data, std::size_t size, std::uint8_t* bgr,
                                 std::uint32_t width, std::uint32_t height, std::size_t stride);

  // Parses the headers only (up to the first SOS), for the frame's size and sampling.
  [[nodiscard]] JpegError probe(const std::uint8_t* data, std::size_t size, JpegInfo& info);

  [[nodiscard]] const JpegInfo& info() const { return info_; }
  [[nodiscard]] const char* detail() const { return detail_; }

  struct Huffman {
    std::uint8_t fast_len[512];  // code length for a 9-bit prefix, 0 when longer
    std::uint8_t fast_val[512];
    std::int32_t max_code[18];  // largest code of each length, -1 when none
    std::int32_t val_offset[17];
    std::uint8_t values[256];
    bool defined = false;
  };

 private:
  struct Component {
    std::uint8_t id = 0, h = 1, v = 1, tq = 0, td = 0, ta = 0;
    std::int32_t pred = 0;
    std::uint8_t* row = nullptr;  // one MCU row of samples
    std::uint32_t row_stride = 0;
  };
  JpegError parse_headers(const std::uint8_t* data, std::size_t size, std::size_t& scan_start);
  JpegError decode_scan(const std::uint8_t* data, std::size_t size, std::size_t start,
                        std::uint8_t* bgr, std::size_t stride);
  JpegError fail(JpegError e, const char* why);

  std::uint32_t max_width_ = 0, max_height_ = 0;
  std::uint8_t* rows_ = nullptr;  // the components' MCU rows, carved at init
  std::size_t rows_bytes_ = 0;
  float quant_[4][64] = {};  // natural order, with the IDCT's scale folded in
  bool quant_defined_[4] = {};
  Huffman dc_[4] = {}, ac_[4] = {};
  Component comp_[3] = {};
  JpegInfo info_{};
  const char* detail_ = "";
};

// Builds a decoding table from the 16 code-length counts and the values (T.81 Annex C);
// false when the counts over-subscribe the code space.
[[nodiscard]] bool build_huffman(const std::uint8_t counts[16], const std::uint8_t* values,
                                 std::size_t n_values, JpegDecoder::Huffman& out);

}  // namespace strider::hal::jpeg
