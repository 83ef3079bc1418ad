#include "tasks.hpp"

#include <cmath>

namespace strider::app {

bool ImuTask::init(core::Arena& arena, hal::Imu& device, double rate_hz, core::TimeNs period) {
  imu = &device;
  // Room for every sample one task period produces, with margin for jitter.
  const auto n = static_cast<std::size_t>(std::ceil(rate_hz * core::to_seconds(period))) * 4 + 4;
  return buffer.init(arena, n) && buffer.resize(n);
}

void ImuTask::run(core::TimeNs /*now*/) {
  std::size_t n = 0;
  for (;;) {
    const core::Status s = imu->read({buffer.data(), buffer.size()}, n);
    if (!s.is_ok() || n == 0) break;
    samples += n;
    last = buffer[n - 1];
    if (n < buffer.size()) break;
    ++overflows;
  }
}

void EstopTask::run(core::TimeNs now) {
  bool active = true;
  const core::Status s = input->read_level(active);
  if (!s.is_ok()) {
    ++read_failures;
    active = true;
  }
  if (active && !pressed) {
    ++presses;
    last_press = now;
  }
  pressed = active;
  hal::GpioEdge edge;
  while (input->read_edge(edge).is_ok()) {
  }
}

bool ScanTask::add(core::Arena& arena, hal::LaserScanner& device, const core::Pose3& mount,
                   std::uint16_t sensor_id, const char* name) {
  if (count == kMaxScanners) return false;
  ScannerSlot& s = slots[count];
  s.device = &device;
  s.mount = mount;
  s.sensor_id = sensor_id;
  s.name = name;
  const std::size_t steps = device.info().steps;
  if (!s.ranges.init(arena, steps) || !s.ranges.resize(steps)) return false;
  if (device.info().has_intensities &&
      (!s.intensities.init(arena, steps) || !s.intensities.resize(steps))) {
    return false;
  }
  ++count;
  return true;
}

void ScanTask::run(core::TimeNs /*now*/) {
  projector.clear();
  const core::Pose3 body = pose.world_from_body();
  for (std::size_t i = 0; i < count; ++i) {
    ScannerSlot& s = slots[i];
    hal::LaserScan scan;
    scan.ranges = {s.ranges.data(), s.ranges.size()};
    scan.intensities = {s.intensities.data(), s.intensities.size()};
    const core::Status st = s.device->read_scan(scan);
    if (st.code() == core::StatusCode::kNoData) continue;
    if (!st.is_ok()) {
      ++read_errors;
      continue;
    }
    ++s.scans;
    s.last_stamp = scan.stamp;
    s.points += projector.add_scan(s.device->info(), scan, body.compose(s.mount), s.sensor_id);
  }
}

bool LidarTask::init(core::Arena& arena, hal::SpinningLidar& lidar, const core::Pose3& mount_pose) {
  device = &lidar;
  mount = mount_pose;
  const std::size_t n = lidar.info().max_points_per_batch;
  return batch_points.init(arena, n) && batch_points.resize(n) && projector.init(arena, n);
}

void LidarTask::run(core::TimeNs /*now*/) {
  const core::Pose3 world_from_sensor = pose.world_from_body().compose(mount);
  for (;;) {
    hal::LidarBatch batch;
    batch.points = {batch_points.data(), batch_points.size()};
    if (!device->read(batch).is_ok()) break;
    projector.clear();
    ++batches;
    if (batch.sweep_complete) ++sweeps;
    last_stamp = batch.stamp;
    points += projector.add_lidar(batch, world_from_sensor, 10);
  }
}

bool CameraTask::init(core::Arena& arena, hal::RgbdCamera& device) {
  camera = &device;
  const std::size_t px =
      static_cast<std::size_t>(device.intrinsics().width) * device.intrinsics().height;
  return color.init(arena, px * 3) && color.resize(px * 3) && depth.init(arena, px) &&
         depth.resize(px);
}

void CameraTask::run(core::TimeNs /*now*/) {
  hal::RgbdFrame frame;
  frame.color = {color.data(), color.size()};
  frame.depth = {depth.data(), depth.size()};
  if (!camera->read_frame(frame).is_ok()) return;
  ++frames;
  last_stamp = frame.color_stamp;
  last = perception::summarize_depth(frame, camera->intrinsics());
}

void CanTask::run(core::TimeNs /*now*/) {
  hal::CanFrame f;
  while (bus->receive(f).is_ok()) ++frames;
  const hal::CanBusState s = bus->state();
  if (s == hal::CanBusState::kBusOff && last_state != hal::CanBusState::kBusOff) ++bus_off_events;
  last_state = s;
}

void DriveTask::run(core::TimeNs now) {
  const bool stop = estop == nullptr || estop->pressed;
  command = limiter.update(now, stop);
  if (stop || limiter.timed_out()) ++stopped_cycles;
  // Motors are enabled only while the e-stop is released; a failed write is counted and the
  // drive layer's own watchdogs (CAN drive issue) stop the motors.
  if (!motor_enable->write(!stop).is_ok()) ++enable_write_failures;
}

void HealthTask::run(core::TimeNs now) {
  if (first_run < 0) first_run = now;
  for (std::size_t i = 0; i < count; ++i) {
    Watch& w = watches[i];
    const core::TimeNs last = *w.last_stamp;
    const core::TimeNs since = last < 0 ? first_run : last;
    if (now - since > w.max_age) ++w.stale_checks;
  }
}

}  // namespace strider::app
