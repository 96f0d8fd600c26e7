#include <vacgrasp/plc/modbus_request.hpp>

namespace vacgrasp::plc {

namespace {
std::uint16_t be16(const std::uint8_t* p) { return static_cast<std::uint16_t>((p[0] << 8) | p[1]); }
}  // namespace

ModbusRequest parse_request(const std::uint8_t* data, std::size_t size, std::size_t register_count) {
  ModbusRequest r;
  if (data == nullptr || size < kMbapHeaderSize) return r;  // kIncomplete
  const std::uint16_t protocol = be16(data + 2);
  const std::uint16_t length = be16(data + 4);  // unit id + PDU
  if (protocol != 0 || length < 2 || length > kMaxMbapLength) {
    r.status = FrameStatus::kMalformed;
    return r;
  }
  const std::size_t frame = 6u + length;
  if (size < frame) return r;
  r.status = FrameStatus::kRequest;
  r.frame_size = frame;
  r.transaction_id = be16(data);
  r.unit_id = data[6];
  const std::uint8_t* pdu = data + kMbapHeaderSize;
  const std::size_t pdu_size = length - 1u;
  r.function = pdu[0];
  auto in_range = [&](std::uint32_t address, std::uint32_t count) { return address + count <= register_count; };
  switch (r.function) {
    case 3:
    case 4:
      if (pdu_size != 5) return r.exception = kExIllegalDataValue, r;
      r.address = be16(pdu + 1);
      r.count = be16(pdu + 3);
      if (r.count < 1 || r.count > kMaxReadCount) return r.exception = kExIllegalDataValue, r;
      if (!in_range(r.address, r.count)) return r.exception = kExIllegalDataAddress, r;
      return r;
    case 6:
      if (pdu_size != 5) return r.exception = kExIllegalDataValue, r;
      r.address = be16(pdu + 1);
      r.count = 1;
      if (!in_range(r.address, 1)) return r.exception = kExIllegalDataAddress, r;
      r.values = {be16(pdu + 3)};
      return r;
    case 16: {
      if (pdu_size < 6) return r.exception = kExIllegalDataValue, r;
      r.address = be16(pdu + 1);
      r.count = be16(pdu + 3);
      const std::size_t bytes = pdu[5];
      if (r.count < 1 || r.count > kMaxWriteCount || bytes != 2u * r.count || pdu_size != 6u + bytes)
        return r.exception = kExIllegalDataValue, r;
      if (!in_range(r.address, r.count)) return r.exception = kExIllegalDataAddress, r;
      r.values.resize(r.count);
      for (std::size_t i = 0; i < r.count; ++i) r.values[i] = be16(pdu + 6 + 2 * i);
      return r;
    }
    default:
      r.exception = kExIllegalFunction;
      return r;
  }
}

}  // namespace vacgrasp::plc
