#include "strider/app/trajectory_eval.hpp"

#include <algorithm>
#include <cmath>

namespace strider::app {

namespace {

core::Pose2 between(const core::Pose2& a, const core::Pose2& b) {
  const double c = std::cos(a.yaw), s = std::sin(a.yaw);
  const double dx = b.x - a.x, dy = b.y - a.y;
  return {c * dx + s * dy, -s * dx + c * dy, std::remainder(b.yaw - a.yaw, 2.0 * M_PI)};
}

constexpr double kDeg = 180.0 / M_PI;

}  // namespace

TrajectoryError trajectory_error(const std::vector<StampedPose>& estimate,
                                 const std::vector<StampedPose>& truth, double rpe_distance) {
  TrajectoryError e;
  if (truth.size() < 2) return e;
  // The truth at each estimate's time, and the true distance travelled up to it.
  std::vector<core::Pose2> est, tru;
  std::vector<double> travelled;
  std::size_t k = 0;
  double along = 0.0;
  core::Pose2 last_true{};
  for (const StampedPose& s : estimate) {
    if (s.t < truth.front().t || s.t > truth.back().t) continue;
    while (k + 2 < truth.size() && truth[k + 1].t < s.t) ++k;
    const StampedPose& a = truth[k];
    const StampedPose& b = truth[k + 1];
    const double f =
        b.t > a.t
            ? std::clamp(static_cast<double>(s.t - a.t) / static_cast<double>(b.t - a.t), 0.0, 1.0)
            : 0.0;
    const core::Pose2 t{a.pose.x + f * (b.pose.x - a.pose.x), a.pose.y + f * (b.pose.y - a.pose.y),
                        a.pose.yaw + f * std::remainder(b.pose.yaw - a.pose.yaw, 2.0 * M_PI)};
    if (!tru.empty()) along += std::hypot(t.x - last_true.x, t.y - last_true.y);
    last_true = t;
    est.push_back(s.pose);
    tru.push_back(t);
    travelled.push_back(along);
  }
  e.samples = est.size();
  if (est.empty()) return e;
  double sq = 0.0, sum = 0.0, yaw_sq = 0.0;
  for (std::size_t i = 0; i < est.size(); ++i) {
    const double d = std::hypot(est[i].x - tru[i].x, est[i].y - tru[i].y);
    const double y = std::fabs(std::remainder(est[i].yaw - tru[i].yaw, 2.0 * M_PI)) * kDeg;
    sq += d * d;
    sum += d;
    yaw_sq += y * y;
    e.ate_max_m = std::max(e.ate_max_m, d);
    e.yaw_max_deg = std::max(e.yaw_max_deg, y);
  }
  const auto n = static_cast<double>(est.size());
  e.ate_rmse_m = std::sqrt(sq / n);
  e.ate_mean_m = sum / n;
  e.yaw_rmse_deg = std::sqrt(yaw_sq / n);
  // RPE: from every sample to the first one rpe_distance of true travel later.
  std::size_t j = 0;
  double rt = 0.0, rr = 0.0;
  for (std::size_t i = 0; i < est.size(); ++i) {
    j = std::max(j, i + 1);
    while (j < est.size() && travelled[j] - travelled[i] < rpe_distance) ++j;
    if (j >= est.size()) break;
    const core::Pose2 dt = between(tru[i], tru[j]);
    const core::Pose2 de = between(est[i], est[j]);
    const core::Pose2 err = between(dt, de);
    rt += std::hypot(err.x, err.y);
    rr += std::fabs(err.yaw) * kDeg;
    ++e.rpe_pairs;
  }
  if (e.rpe_pairs > 0) {
    e.rpe_trans_m = rt / static_cast<double>(e.rpe_pairs);
    e.rpe_rot_deg = rr / static_cast<double>(e.rpe_pairs);
  }
  return e;
}

}  // namespace strider::app
