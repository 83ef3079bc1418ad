#pragma once
// CANopen (CiA 301) and the CiA 402 drive profile: the identifiers, command specifiers, object
// indices and state encodings Strider's master and the simulated drives both speak.
#include <cstdint>

#include "strider/hal/can_bus.hpp"

namespace strider::hal::canopen {

// Function codes (COB-ID = code + node id).
inline constexpr std::uint32_t kNmt = 0x000;
inline constexpr std::uint32_t kSync = 0x080;
inline constexpr std::uint32_t kEmcy = 0x080;
inline constexpr std::uint32_t kTpdo1 = 0x180;
inline constexpr std::uint32_t kRpdo1 = 0x200;
inline constexpr std::uint32_t kTpdo2 = 0x280;
inline constexpr std::uint32_t kSdoResponse = 0x580;  // server -> client
inline constexpr std::uint32_t kSdoRequest = 0x600;   // client -> server
inline constexpr std::uint32_t kHeartbeat = 0x700;

enum class NmtCommand : std::uint8_t {
  kStart = 0x01,
  kStop = 0x02,
  kPreOperational = 0x80,
  kResetNode = 0x81,
  kResetCommunication = 0x82,
};

enum class NmtState : std::uint8_t {
  kBootUp = 0x00,
  kStopped = 0x04,
  kOperational = 0x05,
  kPreOperational = 0x7F,
};

// SDO command bytes (expedited transfers only: every object Strider uses fits in 4 bytes).
inline constexpr std::uint8_t kSdoDownloadRequest = 0x23;  // | (4 - size) << 2
inline constexpr std::uint8_t kSdoDownloadResponse = 0x60;
inline constexpr std::uint8_t kSdoUploadRequest = 0x40;
inline constexpr std::uint8_t kSdoUploadResponse = 0x43;  // | (4 - size) << 2
inline constexpr std::uint8_t kSdoAbort = 0x80;

// SDO abort codes (CiA 301 table 22), those the drive and the master use.
inline constexpr std::uint32_t kAbortTimeout = 0x05040000;
inline constexpr std::uint32_t kAbortCommand = 0x05040001;
inline constexpr std::uint32_t kAbortReadOnly = 0x06010002;
inline constexpr std::uint32_t kAbortNoObject = 0x06020000;
inline constexpr std::uint32_t kAbortNotMappable = 0x06040041;
inline constexpr std::uint32_t kAbortLength = 0x06070010;
inline constexpr std::uint32_t kAbortNoSubindex = 0x06090011;
inline constexpr std::uint32_t kAbortRange = 0x06090030;
inline constexpr std::uint32_t kAbortGeneral = 0x08000000;
inline constexpr std::uint32_t kAbortDeviceState = 0x08000022;
[[nodiscard]] const char* abort_text(std::uint32_t code);

// Object dictionary entries.
inline constexpr std::uint16_t kDeviceType = 0x1000;
inline constexpr std::uint16_t kErrorRegister = 0x1001;
inline constexpr std::uint16_t kConsumerHeartbeat = 0x1016;
inline constexpr std::uint16_t kProducerHeartbeat = 0x1017;
inline constexpr std::uint16_t kRpdoComm = 0x1400;
inline constexpr std::uint16_t kRpdoMap = 0x1600;
inline constexpr std::uint16_t kTpdoComm = 0x1800;
inline constexpr std::uint16_t kTpdoMap = 0x1A00;
inline constexpr std::uint16_t kErrorCode = 0x603F;
inline constexpr std::uint16_t kControlword = 0x6040;
inline constexpr std::uint16_t kStatusword = 0x6041;
inline constexpr std::uint16_t kModesOfOperation = 0x6060;
inline constexpr std::uint16_t kModesDisplay = 0x6061;
inline constexpr std::uint16_t kPositionActual = 0x6064;
inline constexpr std::uint16_t kVelocityActual = 0x606C;
inline constexpr std::uint16_t kProfileAcceleration = 0x6083;
inline constexpr std::uint16_t kProfileDeceleration = 0x6084;
inline constexpr std::uint16_t kQuickStopDeceleration = 0x6085;
inline constexpr std::uint16_t kTargetVelocity = 0x60FF;
inline constexpr std::int8_t kModeProfileVelocity = 3;
inline constexpr std::int8_t kModeCyclicVelocity = 9;
inline constexpr std::uint32_t kPdoDisabled = 0x80000000U;  // COB-ID bit 31

// A PDO mapping entry: index << 16 | sub << 8 | bits.
constexpr std::uint32_t map_entry(std::uint16_t index, std::uint8_t sub, std::uint8_t bits) {
  return static_cast<std::uint32_t>(index) << 16 | static_cast<std::uint32_t>(sub) << 8 | bits;
}

// CiA 402 controlword commands.
inline constexpr std::uint16_t kCwDisableVoltage = 0x0000;
inline constexpr std::uint16_t kCwQuickStop = 0x0002;
inline constexpr std::uint16_t kCwShutdown = 0x0006;
inline constexpr std::uint16_t kCwSwitchOn = 0x0007;
inline constexpr std::uint16_t kCwEnableOperation = 0x000F;
inline constexpr std::uint16_t kCwFaultReset = 0x0080;

// CiA 402 power drive system states.
enum class PowerState : std::uint8_t {
  kNotReadyToSwitchOn,
  kSwitchOnDisabled,
  kReadyToSwitchOn,
  kSwitchedOn,
  kOperationEnabled,
  kQuickStopActive,
  kFaultReactionActive,
  kFault,
};
[[nodiscard]] PowerState decode_statusword(std::uint16_t sw);
// Statusword bits 0-6 for a state (bit 4 "voltage enabled" as given).
[[nodiscard]] std::uint16_t encode_state(PowerState s, bool voltage);
[[nodiscard]] const char* power_state_name(PowerState s);

// EMCY error codes the simulated drive raises.
inline constexpr std::uint16_t kEmcyHeartbeat = 0x8130;   // life guard / heartbeat error
inline constexpr std::uint16_t kEmcyPowerStage = 0x5441;  // safe torque off input

// Little-endian field access on frame data.
inline void put_u16(std::uint8_t* p, std::uint16_t v) {
  p[0] = static_cast<std::uint8_t>(v);
  p[1] = static_cast<std::uint8_t>(v >> 8);
}
inline void put_u32(std::uint8_t* p, std::uint32_t v) {
  for (int i = 0; i < 4; ++i) p[i] = static_cast<std::uint8_t>(v >> (8 * i));
}
inline std::uint16_t get_u16(const std::uint8_t* p) {
  return static_cast<std::uint16_t>(p[0] | p[1] << 8);
}
inline std::uint32_t get_u32(const std::uint8_t* p) {
  return static_cast<std::uint32_t>(p[0]) | static_cast<std::uint32_t>(p[1]) << 8 |
         static_cast<std::uint32_t>(p[2]) << 16 | static_cast<std::uint32_t>(p[3]) << 24;
}

[[nodiscard]] CanFrame nmt_frame(NmtCommand cmd, std::uint8_t node);  // node 0 = all
[[nodiscard]] CanFrame heartbeat_frame(std::uint8_t node, NmtState state);
[[nodiscard]] CanFrame sdo_download(std::uint8_t node, std::uint16_t index, std::uint8_t sub,
                                    std::uint32_t value, std::uint8_t size);
[[nodiscard]] CanFrame sdo_upload(std::uint8_t node, std::uint16_t index, std::uint8_t sub);

}  // namespace strider::hal::canopen
