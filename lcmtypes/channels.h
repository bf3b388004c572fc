// LCM channel names of the bench, shared by drivers/runtime (publishers),
// the logger and the tools that reduce logs.
#pragma once

namespace samara::channels {

inline constexpr char kForceTorque[] = "SAMARA_FT";
inline constexpr char kTurntableState[] = "SAMARA_TURNTABLE_STATE";
inline constexpr char kTurntableCommand[] = "SAMARA_TURNTABLE_CMD";
inline constexpr char kPower[] = "SAMARA_POWER";
inline constexpr char kSupplyState[] = "SAMARA_SUPPLY_STATE";
inline constexpr char kSupplyCommand[] = "SAMARA_SUPPLY_CMD";
inline constexpr char kTachometer[] = "SAMARA_TACH";
inline constexpr char kRunMarker[] = "SAMARA_RUN_MARKER";
inline constexpr char kLogInfo[] = "SAMARA_LOG_INFO";
inline constexpr char kDeviceStatus[] = "SAMARA_DEVICE_STATUS";
inline constexpr char kSession[] = "SAMARA_SESSION";
// logger_status_t: a `samara log` beside the rig whose recording failed.
inline constexpr char kLoggerStatus[] = "SAMARA_LOGGER_STATUS";

}  // namespace samara::channels
