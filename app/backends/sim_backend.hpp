#pragma once
// The simulation backend: a world, the robot's body and plant (wheels, drives on a simulated
// CAN bus, collisions), simulated sensors (or, per sensor with `backend: wire`, the Linux
// drivers reading simulated devices over ptys and loopback UDP), the GPIO lines and the
// mission's fault schedule. In lockstep the plant steps the simulated clock; in real time it
// steps on its own thread, like hardware that does not wait. The true pose and world are
// exposed for scoring only (report, map.png), through sim().
#include <atomic>
#include <optional>
#include <thread>

#include "backend.hpp"
#include "event_log.hpp"
#include "faults.hpp"
#include "strider/app/config.hpp"
#include "strider/hal/linux/linux_clock.hpp"
#include "strider/hal/sim/sim_body.hpp"
#include "strider/hal/sim/sim_can.hpp"
#include "strider/hal/sim/sim_clock.hpp"
#include "strider/hal/sim/sim_gpio.hpp"
#include "strider/hal/sim/sim_plant.hpp"
#include "strider/hal/sim/sim_sensors.hpp"
#include "strider/hal/sim/sim_world.hpp"
#include "wire_sim.hpp"

namespace strider::app {

class SimBackend final : public Backend {
 public:
  // `realtime`: the devices read the host clock and the plant runs on its own thread.
  SimBackend(const MissionConfig& config, std::uint64_t seed, bool realtime);
  ~SimBackend() override;
  SimBackend(const SimBackend&) = delete;
  SimBackend& operator=(const SimBackend&) = delete;

  [[nodiscard]] const char* name() const override { return "sim"; }
  [[nodiscard]] bool open(core::Arena& arena, ErrorText& error) override;
  [[nodiscard]] bool connect(const AssemblyTargets& targets, ErrorText& error) override;
  [[nodiscard]] hal::Clock* lockstep_clock() override { return realtime_ ? nullptr : &clock_; }
  void start(core::TimeNs mission_t0) override;
  void stop() override;
  void write_report(JsonWriter& j) const override;
  [[nodiscard]] const SimBackend* sim() const override { return this; }

  // Scoring and the simulated mission's end (never read by the robot's decisions).
  [[nodiscard]] const hal::sim::SimWorld& world() const { return world_; }
  [[nodiscard]] const hal::sim::SimPlant& plant() const { return plant_; }
  [[nodiscard]] const FaultInjector& faults() const { return faults_; }
  [[nodiscard]] bool at_rest() const;
  [[nodiscard]] std::uint64_t frames_on_bus() const { return can_net_->frames_delivered(); }
  // Host time of the simulator's own parts (sensor rendering, the plant), sim_cost.hpp.
  [[nodiscard]] const hal::sim::SimCost& cost() const { return cost_; }
  // A `backend: wire` spinning lidar's first seconds of packets go to this pcap file.
  [[nodiscard]] bool capture_lidar(const std::string& path, double seconds, std::string& why) {
    return wire_.capture_lidar(path, seconds, why);
  }
  [[nodiscard]] std::size_t object_bytes() const override { return sizeof(*this); }

 private:
  static void step_hook(void* ctx, core::TimeNs now);
  [[nodiscard]] bool open_sensors(core::Arena& arena, ErrorText& error);
  [[nodiscard]] bool open_drives(core::Arena& arena, ErrorText& error);

  const MissionConfig& config_;
  std::uint64_t seed_;
  bool realtime_;
  hal::sim::SimClock clock_;
  hal::linux_backend::LinuxClock host_clock_;
  hal::sim::SimWorld world_;
  hal::sim::SimBody body_;
  std::optional<hal::sim::SimCanNetwork> can_net_;
  hal::sim::SimPlant plant_;
  std::optional<hal::sim::SimLaserScanner> scanners_[RobotDevices::kMaxScanners];
  std::optional<hal::sim::SimSpinningLidar> lidar_;
  std::optional<hal::sim::SimRgbdCamera> rgbd_;
  std::optional<hal::sim::SimImu> imu_;
  std::optional<hal::sim::SimGpioInput> estop_;
  hal::sim::SimGpioOutput motor_enable_;
  WireSim wire_;
  hal::sim::SimCost cost_;
  FaultInjector faults_;
  EventLog* events_ = nullptr;
  bool was_moving_ = false;
  std::thread plant_thread_;
  std::atomic<bool> plant_run_{false};
};

}  // namespace strider::app
