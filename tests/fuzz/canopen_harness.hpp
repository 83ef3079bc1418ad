#pragma once
// Fuzz harness for the CAN frame decoders: bytes become CAN frames (2 bytes id, 1 byte dlc and
// flags, 8 bytes data) injected onto a bus shared by Strider's CANopen master (four drives
// configured), a simulated CiA 402 drive, Strider's ODrive master (two axes) and a simulated
// ODrive axis, interleaved with their cycles. Whatever arrives, none may crash, read out of
// bounds or stop counting; all keep answering.
#include <cstddef>
#include <cstdint>
#include <cstring>

#include "strider/core/arena.hpp"
#include "strider/hal/canopen/cia402_master.hpp"
#include "strider/hal/odrive/odrive_master.hpp"
#include "strider/hal/sim/sim_can.hpp"
#include "strider/hal/sim/sim_cia402.hpp"
#include "strider/hal/sim/sim_clock.hpp"
#include "strider/hal/sim/sim_odrive.hpp"

namespace strider::fuzz {

struct CanopenHarness {
  core::Arena arena{"fuzz"};
  hal::sim::SimClock clock;
  hal::sim::SimCanNetwork net{clock};
  hal::sim::SimCanBus* host = net.attach(arena, 256);
  hal::sim::SimCanBus* injector = net.attach(arena, 4);
  hal::sim::SimCia402Drive drive;
  hal::canopen::Cia402Master master;
  hal::sim::SimCanBus* odrive_bus = net.attach(arena, 256);
  hal::sim::SimOdriveAxis axis;
  hal::odrive::OdriveMaster odrive;

  CanopenHarness() {
    hal::sim::SimDriveConfig dc;
    dc.node_id = 2;
    drive.attach(dc, net.attach(arena, 256));
    drive.power_on(0);
    const hal::canopen::DriveSpec specs[] = {
        {1, 1000.0, 1}, {2, 1000.0, 1}, {3, 1000.0, -1}, {4, 1000.0, -1}};
    (void)master.init(*host, specs, hal::canopen::MasterConfig{});
    hal::sim::SimOdriveConfig oc;
    oc.node_id = 5;
    axis.attach(oc, net.attach(arena, 256));
    axis.power_on(0);
    const hal::odrive::AxisSpec axes[] = {{5, 3.0, 1}, {6, 3.0, -1}};
    (void)odrive.init(*odrive_bus, axes, hal::odrive::OdriveConfig{});
  }

  void run(const std::uint8_t* data, std::size_t size) {
    const double targets[4] = {1.0, 1.0, 1.0, 1.0};
    hal::CanFrame f;
    while (size >= 11) {
      f = hal::CanFrame{};
      f.id = static_cast<std::uint32_t>(data[0] | (data[1] & 0x07) << 8);  // 11-bit ids
      f.dlc = data[2] & 0x0F;  // up to 15: the bus refuses > 8
      f.flags = static_cast<std::uint8_t>((data[2] >> 4) & 0x07);
      std::memcpy(f.data, data + 3, 8);
      (void)injector->send(f);
      data += 11;
      size -= 11;
      clock.advance(core::from_ms(1));
      drive.step(clock.now(), 0.001, (f.data[7] & 1) != 0);
      axis.step(clock.now(), 0.001, (f.data[7] & 2) != 0);
      if (clock.now() % core::from_ms(20) == 0) {
        // The request follows the input too, so every request path meets bad frames.
        const auto request = static_cast<hal::DriveRequest>(f.data[6] % 3);
        master.command(targets, request);
        master.update(clock.now());
        odrive.command(targets, request);
        odrive.update(clock.now());
      }
      hal::CanFrame sink;
      while (injector->receive(sink).is_ok()) {
      }
    }
  }
};

}  // namespace strider::fuzz
