// The CANopen CiA 402 pair: the simulated drive's protocol and power state machine on its own,
// driven byte by byte, and Strider's master bringing four of them up, following targets and
// surviving heartbeat loss, bus-off and a drive reboot.
#include <gtest/gtest.h>

#include <cmath>
#include <cstring>
#include <vector>

#include "strider/hal/canopen/cia402_master.hpp"
#include "strider/hal/canopen/protocol.hpp"
#include "strider/hal/sim/sim_can.hpp"
#include "strider/hal/sim/sim_cia402.hpp"
#include "strider/hal/sim/sim_clock.hpp"

namespace strider::hal {
namespace {

namespace co = canopen;
using core::from_ms;
using sim::SimCanBus;
using sim::SimCanNetwork;
using sim::SimCia402Drive;
using sim::SimClock;

struct Bench {
  core::Arena arena{"t"};
  SimClock clock;
  SimCanNetwork net{clock};
  SimCanBus* host = net.attach(arena, 512);
  SimCia402Drive drive;
  Bench() {
    sim::SimDriveConfig c;
    c.node_id = 5;
    drive.attach(c, net.attach(arena, 64));
    drive.power_on(clock.now());
  }
  // Advance the drive by `ms` milliseconds in 1 ms steps.
  void run(int ms, bool power = true) {
    for (int i = 0; i < ms; ++i) {
      clock.advance(from_ms(1));
      drive.step(clock.now(), 0.001, power);
    }
  }
  std::vector<CanFrame> drain() {
    std::vector<CanFrame> out;
    CanFrame f;
    while (host->receive(f).is_ok()) out.push_back(f);
    return out;
  }
  // One expedited SDO exchange; returns the reply.
  CanFrame sdo(const CanFrame& request) {
    drain();
    EXPECT_TRUE(host->send(request).is_ok());
    run(1);
    for (const CanFrame& f : drain()) {
      if (f.id == co::kSdoResponse + 5) return f;
    }
    ADD_FAILURE() << "no SDO reply";
    return {};
  }
  void write(std::uint16_t index, std::uint8_t sub, std::uint32_t v, std::uint8_t size) {
    const CanFrame r = sdo(co::sdo_download(5, index, sub, v, size));
    ASSERT_EQ(r.data[0], co::kSdoDownloadResponse)
        << std::hex << index << " abort " << co::get_u32(r.data + 4);
  }
  std::uint32_t abort_of(const CanFrame& r) {
    EXPECT_EQ(r.data[0], co::kSdoAbort);
    return co::get_u32(r.data + 4);
  }
  co::PowerState state() {
    const CanFrame r = sdo(co::sdo_upload(5, co::kStatusword, 0));
    return co::decode_statusword(co::get_u16(r.data + 4));
  }
};

TEST(SimCia402Drive, BootsAndServesItsObjectDictionary) {
  Bench b;
  const std::vector<CanFrame> boot = b.drain();
  ASSERT_EQ(boot.size(), 1U);
  EXPECT_EQ(boot[0].id, 0x705U);  // boot-up: heartbeat COB-ID with state 0
  EXPECT_EQ(boot[0].data[0], 0x00);
  CanFrame r = b.sdo(co::sdo_upload(5, co::kDeviceType, 0));
  EXPECT_EQ(r.data[0], 0x43);  // upload response, 4 bytes
  EXPECT_EQ(co::get_u32(r.data + 4), 0x00020192U);
  EXPECT_EQ(r.data[1], 0x00);
  EXPECT_EQ(r.data[2], 0x10);
  EXPECT_EQ(b.abort_of(b.sdo(co::sdo_upload(5, 0x2345, 0))), co::kAbortNoObject);
  EXPECT_EQ(b.abort_of(b.sdo(co::sdo_download(5, co::kStatusword, 0, 0, 2))), co::kAbortReadOnly);
  EXPECT_EQ(b.abort_of(b.sdo(co::sdo_download(5, co::kModesOfOperation, 0, 7, 1))),
            co::kAbortRange);
  EXPECT_EQ(b.abort_of(b.sdo(co::sdo_download(5, co::kControlword, 0, 6, 4))), co::kAbortLength);
  // Mapping entries change only with the mapping off and the PDO disabled.
  EXPECT_EQ(
      b.abort_of(b.sdo(co::sdo_download(5, co::kTpdoMap, 1, co::map_entry(0x6064, 0, 32), 4))),
      co::kAbortDeviceState);
  b.write(co::kTpdoComm, 1, co::kPdoDisabled | 0x185, 4);
  b.write(co::kTpdoMap, 0, 0, 1);
  b.write(co::kTpdoMap, 1, co::map_entry(co::kControlword, 0, 16), 4);  // not a TPDO object
  EXPECT_EQ(b.abort_of(b.sdo(co::sdo_download(5, co::kTpdoMap, 0, 1, 1))), co::kAbortNotMappable);
  // Another node's SDO is not answered.
  b.drain();
  ASSERT_TRUE(b.host->send(co::sdo_upload(6, co::kDeviceType, 0)).is_ok());
  b.run(2);
  EXPECT_TRUE(b.drain().empty());
}

TEST(SimCia402Drive, PowerStateMachineAndVelocity) {
  Bench b;
  EXPECT_EQ(b.state(), co::PowerState::kSwitchOnDisabled);
  b.write(co::kModesOfOperation, 0, static_cast<std::uint8_t>(co::kModeProfileVelocity), 1);
  // Operation is refused from switch on disabled: shutdown first.
  b.write(co::kControlword, 0, co::kCwEnableOperation, 2);
  EXPECT_EQ(b.state(), co::PowerState::kSwitchOnDisabled);
  b.write(co::kControlword, 0, co::kCwShutdown, 2);
  EXPECT_EQ(b.state(), co::PowerState::kReadyToSwitchOn);
  b.write(co::kControlword, 0, co::kCwSwitchOn, 2);
  EXPECT_EQ(b.state(), co::PowerState::kSwitchedOn);
  b.write(co::kControlword, 0, co::kCwEnableOperation, 2);
  EXPECT_EQ(b.state(), co::PowerState::kOperationEnabled);
  b.write(co::kTargetVelocity, 0, 50000, 4);
  b.run(1000);
  EXPECT_NEAR(b.drive.velocity(), 50000.0, 500.0);  // ramp (200k/s^2) and lag have settled
  const std::int32_t p0 = b.drive.position();
  b.run(100);
  EXPECT_NEAR(b.drive.position() - p0, 5000, 100);  // the encoder integrates the speed
  // Quick stop ramps down, then the drive drops to switch on disabled by itself.
  b.write(co::kControlword, 0, co::kCwQuickStop, 2);
  EXPECT_EQ(b.state(), co::PowerState::kQuickStopActive);
  b.run(1000);
  EXPECT_EQ(b.drive.velocity(), 0.0);
  EXPECT_EQ(b.state(), co::PowerState::kSwitchOnDisabled);
}

TEST(SimCia402Drive, HostHeartbeatLossFaultsAndResetNeedsARisingEdge) {
  Bench b;
  b.write(co::kConsumerHeartbeat, 1, 100U << 16 | 200U, 4);  // watch node 100, 200 ms
  b.write(co::kControlword, 0, co::kCwShutdown, 2);
  b.write(co::kControlword, 0, co::kCwEnableOperation, 2);
  ASSERT_EQ(b.state(), co::PowerState::kOperationEnabled);
  ASSERT_TRUE(b.host->send(co::heartbeat_frame(100, co::NmtState::kOperational)).is_ok());
  b.run(150);
  EXPECT_EQ(b.state(), co::PowerState::kOperationEnabled);  // within the consumer time
  b.run(100);                                               // silence past 200 ms
  bool emcy = false;
  for (const CanFrame& f : b.drain()) {
    if (f.id == co::kEmcy + 5 && co::get_u16(f.data) == co::kEmcyHeartbeat) emcy = true;
  }
  EXPECT_TRUE(emcy);
  EXPECT_EQ(b.state(), co::PowerState::kFault);
  EXPECT_EQ(b.drive.counters().host_heartbeat_timeouts, 1U);
  // Bit 7 held high does nothing; only a rising edge resets.
  b.write(co::kControlword, 0, co::kCwFaultReset, 2);
  EXPECT_EQ(b.state(), co::PowerState::kSwitchOnDisabled);
  b.write(co::kControlword, 0, co::kCwFaultReset | co::kCwShutdown, 2);
  EXPECT_EQ(b.state(), co::PowerState::kReadyToSwitchOn);
}

TEST(SimCia402Drive, SafeTorqueOffDisablesAndReports) {
  Bench b;
  b.write(co::kModesOfOperation, 0, 3, 1);
  b.write(co::kControlword, 0, co::kCwShutdown, 2);
  b.write(co::kControlword, 0, co::kCwEnableOperation, 2);
  b.write(co::kTargetVelocity, 0, 40000, 4);
  b.run(500);
  ASSERT_GT(b.drive.velocity(), 30000.0);
  b.drain();
  b.run(800, false);  // the motor-enable line drops
  EXPECT_EQ(b.drive.power_state(), co::PowerState::kSwitchOnDisabled);
  EXPECT_LT(std::fabs(b.drive.velocity()), 1000.0);  // coasting down, no torque
  int emcy = 0;
  for (const CanFrame& f : b.drain()) {
    if (f.id == co::kEmcy + 5 && co::get_u16(f.data) == co::kEmcyPowerStage) ++emcy;
  }
  EXPECT_EQ(emcy, 1);  // reported once, not every step
}

// Strider's master with four simulated drives on one bus.
struct Robot {
  core::Arena arena{"t"};
  SimClock clock;
  SimCanNetwork net{clock};
  SimCanBus* host = net.attach(arena, 512);
  SimCia402Drive drives[4];
  co::Cia402Master master;
  static constexpr double kCountsPerRad = 38.3 * 2000 / (2 * M_PI);
  Robot() : Robot(co::MasterConfig{}) {}
  explicit Robot(const co::MasterConfig& cfg) {
    co::DriveSpec specs[4];
    for (int i = 0; i < 4; ++i) {
      sim::SimDriveConfig c;
      c.node_id = static_cast<std::uint8_t>(i + 1);
      drives[i].attach(c, net.attach(arena, 64));
      drives[i].power_on(0);
      specs[i] = {c.node_id, kCountsPerRad, i < 2 ? 1 : -1};
    }
    EXPECT_TRUE(master.init(*host, specs, cfg).is_ok());
  }
  // The drives step every millisecond, the master every 20 ms (the control rate group).
  void run(int ms, double wheel = 0.0, bool enable = true) {
    run_request(ms, wheel, enable ? hal::DriveRequest::kEnable : hal::DriveRequest::kDisable);
  }
  void run_request(int ms, double wheel, hal::DriveRequest request) {
    const double targets[4] = {wheel, wheel, wheel, wheel};
    for (int i = 0; i < ms; ++i) {
      clock.advance(from_ms(1));
      for (SimCia402Drive& d : drives) d.step(clock.now(), 0.001, true);
      if (clock.now() % from_ms(20) == 0) {
        master.command(targets, request);
        master.update(clock.now());
      }
    }
  }
  // Every frame a listener on the bus sees while `fn` runs.
  template <typename Fn>
  std::vector<CanFrame> record(Fn fn) {
    CanFrame f;
    while (tap->receive(f).is_ok()) {
    }
    fn();
    std::vector<CanFrame> out;
    while (tap->receive(f).is_ok()) out.push_back(f);
    return out;
  }
  SimCanBus* tap = net.attach(arena, 8192);
};

TEST(Cia402Master, BringsDrivesUpAndFollowsTargets) {
  Robot r;
  r.run(2000, 0.0);
  EXPECT_TRUE(r.master.all_operational(r.clock.now()));
  for (int i = 0; i < 4; ++i) {
    EXPECT_EQ(r.drives[i].nmt_state(), co::NmtState::kOperational);
    EXPECT_EQ(r.drives[i].power_state(), co::PowerState::kOperationEnabled);
    EXPECT_EQ(r.master.status(i).phase, co::DrivePhase::kOperational);
  }
  EXPECT_EQ(r.master.counters().sdo_aborts, 0U);
  EXPECT_EQ(r.master.counters().sdo_timeouts, 0U);
  r.run(2000, 3.0);  // 3 rad/s at every wheel
  for (int i = 0; i < 4; ++i) {
    EXPECT_NEAR(r.master.status(i).velocity, 3.0, 0.05) << i;
    // Mirrored motors: the right drives spin the other way in counts.
    EXPECT_NEAR(r.drives[i].velocity(), (i < 2 ? 1 : -1) * 3.0 * Robot::kCountsPerRad, 600.0);
  }
  const double p0 = r.master.status(0).position;
  r.run(1000, 3.0);
  EXPECT_NEAR(r.master.status(0).position - p0, 3.0, 0.1);  // TPDO2 feedback, unwrapped
  // The position is stamped when its frame arrived (the SYNC the master sent at its last
  // update, answered a step later), not when the master read it, a control cycle after.
  for (std::size_t i = 0; i < 4; ++i) {
    const hal::AxisStatus a = r.master.axis(i);
    EXPECT_GT(a.position_stamp, r.clock.now() - from_ms(20)) << i;
    EXPECT_LT(a.position_stamp, r.clock.now()) << i;
  }
  // Disabled: the drives hold switched on with no torque.
  r.run(1000, 3.0, false);
  for (int i = 0; i < 4; ++i) EXPECT_EQ(r.drives[i].power_state(), co::PowerState::kSwitchedOn);
}

TEST(Cia402Master, HeartbeatLossBusOffAndRebootAreRecovered) {
  Robot r;
  r.run(2000, 1.0);
  ASSERT_TRUE(r.master.all_operational(r.clock.now()));
  // Drive 3 goes silent: lost within the 350 ms timeout, back after it beats again.
  r.drives[2].set_heartbeat_silenced(true);
  r.run(500, 1.0);
  EXPECT_EQ(r.master.status(2).phase, co::DrivePhase::kLost);
  // Still listening, it was ordered out of operational and quick-stopped its wheel.
  EXPECT_EQ(r.drives[2].nmt_state(), co::NmtState::kStopped);
  r.run(400, 1.0);
  EXPECT_EQ(r.drives[2].velocity(), 0.0);
  EXPECT_FALSE(r.master.all_operational(r.clock.now()));
  EXPECT_EQ(r.master.counters().heartbeat_losses, 1U);
  r.drives[2].set_heartbeat_silenced(false);
  r.run(3000, 1.0);
  EXPECT_TRUE(r.master.all_operational(r.clock.now()));
  // Bus-off for 1.5 s: every drive loses the host heartbeat, stops and faults; all come back.
  r.net.set_state(CanBusState::kBusOff);
  r.run(1500, 1.0);
  for (int i = 0; i < 4; ++i) EXPECT_EQ(r.drives[i].power_state(), co::PowerState::kFault);
  EXPECT_GT(r.master.counters().tx_failures, 0U);
  r.net.set_state(CanBusState::kErrorActive);
  r.run(4000, 1.0);
  EXPECT_TRUE(r.master.all_operational(r.clock.now()));
  EXPECT_GT(r.master.counters().fault_resets, 0U);
  // A drive that reboots by itself is configured again.
  const auto boots = r.master.counters().boots;
  r.drives[1].power_on(r.clock.now());
  r.run(3000, 1.0);
  EXPECT_EQ(r.master.counters().boots, boots + 1);
  EXPECT_TRUE(r.master.all_operational(r.clock.now()));
  EXPECT_NEAR(r.master.status(1).velocity, 1.0, 0.05);
}

TEST(Cia402Master, StaleSdoRepliesAreRejected) {
  Robot r;
  // Inject a reply to an object the master never asked for while it configures.
  r.run(30);
  CanFrame bogus;
  bogus.id = co::kSdoResponse + 1;
  bogus.dlc = 8;
  bogus.data[0] = co::kSdoDownloadResponse;
  co::put_u16(bogus.data + 1, 0x1234);
  SimCanBus* rogue = r.net.attach(r.arena, 4);
  ASSERT_TRUE(rogue->send(bogus).is_ok());
  r.run(2000);
  EXPECT_GE(r.master.counters().sdo_mismatched, 1U);
  EXPECT_TRUE(r.master.all_operational(r.clock.now()));
}

// Quick stop: controlword 0x0002 in RPDO1 on the wire, the drive ramps down at 0x6085 and
// drops torque by itself; the master holds it ready without torque until asked again.
TEST(Cia402Master, QuickStopRampsDownAndHoldsWithoutTorque) {
  Robot r;
  r.run(2000, 3.0);
  ASSERT_TRUE(r.master.all_operational(r.clock.now()));
  r.run(1500, 3.0);
  const std::vector<CanFrame> wire =
      r.record([&] { r.run_request(60, 3.0, hal::DriveRequest::kQuickStop); });
  int quick = 0;
  for (const CanFrame& f : wire) {
    if (f.id >= 0x201 && f.id <= 0x204) {
      ASSERT_EQ(f.dlc, 6);
      EXPECT_EQ(co::get_u16(f.data), co::kCwQuickStop);
      EXPECT_EQ(co::get_u32(f.data + 2), 0U);  // no target during a quick stop
      ++quick;
    }
  }
  EXPECT_EQ(quick, 4 * 3);  // every drive, every control cycle
  for (const SimCia402Drive& d : r.drives) {
    EXPECT_EQ(d.power_state(), co::PowerState::kQuickStopActive);
  }
  r.run_request(1500, 3.0, hal::DriveRequest::kQuickStop);
  for (int i = 0; i < 4; ++i) {
    EXPECT_EQ(r.drives[i].velocity(), 0.0);
    // Stopped: switch on disabled by itself, then held ready (no torque) by the master.
    EXPECT_EQ(r.drives[i].power_state(), co::PowerState::kReadyToSwitchOn) << i;
    EXPECT_FALSE(r.master.axis(i).enabled);
  }
  EXPECT_EQ(r.master.counters().quick_stops, 1U);
  // And back: enable walks the state machine up again.
  r.run(1500, 1.0);
  EXPECT_TRUE(r.master.all_ready(r.clock.now(), true));
  EXPECT_NEAR(r.master.status(0).velocity, 1.0, 0.05);
}

// The e-stop fast path: one quick-stop frame per drive at once, whatever update() is doing.
TEST(Cia402Master, EmergencyStopSendsEveryDriveItsQuickStopAtOnce) {
  Robot r;
  r.run(2000, 2.0);
  const std::vector<CanFrame> wire = r.record([&] { r.master.emergency_stop(); });
  ASSERT_EQ(wire.size(), 4U);
  for (int i = 0; i < 4; ++i) {
    EXPECT_EQ(wire[i].id, 0x201U + i);
    EXPECT_EQ(wire[i].dlc, 6);
    const std::uint8_t want[6] = {0x02, 0x00, 0, 0, 0, 0};
    for (int k = 0; k < 6; ++k) EXPECT_EQ(wire[i].data[k], want[k]) << i << " byte " << k;
  }
  EXPECT_EQ(r.master.counters().estop_frames.load(), 4U);
  r.run(5);
  for (const SimCia402Drive& d : r.drives) {
    EXPECT_EQ(d.power_state(), co::PowerState::kQuickStopActive);
  }
}

// Without SYNC the drives are told to send their TPDOs on a 10 ms event timer.
TEST(Cia402Master, WithoutSyncTpdosRunOnTheirEventTimers) {
  co::MasterConfig cfg;
  cfg.sync = false;
  Robot r(cfg);
  r.run(2000, 0.0);
  ASSERT_TRUE(r.master.all_operational(r.clock.now()));
  const std::vector<CanFrame> wire = r.record([&] { r.run(200, 1.0); });
  int sync = 0, tpdo1 = 0;
  for (const CanFrame& f : wire) {
    if (f.id == co::kSync) ++sync;
    if (f.id == co::kTpdo1 + 1) ++tpdo1;
  }
  EXPECT_EQ(sync, 0);
  EXPECT_NEAR(tpdo1, 20, 2);  // every 10 ms for 200 ms
}

// The start-up reads the device type first: a controller that is not a CiA 402 drive is
// refused (failed), never driven.
TEST(Cia402Master, ADeviceOfAnotherProfileIsRefused) {
  core::Arena arena{"t"};
  SimClock clock;
  SimCanNetwork net{clock};
  SimCanBus* host = net.attach(arena, 256);
  SimCanBus* impostor = net.attach(arena, 256);
  co::Cia402Master master;
  const co::DriveSpec spec[] = {{7, 1000.0, 1}};
  ASSERT_TRUE(master.init(*host, spec, co::MasterConfig{}).is_ok());
  for (int ms = 0; ms < 400; ++ms) {
    clock.advance(from_ms(1));
    CanFrame f;
    while (impostor->receive(f).is_ok()) {
      if (f.id == co::kNmt && f.data[0] == 0x82) {
        (void)impostor->send(co::heartbeat_frame(7, co::NmtState::kBootUp));
      }
      if (f.id == co::kSdoRequest + 7 && f.data[0] == co::kSdoUploadRequest) {
        CanFrame reply;
        reply.id = co::kSdoResponse + 7;
        reply.dlc = 8;
        reply.data[0] = co::kSdoUploadResponse;
        co::put_u16(reply.data + 1, co::kDeviceType);
        co::put_u32(reply.data + 4, 0x00000191);  // CiA 401 I/O module
        (void)impostor->send(reply);
      }
    }
    if (clock.now() % from_ms(20) == 0) {
      master.command({}, hal::DriveRequest::kEnable);
      master.update(clock.now());
    }
    if (master.status(0).phase == co::DrivePhase::kFailed) break;
  }
  EXPECT_EQ(master.status(0).phase, co::DrivePhase::kFailed);
}

// Bad frames from the bus: each kind counted, none of them disturbs the drives.
TEST(Cia402Master, BadFramesAreCountedAndIgnored) {
  Robot r;
  r.run(2000, 1.0);
  ASSERT_TRUE(r.master.all_operational(r.clock.now()));
  SimCanBus* rogue = r.net.attach(r.arena, 16);
  CanFrame f;
  f.id = co::kHeartbeat + 1;  // heartbeat with DLC 2
  f.dlc = 2;
  f.data[0] = 0x05;
  ASSERT_TRUE(rogue->send(f).is_ok());
  f = CanFrame{};
  f.id = co::kTpdo1 + 2;  // RTR frame
  f.flags = CanFrame::kRemote;
  ASSERT_TRUE(rogue->send(f).is_ok());
  f = CanFrame{};
  f.id = 0x18FF0001;  // extended frame
  f.flags = CanFrame::kExtended;
  f.dlc = 8;
  ASSERT_TRUE(rogue->send(f).is_ok());
  f = CanFrame{};
  f.id = co::kTpdo1 + 0x55;  // a node nobody configured
  f.dlc = 6;
  ASSERT_TRUE(rogue->send(f).is_ok());
  const co::MasterCounters& c = r.master.counters();
  const std::uint64_t malformed = c.malformed, ignored = c.ignored, unexpected = c.unexpected;
  r.run(100, 1.0);
  EXPECT_EQ(c.malformed, malformed + 1);
  EXPECT_EQ(c.ignored, ignored + 2);
  EXPECT_EQ(c.unexpected, unexpected + 1);
  EXPECT_TRUE(r.master.all_operational(r.clock.now()));
}

// An EMCY burst (a drive chattering about a warning): every message counted, the last code
// kept, nothing lost or faulted by it; the statusword alone says whether the drive faulted.
TEST(Cia402Master, EmcyBurstsAreCountedWithoutDisturbingTheDrives) {
  Robot r;
  r.run(2000, 1.0);
  ASSERT_TRUE(r.master.all_operational(r.clock.now()));
  SimCanBus* chatter = r.net.attach(r.arena, 4);
  const std::uint64_t before = r.master.counters().emcy;
  for (int i = 0; i < 300; ++i) {
    CanFrame f;
    f.id = co::kEmcy + 3;
    f.dlc = 8;
    co::put_u16(f.data, static_cast<std::uint16_t>(0x4210 + (i % 2)));  // temperature warnings
    f.data[2] = 0x08;
    ASSERT_TRUE(chatter->send(f).is_ok());
    if (i % 100 == 99) r.run(20, 1.0);  // three bursts of 100 frames, one per control cycle
  }
  r.run(200, 1.0);
  EXPECT_EQ(r.master.counters().emcy, before + 300);
  EXPECT_EQ(r.master.status(2).last_emcy, 0x4211);
  EXPECT_TRUE(r.master.all_operational(r.clock.now()));
  EXPECT_EQ(r.host->counters().rx_overruns, 0U);
}

// A scripted peer for the timeout tests: boots when reset, and answers (or not) as told.
struct FakeDrive {
  std::uint8_t node = 7;
  bool answer_sdo = true;
  std::uint16_t statusword = 0x0040;  // switch on disabled, whatever it is told
  void serve(SimCanBus* bus, core::TimeNs now) {
    CanFrame f;
    while (bus->receive(f).is_ok()) {
      if (f.id == co::kNmt && f.data[0] == 0x82 && (f.data[1] == node || f.data[1] == 0)) {
        (void)bus->send(co::heartbeat_frame(node, co::NmtState::kBootUp));
      }
      if (answer_sdo && f.id == co::kSdoRequest + node) {
        CanFrame r;
        r.id = co::kSdoResponse + node;
        r.dlc = 8;
        std::memcpy(r.data, f.data, 4);
        r.data[0] =
            f.data[0] == co::kSdoUploadRequest ? co::kSdoUploadResponse : co::kSdoDownloadResponse;
        if (f.data[0] == co::kSdoUploadRequest) co::put_u32(r.data + 4, 0x00020192);
        (void)bus->send(r);
      }
      if (f.id == co::kSync) {
        CanFrame t;
        t.id = co::kTpdo1 + node;
        t.dlc = 6;
        co::put_u16(t.data, statusword);
        (void)bus->send(t);
      }
    }
    if (now % from_ms(100) == 0)
      (void)bus->send(co::heartbeat_frame(node, co::NmtState::kOperational));
  }
};

struct TimeoutBench {
  core::Arena arena{"t"};
  SimClock clock;
  SimCanNetwork net{clock};
  SimCanBus* host = net.attach(arena, 512);
  SimCanBus* peer = net.attach(arena, 512);
  FakeDrive fake;
  bool present = true;
  co::Cia402Master master;
  TimeoutBench() {
    const co::DriveSpec spec[] = {{7, 1000.0, 1}};
    EXPECT_TRUE(master.init(*host, spec, co::MasterConfig{}).is_ok());
  }
  void run(int ms) {
    for (int i = 0; i < ms; ++i) {
      clock.advance(from_ms(1));
      if (present) {
        fake.serve(peer, clock.now());
      } else {
        CanFrame f;
        while (peer->receive(f).is_ok()) {
        }
      }
      if (clock.now() % from_ms(20) == 0) {
        master.command({}, hal::DriveRequest::kEnable);
        master.update(clock.now());
      }
    }
  }
};

// No boot-up within the boot timeout (1 s): failed, then tried again after the pause.
TEST(Cia402Master, NoBootUpIsAFailureRetriedAfterAPause) {
  TimeoutBench b;
  b.present = false;
  b.run(1100);
  EXPECT_EQ(b.master.status(0).phase, co::DrivePhase::kFailed);
  b.present = true;
  b.run(1500);  // retried: reset again, answered, configured
  EXPECT_NE(b.master.status(0).phase, co::DrivePhase::kFailed);
  EXPECT_NE(b.master.status(0).phase, co::DrivePhase::kWaitBoot);
}

// SDO requests nobody answers: 100 ms each, three retries, then failed with the timeout abort.
TEST(Cia402Master, UnansweredSdoTimesOutRetriesAndFails) {
  TimeoutBench b;
  b.fake.answer_sdo = false;
  b.run(700);
  EXPECT_EQ(b.master.status(0).phase, co::DrivePhase::kFailed);
  EXPECT_EQ(b.master.counters().sdo_timeouts, 4U);  // the first try and three retries
  EXPECT_EQ(b.master.status(0).last_abort, co::kAbortTimeout);
}

// A drive that never leaves "switch on disabled": each 500 ms without the transition is counted,
// the command is kept up, and the drive is never reported ready.
TEST(Cia402Master, AStuckTransitionIsCountedAndNeverReady) {
  TimeoutBench b;
  b.run(600);  // configured and started by now
  const std::uint64_t t0 = b.master.counters().transition_timeouts;
  b.run(2000);
  EXPECT_GE(b.master.counters().transition_timeouts, t0 + 3);
  EXPECT_LE(b.master.counters().transition_timeouts, t0 + 5);
  EXPECT_EQ(b.master.status(0).phase, co::DrivePhase::kEnabling);
  EXPECT_FALSE(b.master.all_ready(b.clock.now(), false));
}

// Bus-off storms: the bus flapping every 60 ms for two seconds; afterwards all is recovered.
TEST(Cia402Master, BusOffStormIsSurvived) {
  Robot r;
  r.run(2000, 1.0);
  for (int i = 0; i < 34; ++i) {
    r.net.set_state(i % 2 == 0 ? CanBusState::kBusOff : CanBusState::kErrorActive);
    r.run(60, 1.0);
  }
  r.net.set_state(CanBusState::kErrorActive);
  r.run(5000, 1.0);
  EXPECT_TRUE(r.master.all_operational(r.clock.now()));
  EXPECT_GT(r.master.counters().tx_failures, 0U);
  EXPECT_NEAR(r.master.status(0).velocity, 1.0, 0.05);
}

// Leaving: torque off and the drives quiet (NMT pre-operational: no more PDOs).
TEST(Cia402Master, ReleaseDisablesAndSilencesEveryDrive) {
  Robot r;
  r.run(2000, 1.0);
  ASSERT_TRUE(r.master.all_operational(r.clock.now()));
  r.master.release();
  for (int i = 0; i < 100; ++i) {  // the drives alone: nobody drives the master any more
    r.clock.advance(from_ms(1));
    for (SimCia402Drive& d : r.drives) d.step(r.clock.now(), 0.001, true);
  }
  for (const SimCia402Drive& d : r.drives) {
    EXPECT_EQ(d.nmt_state(), co::NmtState::kPreOperational);
    EXPECT_EQ(d.power_state(), co::PowerState::kSwitchOnDisabled);
  }
  const std::vector<CanFrame> after = r.record([&] {
    for (int i = 0; i < 100; ++i) {
      r.clock.advance(from_ms(1));
      for (SimCia402Drive& d : r.drives) d.step(r.clock.now(), 0.001, true);
    }
  });
  for (const CanFrame& f : after) {
    EXPECT_FALSE((f.id & 0x780) == co::kTpdo1 || (f.id & 0x780) == co::kTpdo2) << std::hex << f.id;
  }
}

// A drive that drops out of NMT operational (another master, its own error behaviour) is
// started again.
TEST(Cia402Master, ADriveThatLeavesOperationalIsStartedAgain) {
  Robot r;
  r.run(2000, 1.0);
  SimCanBus* rogue = r.net.attach(r.arena, 16);
  ASSERT_TRUE(rogue->send(co::nmt_frame(co::NmtCommand::kPreOperational, 2)).is_ok());
  r.run(400, 1.0);
  EXPECT_GE(r.master.counters().nmt_restarts, 1U);
  EXPECT_EQ(r.drives[1].nmt_state(), co::NmtState::kOperational);
  r.run(1000, 1.0);
  EXPECT_TRUE(r.master.all_operational(r.clock.now()));
}

}  // namespace
}  // namespace strider::hal
