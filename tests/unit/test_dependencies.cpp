// The third-party libraries Strider builds on link and work on this target (on the host, and
// emulated on aarch64 against the sysroot): a broken sysroot or a wrong package shows up here,
// not in the first feature that needs it.
#include <gpiod.h>
#include <gtest/gtest.h>
#include <libusb.h>
#include <yaml-cpp/yaml.h>

#include <Eigen/Dense>
#include <cstring>
#include <opencv2/core.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>
#include <opencv2/ml.hpp>
#include <vector>

namespace {

TEST(Dependencies, EigenSymmetricEigenDecomposition) {
  Eigen::Matrix3d m;
  m << 2, 0, 0, 0, 3, 0, 0, 0, 1;
  Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> es(m);
  ASSERT_EQ(es.info(), Eigen::Success);
  EXPECT_NEAR(es.eigenvalues()(0), 1.0, 1e-12);
  EXPECT_NEAR(es.eigenvalues()(2), 3.0, 1e-12);
}

TEST(Dependencies, OpenCvImageProcessingAndPngRoundTrip) {
  cv::Mat img(48, 64, CV_8UC1, cv::Scalar(0));
  cv::rectangle(img, {16, 12}, {47, 35}, cv::Scalar(255), cv::FILLED);
  cv::Mat edges;
  cv::Canny(img, edges, 25, 40);
  EXPECT_GT(cv::countNonZero(edges), 50);
  std::vector<std::uint8_t> png;
  ASSERT_TRUE(cv::imencode(".png", img, png));
  const cv::Mat back = cv::imdecode(png, cv::IMREAD_GRAYSCALE);
  ASSERT_EQ(back.size(), img.size());
  EXPECT_EQ(cv::norm(back, img, cv::NORM_INF), 0.0);
}

TEST(Dependencies, OpenCvSvmSeparatesTwoClusters) {
  cv::Mat samples(20, 2, CV_32F), labels(20, 1, CV_32S);
  for (int i = 0; i < 20; ++i) {
    const bool pos = i % 2 == 0;
    samples.at<float>(i, 0) = (pos ? 1.0F : -1.0F) + 0.01F * static_cast<float>(i);
    samples.at<float>(i, 1) = pos ? 1.0F : -1.0F;
    labels.at<int>(i) = pos ? 1 : -1;
  }
  auto svm = cv::ml::SVM::create();
  svm->setKernel(cv::ml::SVM::LINEAR);
  ASSERT_TRUE(svm->train(samples, cv::ml::ROW_SAMPLE, labels));
  const cv::Mat probe = (cv::Mat_<float>(1, 2) << 0.9F, 1.1F);
  EXPECT_EQ(static_cast<int>(svm->predict(probe)), 1);
}

TEST(Dependencies, YamlCppParses) {
  const YAML::Node n = YAML::Load("{a: [1, 2, 3], b: {c: true}}");
  EXPECT_EQ(n["a"].size(), 3U);
  EXPECT_TRUE(n["b"]["c"].as<bool>());
}

TEST(Dependencies, LibusbInitialisesWithoutDeviceDiscovery) {
  // Device discovery spins forever under qemu-user (netlink hotplug), so it is switched off;
  // the USB tests proper run in the full-system test bed.
  ASSERT_EQ(libusb_set_option(nullptr, LIBUSB_OPTION_NO_DEVICE_DISCOVERY), LIBUSB_SUCCESS);
  libusb_context* ctx = nullptr;
  ASSERT_EQ(libusb_init(&ctx), LIBUSB_SUCCESS);
  const libusb_version* v = libusb_get_version();
  EXPECT_EQ(v->major, 1);
  libusb_exit(ctx);
}

TEST(Dependencies, LibgpiodIsTheOneSixApi) {
  const char* v = gpiod_version_string();
  ASSERT_NE(v, nullptr);
  EXPECT_EQ(std::strncmp(v, "1.6", 3), 0) << v;
  // No chip exists on the build machine: opening one fails cleanly instead of crashing.
  EXPECT_EQ(gpiod_chip_open("/dev/strider-no-such-gpiochip"), nullptr);
}

}  // namespace
