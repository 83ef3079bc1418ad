#include "tasks.hpp"

#include "localization.hpp"
#include "strider/perception/slam_types.hpp"

#include <cmath>
#include <cstdlib>

namespace strider::app {

namespace co = hal::canopen;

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
    for (std::size_t i = 0; i < n; ++i) {
      const hal::ImuSample& g = buffer[i];
      const core::Vec3 w = mount.rotate({g.gyro[0], g.gyro[1], g.gyro[2]});
      if (yaw.stamp >= 0 && g.stamp > yaw.stamp) {
        const core::TimeNs dt = g.stamp - yaw.stamp;
        if (dt <= kMaxGap) {
          yaw.angle += w.z * core::to_seconds(dt);
        } else {
          ++gaps;
        }
      }
      if (g.stamp > yaw.stamp) {
        yaw.stamp = g.stamp;
        yaw.rate = w.z;
      }
    }
    yaw_out.store(yaw);
    last = buffer[n - 1];
    last_stamp = last.stamp;
    if (n < buffer.size()) break;
    ++overflows;
  }
}

void EstopTask::stop_now(core::TimeNs edge_stamp) {
  pressed.store(true, std::memory_order_relaxed);
  if (drives != nullptr) drives->emergency_stop();
  const std::size_t i = press_count.fetch_add(1, std::memory_order_relaxed);
  if (i < kMaxPresses) {
    press_log[i].edge = edge_stamp;
    press_log[i].sent = clock != nullptr ? clock->now() : edge_stamp;
  }
}

void EstopTask::on_edge(void* self, const hal::GpioEdge& edge) {
  if (edge.rising) static_cast<EstopTask*>(self)->stop_now(edge.stamp);
}

void EstopTask::attach_hook() {
  hooked = input->set_edge_hook(&EstopTask::on_edge, this).is_ok();
}

void EstopTask::run(core::TimeNs now) {
  bool active = true;
  const core::Status s = input->read_level(active);
  if (!s.is_ok()) {
    ++read_failures;
    active = true;
  }
  // Edges first: a press shorter than this task's period still counts (the hook has stopped
  // the drives already where there is one).
  hal::GpioEdge edge;
  bool pulse = false;
  core::TimeNs pulse_stamp = now;
  while (input->read_edge(edge).is_ok()) {
    if (edge.rising && !pulse) {
      pulse = true;
      pulse_stamp = edge.stamp;
    }
  }
  const bool was = pressed.load(std::memory_order_relaxed) && stop_sent_;
  const bool press = (active || pulse) && !was;
  if (press) {
    presses.fetch_add(1, std::memory_order_release);
    last_press = now;
    if (!hooked && read_once.load(std::memory_order_relaxed)) stop_now(pulse ? pulse_stamp : now);
    if (events != nullptr && read_once.load(std::memory_order_relaxed)) {
      events->record(now, EventKind::kEstopPressed);
    }
  } else if (!active && was && events != nullptr) {
    events->record(now, EventKind::kEstopReleased);
  }
  stop_sent_ = active || pulse;
  pressed.store(active || pulse, std::memory_order_relaxed);
  read_once.store(true, std::memory_order_release);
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

namespace {

// Registered points go into the stream map and onto the map picture; returns how many the
// stream kept.
std::size_t keep_points(const perception::ScanProjector& projector, perception::StreamMap& stream,
                        perception::HitGrid* map) {
  const auto& pts = projector.points();
  if (map != nullptr) {
    for (const perception::WorldPoint& w : pts) map->add(w.x, w.y, w.z);
  }
  return stream.ingest(pts.data(), pts.size());
}

}  // namespace

void PoseFeedTask::run(core::TimeNs /*now*/) {
  const hal::PoseEstimate& e = pose.read();
  if (pose.valid) history->push(e.stamp, e.pose);
}

void ChunkTask::run(core::TimeNs now) {
  const perception::ChunkPipeline::Step st = pipeline.step(now);
  if (!st.have_pose || out == nullptr) return;
  out->queued_chunks.store(static_cast<std::uint32_t>(st.queued), std::memory_order_relaxed);
  if (st.changed) out->publish(*structures, ++published);
}

void ScanTask::run(core::TimeNs now) {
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
    // NaN is "no return"; an infinite or negative range is a corrupt scan, dropped whole.
    bool bad = false;
    for (std::uint32_t k = 0; k < scan.count && !bad; ++k) {
      const float r = scan.ranges[k];
      bad = std::isinf(r) || r < 0.0F;
    }
    if (s.malformed.note(bad, now, events, s.name)) continue;
    ++s.scans;
    s.last_stamp = scan.stamp;
    if (localizer != nullptr && i == localizer_slot) localizer->offer(scan);
    if (history->size() == 0) {
      ++no_pose;
      continue;
    }
    if (!s.gate.accept(history->at(scan.stamp))) continue;
    projector.clear();
    s.points += projector.add_scan(s.device->info(), scan, *history, s.mount, s.sensor_id);
    s.kept_points += keep_points(projector, *stream, map);
    if (feed != nullptr && !projector.points().empty()) {
      feed->push(projector, history->at(scan.stamp).to_pose3().apply(s.mount.t));
    }
  }
}

bool LidarTask::init(core::Arena& arena, hal::SpinningLidar& lidar, const core::Pose3& mount_pose) {
  device = &lidar;
  mount = mount_pose;
  const std::size_t n = lidar.info().max_points_per_batch;
  return batch_points.init(arena, n) && batch_points.resize(n) && projector.init(arena, n);
}

void LidarTask::run(core::TimeNs now) {
  for (;;) {
    hal::LidarBatch batch;
    batch.points = {batch_points.data(), batch_points.size()};
    if (!device->read(batch).is_ok()) break;
    bool bad = false;
    for (std::uint32_t k = 0; k < batch.count && !bad; ++k) {
      const hal::LidarPoint& p = batch.points[k];
      bad = !std::isfinite(p.x) || !std::isfinite(p.y) || !std::isfinite(p.z);
    }
    if (malformed.note(bad, now, events, "spinning_lidar")) continue;
    ++batches;
    if (batch.sweep_complete) ++sweeps;
    last_stamp = batch.stamp;
    const bool starts = sweep_starts;
    sweep_starts = batch.sweep_complete;
    if (history->size() == 0) {
      ++no_pose;
      continue;
    }
    if (starts) sweep_kept = gate.accept(history->at(batch.stamp));
    if (!sweep_kept) continue;
    projector.clear();
    points += projector.add_lidar(batch, *history, mount, 10);
    kept_points += keep_points(projector, *stream, map);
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
  // Straight into the stair detector's next free slot when there is one, so handing the
  // frame over copies nothing; into this task's own buffers when the FIFO is full.
  StairFrameSlot* slot = stairs != nullptr ? stairs->begin_write() : nullptr;
  hal::RgbdFrame frame;
  frame.color = slot != nullptr ? std::span<std::uint8_t>{slot->color.data(), slot->color.size()}
                                : std::span<std::uint8_t>{color.data(), color.size()};
  frame.depth = slot != nullptr ? std::span<std::uint16_t>{slot->depth.data(), slot->depth.size()}
                                : std::span<std::uint16_t>{depth.data(), depth.size()};
  if (!camera->read_frame(frame).is_ok()) return;
  ++frames;
  bool queue = slot != nullptr;
  if (stairs != nullptr) {
    if (slot != nullptr) {
      slot->stamp = frame.color_stamp;
      slot->sequence = frame.sequence;
      // The pose history belongs to this thread: the camera pose travels with the frame.
      slot->has_pose = history != nullptr && history->size() > 0;
      if (slot->has_pose) {
        slot->camera = history->at(frame.color_stamp).to_pose3().compose(mount);
        if (!stair_gate.accept(slot->camera, frame.color_stamp)) {
          queue = false;  // the slot stays free for the next frame
          ++still_frames;
        }
      }
    } else {
      stairs->drop();
    }
  }
  last_stamp = frame.color_stamp;
  last = perception::summarize_depth(frame, camera->intrinsics());
  if (feed != nullptr && history != nullptr && history->size() > 0) {
    const core::Pose3 cam = history->at(frame.depth_stamp).to_pose3().compose(mount);
    feed->push_depth(frame, camera->intrinsics(), cam, depth_stride, max_range);
  }
  if (queue) stairs->commit();  // after this task's last look at it
}

void HealthTask::run(core::TimeNs now) {
  if (first_run < 0) first_run = now;
  const char* reason = nullptr;
  for (std::size_t i = 0; i < count; ++i) {
    Watch& w = watches[i];
    const core::TimeNs last = *w.last_stamp;
    const core::TimeNs since = last < 0 ? first_run : last;
    const bool stale = now - since > w.max_age;
    if (stale) ++w.stale_checks;
    if (stale != w.stale && events != nullptr) {
      events->record(now, stale ? EventKind::kSensorStale : EventKind::kSensorRecovered, w.name);
    }
    w.stale = stale;
    if (stale && reason == nullptr) reason = w.name;
  }
  stop_reason.store(reason, std::memory_order_relaxed);
  SensorStatus st;
  st.count = static_cast<std::uint32_t>(std::min(count, SensorStatus::kMax));
  for (std::size_t i = 0; i < st.count; ++i) {
    const core::TimeNs last = *watches[i].last_stamp;
    st.name[i] = watches[i].name;
    st.age_s[i] = last < 0 ? -1.0 : core::to_seconds(now - last);
    st.stale[i] = watches[i].stale ? 1 : 0;
  }
  status_out.store(st);
}

void CanTask::run(core::TimeNs now) {
  drives->update(now);
  const hal::CanBusState s = bus->state();
  const bool off = s == hal::CanBusState::kBusOff || s == hal::CanBusState::kDown;
  const bool was_off =
      last_state == hal::CanBusState::kBusOff || last_state == hal::CanBusState::kDown;
  if (off && !was_off) {
    ++bus_off_events;
    if (events != nullptr) {
      events->record(now, EventKind::kBusOff, s == hal::CanBusState::kDown ? "link down" : "");
    }
  } else if (!off && was_off && events != nullptr) {
    events->record(now, EventKind::kBusRecovered);
  }
  last_state = s;
  for (std::size_t i = 0; i < drives->drive_count() && i < kMaxAxes; ++i) {
    const hal::AxisPhase p = drives->axis(i).phase;
    if (p != last_phase[i] && events != nullptr) {
      const double node = drives->node_id(i);
      if (p == hal::AxisPhase::kLost) events->record(now, EventKind::kDriveLost, "", node);
      if (p == hal::AxisPhase::kFailed) events->record(now, EventKind::kDriveFailed, "", node);
      if (p == hal::AxisPhase::kFault) events->record(now, EventKind::kDriveFault, "", node);
      if (p == hal::AxisPhase::kOperational) {
        events->record(now, EventKind::kDriveOperational, "", node);
      }
    }
    last_phase[i] = p;
  }
}

void DriveTask::integrate_odometry(core::TimeNs now) {
  // Encoder positions, averaged per side: the distance each side rolled since last cycle.
  const hal::WheelDrives& m = *can->drives;
  double l = 0.0, r = 0.0;
  int nl = 0, nr = 0;
  // The odometry's time is when the encoders measured (a SYNC answered up to a cycle ago),
  // not now: a pose stamped late lags the truth by the robot's motion over that time, which
  // the scan matcher would read as a turn the robot did not make.
  core::TimeNs stamp_sum = 0;
  for (std::size_t i = 0; i < m.drive_count(); ++i) {
    const hal::AxisStatus a = m.axis(i);
    if (a.feedback_stamp < 0 || a.position_stamp < 0) return;  // not every wheel reports yet
    (left[i] ? l : r) += a.position;
    (left[i] ? nl : nr) += 1;
    stamp_sum += std::min(a.position_stamp, now) - now;  // offsets: no overflow
  }
  if (nl == 0 || nr == 0) return;
  l /= nl;
  r /= nr;
  const core::TimeNs measured = now + stamp_sum / static_cast<core::TimeNs>(nl + nr);
  // No new encoder reading since the last step (a bus outage): nothing to integrate yet; the
  // wheels' travel meanwhile arrives with the next reading.
  if (have_wheels_ && measured <= last_odom_time_) return;
  // The gyro's turn over the same interval, at the encoders' time, while its samples are fresh.
  bool gyro = false;
  double gyro_turn = 0.0;
  if (imu_yaw != nullptr) {
    const ImuTask::Yaw y = imu_yaw->load();
    const bool fresh = y.stamp >= 0 && now - y.stamp <= ImuTask::kMaxGap &&
                       std::llabs(y.stamp - measured) <= ImuTask::kMaxGap;
    const double angle = fresh ? y.at(measured) : y.angle;
    gyro = fresh && last_imu_stamp_ >= 0 && y.stamp - last_imu_stamp_ <= 2 * ImuTask::kMaxGap;
    gyro_turn = angle - last_imu_yaw_;
    if (y.stamp >= 0) {
      last_imu_yaw_ = angle;
      last_imu_stamp_ = y.stamp;
    }
  }
  if (have_wheels_) {
    // The wheels' displacement and turn this cycle, fused with the gyro's turn (bias, slip).
    const nav::VelocityCommand d = kinematics.forward({l - last_left_, r - last_right_});
    perception::OdomFilterInput in;
    in.dt = core::to_seconds(measured - last_odom_time_);
    in.distance = d.linear;
    in.wheel_turn = d.angular;
    in.has_gyro = gyro;
    in.gyro_turn = gyro_turn;
    if (odom_filter_.step(in)) odometry_distance += std::fabs(d.linear);
    odom_ = odom_filter_.pose();
    ++(gyro ? odometry_imu_cycles : odometry_wheel_cycles);
  }
  last_left_ = l;
  last_right_ = r;
  last_odom_time_ = measured;
  have_wheels_ = true;
  const std::uint64_t jumps = jump_requests_.load(std::memory_order_acquire);
  if (jumps != jumps_seen_) {
    jumps_seen_ = jumps;
    // The published pose moves by the jump, and the odometry goes on from there: a frame
    // change T with T * pose = jumped pose.
    const core::Pose2 j = jump_request_.load();
    const core::Pose2 was = perception::compose(jump_offset_, odom_);
    const core::Pose2 now_at{was.x + j.x, was.y + j.y, was.yaw + j.yaw};
    jump_offset_ = perception::compose(now_at, perception::inverse(odom_));
  }
  odometry.publish({perception::compose(jump_offset_, odom_), measured});
}

void DriveTask::run(core::TimeNs now) {
  hal::WheelDrives& m = *can->drives;
  const bool line_read = estop == nullptr || estop->read_once.load(std::memory_order_acquire);
  const bool estop_on = estop == nullptr || estop->pressed.load(std::memory_order_relaxed);

  // A press since the last cycle counts even when the line is already released again.
  const std::uint64_t presses =
      estop == nullptr ? presses_seen_ : estop->presses.load(std::memory_order_acquire);
  const bool new_press = presses != presses_seen_;
  presses_seen_ = presses;
  nav::SafetyInputs in;
  in.estop = estop_on || !line_read || new_press;
  const hal::CanBusState bs = can->bus->state();
  in.bus_off = bs == hal::CanBusState::kBusOff || bs == hal::CanBusState::kDown;
  bool stopped = true;
  for (std::size_t i = 0; i < m.drive_count(); ++i) {
    const hal::AxisStatus a = m.axis(i);
    in.heartbeat_lost = in.heartbeat_lost || a.phase == hal::AxisPhase::kLost;
    in.drive_fault =
        in.drive_fault || a.phase == hal::AxisPhase::kFault || a.phase == hal::AxisPhase::kFailed;
    stopped = stopped && std::fabs(a.velocity) < at_rest;
  }
  in.drives_ready = m.all_ready(now, false);  // every axis operational, feedback fresh
  in.drives_enabled = m.all_ready(now, true);
  if (control_slips != nullptr) {
    const std::uint64_t slips = control_slips->load(std::memory_order_relaxed);
    const std::uint64_t window_start = slip_history_[slip_cursor_];
    slip_history_[slip_cursor_] = slips;
    slip_cursor_ = (slip_cursor_ + 1) % std::size(slip_history_);
    in.control_slip = slips - window_start > slip_limit;
  }
  if (chain.state() == nav::SafetyState::kSafeStop && safe_stop_since_ < 0) {
    safe_stop_since_ = now;
  }
  in.wheels_stopped =
      stopped || (safe_stop_since_ >= 0 && now - safe_stop_since_ > quick_stop_time);
  in.command_timed_out = limiter.stale(now);
  if (health != nullptr) {
    in.sensor_stale = health->stop_reason.load(std::memory_order_relaxed) != nullptr;
  }
  if (enable_at_start && chain.state() == nav::SafetyState::kDisabled) {
    enable_at_start = false;
    request_enable();
  }
  const std::uint64_t requests = enable_requests_.load(std::memory_order_relaxed);
  in.enable_request = requests != enables_seen_;
  enables_seen_ = requests;
  const std::uint64_t stops = stop_requests_.load(std::memory_order_relaxed);
  in.operator_stop = stops != stops_seen_;
  stops_seen_ = stops;
  const bool shutting_down = shutdown_.load(std::memory_order_relaxed);
  if (shutting_down) in.enable_request = false;

  const nav::SafetyState before = chain.state();
  const nav::StopCause soft_before = chain.soft_cause();
  decision = chain.update(now, in);
  if (chain.state() != nav::SafetyState::kSafeStop) safe_stop_since_ = -1;
  const nav::SafetyState after = chain.state();
  if (events != nullptr && after != before) {
    if (after == nav::SafetyState::kSafeStop) {
      events->record(now, EventKind::kSafeStop, nav::stop_cause_name(chain.cause()));
    } else if (after == nav::SafetyState::kEnabled) {
      events->record(now, EventKind::kMotionEnabled);
    } else if (after == nav::SafetyState::kDisabled && before == nav::SafetyState::kWaiting) {
      events->record(now, EventKind::kDrivesReady);
    }
  }
  const nav::StopCause soft = chain.soft_cause();
  if (events != nullptr && soft != soft_before) {
    if (soft != nav::StopCause::kNone) {
      const char* stale = health != nullptr ? health->stop_reason.load() : nullptr;
      events->record(now, EventKind::kSoftStop,
                     soft == nav::StopCause::kSensorStale && stale != nullptr
                         ? stale
                         : nav::stop_cause_name(soft));
    } else if (after == nav::SafetyState::kEnabled && before == nav::SafetyState::kEnabled) {
      events->record(now, EventKind::kResume);
    }
  }
  if (in.enable_request && chain.state() != nav::SafetyState::kEnabled && events != nullptr) {
    events->record(now, EventKind::kEnableRefused, nav::stop_cause_name(chain.cause()));
  }
  // A quick stop takes the wheels out of the limiter's hands: start again from rest.
  if (decision.request == hal::DriveRequest::kQuickStop) limiter.reset();
  if (shutting_down) {
    // Decelerate at the limits; done once every wheel is at rest (or after the quick-stop
    // time, whatever the wheels report).
    decision.hold = true;
    if (shutdown_since_ < 0) shutdown_since_ = now;
    if ((stopped && std::fabs(limiter.output().linear) < 1e-3 &&
         std::fabs(limiter.output().angular) < 1e-3) ||
        now - shutdown_since_ > quick_stop_time) {
      shutdown_done_.store(true, std::memory_order_release);
    }
  }
  command = limiter.update(now, decision.hold);
  velocity_out.store(command);
  if (decision.hold || decision.request != hal::DriveRequest::kEnable) ++stopped_cycles;
  const nav::SkidSteer::Wheels w = kinematics.inverse(command);
  double targets[CanTask::kMaxAxes];
  for (std::size_t i = 0; i < m.drive_count() && i < CanTask::kMaxAxes; ++i) {
    targets[i] = left[i] ? w.left : w.right;
  }
  m.command({targets, m.drive_count()}, decision.request);
  // The motor-enable line feeds the drives' safe-torque-off input: low while the e-stop is
  // pressed, whatever the CAN side believes.
  if (!motor_enable->write(!estop_on).is_ok()) ++enable_write_failures;
  integrate_odometry(now);
  publish_status(in.estop, bs);
}

void DriveTask::publish_status(bool estop_on, hal::CanBusState bus) {
  const hal::WheelDrives& m = *can->drives;
  DriveStatus st;
  st.safety_state = static_cast<std::uint8_t>(chain.state());
  st.cause = static_cast<std::uint8_t>(chain.cause());
  st.soft_cause = static_cast<std::uint8_t>(chain.soft_cause());
  st.estop = estop_on ? 1 : 0;
  st.bus_state = static_cast<std::uint8_t>(bus);
  st.axes = static_cast<std::uint8_t>(std::min(m.drive_count(), DriveStatus::kMaxAxes));
  for (std::size_t i = 0; i < st.axes; ++i) {
    st.node[i] = m.node_id(i);
    st.phase[i] = static_cast<std::uint8_t>(m.axis(i).phase);
  }
  st.motor_enable = motor_enable->last_written() ? 1 : 0;
  st.enables = chain.enables();
  st.refused = chain.enables_refused();
  st.x = odom_.x;
  st.y = odom_.y;
  st.yaw = odom_.yaw;
  st.linear = command.linear;
  st.angular = command.angular;
  status_out.store(st);
}

void NavTask::run(core::TimeNs now) {
  const hal::PoseEstimate& est = pose.read();
  if (!pose.valid) return;
  if (previous_stamp >= 0 && est.stamp > previous_stamp) {
    // Displacement the wheels measured over the interval, against the estimate's.
    const hal::WheelDrives& m = *drive->can->drives;
    double l = 0.0, r = 0.0;
    int nl = 0, nr = 0;
    for (std::size_t i = 0; i < m.drive_count(); ++i) {
      (drive->left[i] ? l : r) += m.axis(i).velocity;
      (drive->left[i] ? nl : nr) += 1;
    }
    const nav::VelocityCommand v =
        drive->kinematics.forward({nl > 0 ? l / nl : 0.0, nr > 0 ? r / nr : 0.0});
    const double dt = core::to_seconds(est.stamp - previous_stamp);
    const double wheels = std::fabs(v.linear) * dt;
    const double estimate = std::hypot(est.pose.x - previous.x, est.pose.y - previous.y);
    const double disagreement = std::fabs(estimate - wheels);
    if (disagreement > jump_threshold) {
      ++pose_jumps;
      if (events != nullptr) events->record(now, EventKind::kPoseJump, "", disagreement);
    }
  }
  previous = est.pose;
  previous_stamp = est.stamp;
  if (plan != nullptr) {
    // The planning group's command, passed on only when it is new: a planner that stops
    // producing lets the limiter's command timeout stop the robot.
    const nav::PlanCommand c = plan->load();
    if (c.stamp <= plan_stamp) return;
    plan_stamp = c.stamp;
    if (silenced.load(std::memory_order_relaxed)) {
      ++silenced_cycles;
    } else {
      drive->limiter.set_target(c.stop != 0 ? nav::VelocityCommand{} : c.command, now);
    }
    return;
  }
  const nav::VelocityCommand cmd = follower.update(est.pose);
  if (silenced.load(std::memory_order_relaxed)) {
    ++silenced_cycles;
  } else {
    drive->limiter.set_target(cmd, now);
  }
  if (follower.done() && !done_logged) {
    done_logged = true;
    if (events != nullptr) events->record(now, EventKind::kRouteDone);
  }
}

}  // namespace strider::app
