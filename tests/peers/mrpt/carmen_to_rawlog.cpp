// CARMEN FLASER lines to an MRPT rawlog in the observations-only format, each scan preceded by
// its wheel odometry, both stamped with the line's ipc timestamp. (Debian's carmen2rawlog
// stamps every observation with the conversion's own time, which leaves icp-slam without
// odometry to extrapolate from: docs/localization.md.) Also writes the scans' timestamps, one
// per line, so the peer's per-step path can be put back on the log's clock.
//
// usage: carmen_to_rawlog LOG.clf OUT.rawlog OUT.stamps
#include <mrpt/io/CFileGZOutputStream.h>
#include <mrpt/obs/CObservation2DRangeScan.h>
#include <mrpt/obs/CObservationOdometry.h>
#include <mrpt/serialization/CArchive.h>

#include <cmath>
#include <cstdio>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

int main(int argc, char** argv) {
  if (argc != 4) {
    std::fprintf(stderr, "usage: carmen_to_rawlog LOG.clf OUT.rawlog OUT.stamps\n");
    return 2;
  }
  std::ifstream in(argv[1]);
  if (!in) {
    std::fprintf(stderr, "carmen_to_rawlog: cannot read %s\n", argv[1]);
    return 2;
  }
  mrpt::io::CFileGZOutputStream out(argv[2]);
  auto arch = mrpt::serialization::archiveFrom(out);
  std::FILE* stamps = std::fopen(argv[3], "w");
  if (stamps == nullptr) {
    std::fprintf(stderr, "carmen_to_rawlog: cannot write %s\n", argv[3]);
    return 2;
  }
  std::string line;
  std::size_t line_no = 0, scans = 0;
  while (std::getline(in, line)) {
    ++line_no;
    std::istringstream s(line);
    std::string kind;
    s >> kind;
    if (kind != "FLASER") continue;
    std::size_t n = 0;
    s >> n;
    std::vector<float> r(n);
    for (float& v : r) s >> v;
    double x, y, th, ox, oy, oth, ipc;
    s >> x >> y >> th >> ox >> oy >> oth >> ipc;
    if (!s || n < 2) {
      std::fprintf(stderr,
                   "carmen_to_rawlog: %s:%zu: expected FLASER n r1..rn x y theta "
                   "odom_x odom_y odom_theta ipc_timestamp\n",
                   argv[1], line_no);
      return 2;
    }
    const auto stamp = mrpt::Clock::fromDouble(ipc);
    mrpt::obs::CObservationOdometry odo;
    odo.sensorLabel = "ODOMETRY";
    odo.timestamp = stamp;
    odo.odometry = mrpt::poses::CPose2D(ox, oy, oth);
    arch << odo;
    mrpt::obs::CObservation2DRangeScan scan;
    scan.sensorLabel = "LASER";
    scan.timestamp = stamp;
    scan.aperture = static_cast<float>(M_PI);                  // 180 degrees, first beam at -90
    scan.rightToLeft = true;                                   // counter-clockwise
    scan.maxRange = 81.0F;                                     // 81.91: no return
    scan.sensorPose = mrpt::poses::CPose3D(0, 0, 0, 0, 0, 0);  // at the robot's origin
    scan.resizeScan(n);
    for (std::size_t i = 0; i < n; ++i) {
      scan.setScanRange(i, r[i]);
      scan.setScanRangeValidity(i, std::isfinite(r[i]) && r[i] > 0.0F && r[i] < 81.0F);
    }
    arch << scan;
    std::fprintf(stamps, "%.6f\n", ipc);
    ++scans;
  }
  std::fclose(stamps);
  std::printf("carmen_to_rawlog: %zu scans\n", scans);
  return 0;
}
