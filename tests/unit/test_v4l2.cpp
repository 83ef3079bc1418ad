// The V4L2 camera's pixel work on the host (streaming itself runs on vivid in the target test
// bed): YUYV to BGR with BT.601 reference colours, odd widths and padded lines; fourcc text.
#include <gtest/gtest.h>

#include <vector>

#include "strider/hal/linux/v4l2_capture.hpp"
#include "strider/hal/linux/v4l2_rgbd.hpp"

namespace strider::hal::linux_backend {
namespace {

struct Yuv {
  int y, u, v;
};

TEST(V4l2Pixels, Bt601ReferenceColours) {
  // Studio-range YCbCr of black, white, red, green, blue (BT.601), and the BGR they must give.
  const Yuv in[] = {{16, 128, 128}, {235, 128, 128}, {81, 90, 240}, {145, 54, 34}, {41, 240, 110}};
  const int bgr[][3] = {{0, 0, 0}, {255, 255, 255}, {0, 0, 255}, {0, 255, 0}, {255, 0, 0}};
  for (std::size_t i = 0; i < std::size(in); ++i) {
    const std::uint8_t src[4] = {
        static_cast<std::uint8_t>(in[i].y), static_cast<std::uint8_t>(in[i].u),
        static_cast<std::uint8_t>(in[i].y), static_cast<std::uint8_t>(in[i].v)};
    std::uint8_t dst[6] = {};
    yuyv_to_bgr(src, 2, 1, 4, dst);
    for (int c = 0; c < 3; ++c) {
      EXPECT_NEAR(dst[c], bgr[i][c], 3) << "colour " << i << " channel " << c;
      EXPECT_EQ(dst[3 + c], dst[c]);  // both pixels of the pair
    }
  }
}

TEST(V4l2Pixels, OddWidthAndPaddedLines) {
  // 3 x 2 pixels, lines padded to 16 bytes; the padding must not be read as pixels.
  std::vector<std::uint8_t> src(32, 0xEE);
  for (int row = 0; row < 2; ++row) {
    std::uint8_t* s = src.data() + row * 16;
    const std::uint8_t yv = row == 0 ? 16 : 235;
    const std::uint8_t line[8] = {yv, 128, yv, 128, yv, 128, yv, 128};
    std::copy(line, line + 8, s);
  }
  std::vector<std::uint8_t> dst(3 * 2 * 3 + 3, 0x55);
  yuyv_to_bgr(src.data(), 3, 2, 16, dst.data());
  for (int i = 0; i < 9; ++i) EXPECT_EQ(dst[i], 0) << i;
  for (int i = 9; i < 18; ++i) EXPECT_EQ(dst[i], 255) << i;
  for (int i = 18; i < 21; ++i) EXPECT_EQ(dst[i], 0x55) << "written past the image";
}

TEST(V4l2Pixels, FourccText) {
  char t[5];
  fourcc_text(kFourccYuyv, t);
  EXPECT_STREQ(t, "YUYV");
  fourcc_text(kFourccZ16, t);
  EXPECT_STREQ(t, "Z16 ");
  fourcc_text(0x00000001, t);
  EXPECT_STREQ(t, "????");
}

TEST(V4l2Capture, MissingDeviceIsAClearError) {
  struct Zero final : hal::Clock {
    [[nodiscard]] core::TimeNs now() const override { return 0; }
    void sleep_until(core::TimeNs) override {}
  } clock;
  V4l2Config cfg;
  cfg.device = "/dev/no-such-video";
  V4l2Capture cam(cfg, clock);
  EXPECT_FALSE(cam.open().is_ok());
  EXPECT_NE(cam.error().find("/dev/no-such-video: cannot be opened"), std::string::npos)
      << cam.error();
  V4l2Config tty;
  tty.device = "/dev/null";  // not a V4L2 device
  V4l2Capture not_video(tty, clock);
  EXPECT_FALSE(not_video.open().is_ok());
  EXPECT_NE(not_video.error().find("not a V4L2 device"), std::string::npos) << not_video.error();
}

}  // namespace
}  // namespace strider::hal::linux_backend
