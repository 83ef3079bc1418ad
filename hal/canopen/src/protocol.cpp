#include "strider/hal/canopen/protocol.hpp"

namespace strider::hal::canopen {

const char* abort_text(std::uint32_t code) {
  switch (code) {
    case kAbortTimeout:
      return "SDO protocol timed out";
    case kAbortCommand:
      return "command specifier not valid";
    case kAbortReadOnly:
      return "attempt to write a read-only object";
    case kAbortNoObject:
      return "object does not exist";
    case kAbortNotMappable:
      return "object cannot be mapped to the PDO";
    case kAbortLength:
      return "data type length does not match";
    case kAbortNoSubindex:
      return "sub-index does not exist";
    case kAbortRange:
      return "value range of parameter exceeded";
    case kAbortGeneral:
      return "general error";
    case kAbortDeviceState:
      return "cannot transfer in the present device state";
    default:
      return "unknown abort code";
  }
}

PowerState decode_statusword(std::uint16_t sw) {
  if ((sw & 0x4F) == 0x00) return PowerState::kNotReadyToSwitchOn;
  if ((sw & 0x4F) == 0x40) return PowerState::kSwitchOnDisabled;
  if ((sw & 0x6F) == 0x21) return PowerState::kReadyToSwitchOn;
  if ((sw & 0x6F) == 0x23) return PowerState::kSwitchedOn;
  if ((sw & 0x6F) == 0x27) return PowerState::kOperationEnabled;
  if ((sw & 0x6F) == 0x07) return PowerState::kQuickStopActive;
  if ((sw & 0x4F) == 0x0F) return PowerState::kFaultReactionActive;
  if ((sw & 0x4F) == 0x08) return PowerState::kFault;
  return PowerState::kNotReadyToSwitchOn;
}

std::uint16_t encode_state(PowerState s, bool voltage) {
  std::uint16_t v = 0;
  switch (s) {
    case PowerState::kNotReadyToSwitchOn:
      v = 0x00;
      break;
    case PowerState::kSwitchOnDisabled:
      v = 0x40;
      break;
    case PowerState::kReadyToSwitchOn:
      v = 0x21;
      break;
    case PowerState::kSwitchedOn:
      v = 0x23;
      break;
    case PowerState::kOperationEnabled:
      v = 0x27;
      break;
    case PowerState::kQuickStopActive:
      v = 0x07;
      break;
    case PowerState::kFaultReactionActive:
      v = 0x0F;
      break;
    case PowerState::kFault:
      v = 0x08;
      break;
  }
  if (voltage) v |= 0x10;
  return v;
}

const char* power_state_name(PowerState s) {
  switch (s) {
    case PowerState::kNotReadyToSwitchOn:
      return "not ready to switch on";
    case PowerState::kSwitchOnDisabled:
      return "switch on disabled";
    case PowerState::kReadyToSwitchOn:
      return "ready to switch on";
    case PowerState::kSwitchedOn:
      return "switched on";
    case PowerState::kOperationEnabled:
      return "operation enabled";
    case PowerState::kQuickStopActive:
      return "quick stop active";
    case PowerState::kFaultReactionActive:
      return "fault reaction active";
    case PowerState::kFault:
      return "fault";
  }
  return "?";
}

CanFrame nmt_frame(NmtCommand cmd, std::uint8_t node) {
  CanFrame f;
  f.id = kNmt;
  f.dlc = 2;
  f.data[0] = static_cast<std::uint8_t>(cmd);
  f.data[1] = node;
  return f;
}

CanFrame heartbeat_frame(std::uint8_t node, NmtState state) {
  CanFrame f;
  f.id = kHeartbeat + node;
  f.dlc = 1;
  f.data[0] = static_cast<std::uint8_t>(state);
  return f;
}

CanFrame sdo_download(std::uint8_t node, std::uint16_t index, std::uint8_t sub, std::uint32_t value,
                      std::uint8_t size) {
  CanFrame f;
  f.id = kSdoRequest + node;
  f.dlc = 8;
  f.data[0] = static_cast<std::uint8_t>(kSdoDownloadRequest | (4 - size) << 2);
  put_u16(f.data + 1, index);
  f.data[3] = sub;
  put_u32(f.data + 4, value);
  return f;
}

CanFrame sdo_upload(std::uint8_t node, std::uint16_t index, std::uint8_t sub) {
  CanFrame f;
  f.id = kSdoRequest + node;
  f.dlc = 8;
  f.data[0] = kSdoUploadRequest;
  put_u16(f.data + 1, index);
  f.data[3] = sub;
  return f;
}

}  // namespace strider::hal::canopen
