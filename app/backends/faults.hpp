#pragma once
// The mission's fault schedule, applied to the simulated devices from the plant's step (on
// simulated time in lockstep, on mission time in real-time mode). Each record keeps when the
// fault actually began and ended for the report. Allocated at init; the step only reads it.
#include <atomic>
#include <vector>

#include "control.hpp"
#include "strider/app/config.hpp"
#include "strider/hal/sim/sim_can.hpp"
#include "strider/hal/sim/sim_gpio.hpp"
#include "strider/hal/sim/sim_plant.hpp"
#include "strider/hal/sim/sim_sensors.hpp"

namespace strider::app {

struct FaultRecord {
  FaultConfig config;
  hal::sim::SensorFaults* sensor = nullptr;  // dropout / nan_ranges target
  int drive = -1;                            // heartbeat_loss target
  core::TimeNs start = 0, end = 0;           // scheduled, mission time
  core::TimeNs began = -1, ended = -1;       // applied, mission time
};

class FaultInjector {
 public:
  struct Targets {
    hal::sim::SimCanNetwork* can = nullptr;
    hal::sim::SimPlant* plant = nullptr;
    hal::sim::SimGpioInput* estop = nullptr;
    std::atomic<bool>* command_silence = nullptr;  // the navigator holds its commands back
    void (*reenable)(void*) = nullptr;             // the operator's explicit enable
    void* reenable_context = nullptr;              // the drive task
    // pose_jump on the wheel odometry (reenable_context's), else on the simulator's pose.
    void (*odometry_jump)(void*, double, double, double) = nullptr;
    PoseMailbox* pose = nullptr;  // set_pose: the operator's pose (none: no prior map)
  };

  void init(std::vector<FaultRecord> records, const Targets& t, core::TimeNs t0) {
    records_ = std::move(records);
    targets_ = t;
    t0_ = t0;
  }
  void set_origin(core::TimeNs t0) { t0_ = t0; }

  void step(core::TimeNs now) {
    const core::TimeNs t = now - t0_;
    for (FaultRecord& r : records_) {
      if (r.began < 0 && t >= r.start) {
        apply(r, true);
        r.began = t;
        if (r.end <= r.start) r.ended = t;  // instantaneous
      } else if (r.began >= 0 && r.ended < 0 && t >= r.end) {
        apply(r, false);
        r.ended = t;
      }
    }
  }

  [[nodiscard]] const std::vector<FaultRecord>& records() const { return records_; }

 private:
  void apply(FaultRecord& r, bool on) {
    switch (r.config.kind) {
      case FaultKind::kSensorDropout:
        r.sensor->set_dropout(on);
        break;
      case FaultKind::kNanRanges:
        r.sensor->set_corrupt(on);
        break;
      case FaultKind::kPoseJump:
        if (on && targets_.odometry_jump != nullptr) {
          targets_.odometry_jump(targets_.reenable_context, r.config.jump[0], r.config.jump[1],
                                 r.config.jump[2]);
        } else if (on) {
          targets_.plant->jump_estimate(r.config.jump[0], r.config.jump[1], r.config.jump[2]);
        }
        break;
      case FaultKind::kKidnap:
        if (on) targets_.plant->kidnap({r.config.jump[0], r.config.jump[1], r.config.jump[2]});
        break;
      case FaultKind::kCanBusOff:
        targets_.can->set_state(on ? hal::CanBusState::kBusOff : hal::CanBusState::kErrorActive);
        break;
      case FaultKind::kHeartbeatLoss:
        targets_.plant->drive(static_cast<std::size_t>(r.drive)).set_heartbeat_silenced(on);
        break;
      case FaultKind::kEstopPress:
        targets_.estop->set(true);
        break;
      case FaultKind::kEstopRelease:
        targets_.estop->set(false);
        break;
      case FaultKind::kCommandSilence:
        targets_.command_silence->store(on, std::memory_order_relaxed);
        break;
      case FaultKind::kReenable:
        if (on) targets_.reenable(targets_.reenable_context);
        break;
      case FaultKind::kSetPose:
        if (on && targets_.pose != nullptr) {
          (void)targets_.pose->post(r.config.jump[0], r.config.jump[1], r.config.jump[2]);
        }
        break;
    }
  }

  std::vector<FaultRecord> records_;
  Targets targets_{};
  core::TimeNs t0_ = 0;
};

}  // namespace strider::app
