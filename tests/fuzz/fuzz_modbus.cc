// The Modbus TCP request parser of the PLC bridge (libs/plc parse_request),
// which sees every byte a client sends before libmodbus does. Beyond "no
// crash, no read past the buffer" (ASan), the answer must be consistent: a
// whole frame never claims more bytes than were given, and a frame accepted
// as valid carries a count and values that the register map can serve.
#include <vacgrasp/plc/modbus_request.hpp>

#include <cstddef>
#include <cstdint>

namespace {

constexpr std::size_t kRegisters = 500;  // the bridge's map: addresses 0..499

void require(bool ok) {
  if (!ok) __builtin_trap();
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  namespace plc = vacgrasp::plc;
  const plc::ModbusRequest r = plc::parse_request(data, size, kRegisters);
  if (r.status != plc::FrameStatus::kRequest) return 0;
  require(r.frame_size >= plc::kMbapHeaderSize + 1 && r.frame_size <= size);
  if (r.exception != 0) return 0;
  switch (r.function) {
    case 3:
    case 4:
      require(r.count >= 1 && r.count <= plc::kMaxReadCount);
      require(static_cast<std::size_t>(r.address) + r.count <= kRegisters);
      break;
    case 6:
      require(r.values.size() == 1 && r.address < kRegisters);
      break;
    case 16:
      require(r.count >= 1 && r.count <= plc::kMaxWriteCount && r.values.size() == r.count);
      require(static_cast<std::size_t>(r.address) + r.count <= kRegisters);
      break;
    default:
      require(false);  // only 3, 4, 6 and 16 may be accepted without an exception
  }
  return 0;
}
