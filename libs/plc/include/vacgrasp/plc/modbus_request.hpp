// Modbus TCP request framing and validation: one pure function over raw bytes,
// no sockets, no libmodbus, so a fuzz target can call it directly:
//
//   extern "C" int LLVMFuzzerTestOneInput(const uint8_t* d, size_t n) {
//     (void)vacgrasp::plc::parse_request(d, n);   // must never crash, hang or read past n
//     return 0;
//   }
//
// Link vacgrasp_plc (libs/plc). The server (modbus_server.hpp) calls it on
// every client's receive buffer.
#pragma once

#include <cstddef>
#include <cstdint>
#include <vector>

namespace vacgrasp::plc {

// Modbus exception codes (Modbus Application Protocol V1.1b3, section 7).
constexpr std::uint8_t kExIllegalFunction = 0x01;
constexpr std::uint8_t kExIllegalDataAddress = 0x02;
constexpr std::uint8_t kExIllegalDataValue = 0x03;

constexpr std::size_t kMbapHeaderSize = 7;     // transaction id, protocol id, length, unit id
constexpr std::size_t kMaxAduSize = 260;       // MBAP 7 + PDU 253 (the specification's limit)
// The largest MBAP length field accepted: one more register than the
// specification allows in a write of 16, so that a write of 124 registers is
// answered with exception 03 (as the map promises) instead of a closed connection.
constexpr std::uint16_t kMaxMbapLength = 256;
constexpr std::uint16_t kMaxReadCount = 125;   // function codes 3 and 4
constexpr std::uint16_t kMaxWriteCount = 123;  // function code 16

enum class FrameStatus {
  kIncomplete,  // a prefix of a frame: wait for more bytes
  kMalformed,   // not Modbus TCP (protocol id != 0, length field out of 2..kMaxMbapLength): drop the connection
  kRequest,     // one whole frame of frame_size bytes; exception != 0 says how to refuse it
};

struct ModbusRequest {
  FrameStatus status = FrameStatus::kIncomplete;
  std::size_t frame_size = 0;        // bytes of this frame (kRequest only)
  std::uint16_t transaction_id = 0;
  std::uint8_t unit_id = 0;
  std::uint8_t function = 0;
  std::uint16_t address = 0;
  std::uint16_t count = 0;           // registers read or written
  std::vector<std::uint16_t> values; // written values (6, 16)
  std::uint8_t exception = 0;        // 0: valid; else the exception to answer with
};

// Parses the first frame of `data` (a client's receive buffer). Supported:
// 3 and 4 (read, 1..125 registers), 6 (write one), 16 (write 1..123); any other
// function code is exception 01, a count out of range or a PDU whose length
// does not match its function is 03, a register outside 0..register_count-1 is 02
// (in that order, as the specification checks them).
ModbusRequest parse_request(const std::uint8_t* data, std::size_t size, std::size_t register_count);

}  // namespace vacgrasp::plc
