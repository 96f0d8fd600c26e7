// The PLC register map of the Modbus bridge (issue 11, docs/plc.md): holding
// registers, 0-based addresses, 16-bit words. Input registers (function code
// 4) mirror them. These addresses are a contract with PLC programs in the
// field: add registers in unused addresses, never move one.
#pragma once

#include <cstddef>
#include <cstdint>

namespace vacgrasp::plc {

constexpr std::size_t kRegisterCount = 500;   // addresses 0..499; anything else is exception 02

// PLC -> bridge (the only writable area: 0..kPlcAreaEnd-1; a write above is exception 02)
constexpr std::uint16_t kControl = 0;
constexpr std::uint16_t kRequestId = 1;
constexpr std::uint16_t kPlcHeartbeat = 2;
constexpr std::uint16_t kPlcAreaEnd = 100;

// CONTROL bits
constexpr std::uint16_t kCtlTrigger = 1u << 0;
constexpr std::uint16_t kCtlResultAck = 1u << 1;
constexpr std::uint16_t kCtlReset = 1u << 2;

// bridge -> PLC
constexpr std::uint16_t kStatus = 100;
constexpr std::uint16_t kHeartbeat = 101;
constexpr std::uint16_t kErrorCode = 102;
constexpr std::uint16_t kResultsQueued = 103;
constexpr std::uint16_t kResultsLost = 104;   // uint32, 104-105
constexpr std::uint16_t kGripperState = 110;
constexpr std::uint16_t kGripperFault = 111;
constexpr std::uint16_t kCupVacuumMbar = 112;  // 112 cup 1, 113 cup 2
constexpr std::uint16_t kGripperBits = 114;
constexpr std::uint16_t kTestInt32 = 120;      // 120-121: 1000000
constexpr std::uint16_t kTestFloat32 = 122;    // 122-123: 1.0f

// STATUS bits
constexpr std::uint16_t kStReady = 1u << 0;
constexpr std::uint16_t kStBusy = 1u << 1;
constexpr std::uint16_t kStAcquired = 1u << 2;
constexpr std::uint16_t kStResultValid = 1u << 3;
constexpr std::uint16_t kStError = 1u << 4;
constexpr std::uint16_t kStQueueOverflow = 1u << 5;
constexpr std::uint16_t kStPlcHeartbeatLost = 1u << 6;
constexpr std::uint16_t kStTriggerAck = 1u << 7;

// GRIPPER_BITS
constexpr std::uint16_t kGripSealCup1 = 1u << 0;
constexpr std::uint16_t kGripSealCup2 = 1u << 1;
constexpr std::uint16_t kGripPartPresent = 1u << 2;

// ERROR_CODE values (int16)
constexpr std::int16_t kErrNone = 0;
constexpr std::int16_t kErrTriggerRejected = 10;  // busy, not ready, or the controller refused it
constexpr std::int16_t kErrPlcHeartbeatLost = 11;
constexpr std::int16_t kErrControllerSilent = 12;  // no CellStatus for controller_timeout_s (not latched)

// The result block, 200..410: written whole between two Modbus requests.
constexpr std::uint16_t kResultId = 200;
constexpr std::uint16_t kResultRequestId = 201;
constexpr std::uint16_t kResultCode = 202;
constexpr std::uint16_t kObjectCount = 203;
constexpr std::uint16_t kPickCount = 204;
constexpr std::uint16_t kFrameTimeS = 205;     // uint32, 205-206
constexpr std::uint16_t kFrameTimeMs = 207;
constexpr std::uint16_t kProcessingMs = 208;
constexpr std::uint16_t kPickRecords = 210;    // record k at 210 + 20 k
constexpr std::uint16_t kPickRecordSize = 20;
constexpr std::size_t kMaxPicks = 10;
constexpr std::uint16_t kResultIdGuard = 410;
constexpr std::uint16_t kResultBlockBegin = kResultId;
constexpr std::size_t kResultBlockSize = kResultIdGuard - kResultId + 1;  // 211 words

// Offsets inside a pick record
constexpr std::uint16_t kPickObjectId = 0;
constexpr std::uint16_t kPickFlags = 1;
constexpr std::uint16_t kPickX = 2, kPickY = 4, kPickZ = 6;   // int32 micrometres
constexpr std::uint16_t kPickA = 8, kPickB = 10, kPickC = 12; // int32 millidegrees (ZYX: A about Z, B about Y', C about X'')
constexpr std::uint16_t kPickVacuumLevel = 14;                 // 1-based index in the gripper file, 0 none
constexpr std::uint16_t kPickSetpointMbar = 15;
constexpr std::uint16_t kPickForceMin = 16;                    // int32 mN, F_v,min per cup
constexpr std::uint16_t kPickMassG = 18;
constexpr std::uint16_t kPickReason = 19;

// Pick record flags
constexpr std::uint16_t kPickFeasible = 1u << 0;
constexpr std::uint16_t kPickMergedSuspected = 1u << 1;
constexpr std::uint16_t kPickCutByBorder = 1u << 2;
constexpr std::uint16_t kPickFewPoints = 1u << 3;

// Pick record reason codes (docs/plc.md)
constexpr std::uint16_t kReasonOk = 0;
constexpr std::uint16_t kReasonOffSurface = 1;      // REJECT_OFF_SURFACE
constexpr std::uint16_t kReasonNoSeal = 2;          // REJECT_NO_SEAL
constexpr std::uint16_t kReasonForce = 3;           // REJECT_FORCE
constexpr std::uint16_t kReasonMoment = 4;          // REJECT_MOMENT
constexpr std::uint16_t kReasonNoSurface = 5;       // REJECT_NO_SURFACE
constexpr std::uint16_t kReasonNoVacuumLevel = 6;   // feasible but no vacuum level given
constexpr std::uint16_t kReasonOther = 9;           // infeasible, no reject flag

// RESULT_CODE values (int16); the vision codes of vg::CellStatus pass through.
constexpr std::int16_t kResultOk = 0;
constexpr std::int16_t kResultNoObject = 1;
constexpr std::int16_t kResultNoFeasibleGrasp = 2;
constexpr std::int16_t kResultNoTable = 3;
constexpr std::int16_t kResultJobTimeout = -1;
constexpr std::int16_t kResultCameraLost = -2;
constexpr std::int16_t kResultInternal = -3;

// 32-bit values take two registers: high word first (big), or swapped (little).
enum class WordOrder { kBig, kLittle };

inline void put_u32(std::uint16_t* at, std::uint32_t v, WordOrder order) {
  const auto hi = static_cast<std::uint16_t>(v >> 16), lo = static_cast<std::uint16_t>(v & 0xFFFFu);
  at[0] = order == WordOrder::kBig ? hi : lo;
  at[1] = order == WordOrder::kBig ? lo : hi;
}
inline std::uint32_t get_u32(const std::uint16_t* at, WordOrder order) {
  const std::uint32_t a = at[0], b = at[1];
  return order == WordOrder::kBig ? (a << 16) | b : (b << 16) | a;
}
inline void put_i32(std::uint16_t* at, std::int32_t v, WordOrder order) {
  put_u32(at, static_cast<std::uint32_t>(v), order);
}
void put_f32(std::uint16_t* at, float v, WordOrder order);

}  // namespace vacgrasp::plc
