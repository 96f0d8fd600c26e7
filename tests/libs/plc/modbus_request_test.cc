#include <gtest/gtest.h>

#include <vacgrasp/plc/modbus_request.hpp>

#include <random>
#include <vector>

namespace plc = vacgrasp::plc;
using Bytes = std::vector<std::uint8_t>;

namespace {

Bytes frame(std::uint16_t tid, const Bytes& pdu, std::uint8_t unit = 1, std::uint16_t protocol = 0) {
  const std::size_t len = pdu.size() + 1;
  Bytes f = {std::uint8_t(tid >> 8), std::uint8_t(tid), std::uint8_t(protocol >> 8), std::uint8_t(protocol),
             std::uint8_t(len >> 8), std::uint8_t(len), unit};
  f.insert(f.end(), pdu.begin(), pdu.end());
  return f;
}
Bytes read_pdu(std::uint8_t fn, std::uint16_t address, std::uint16_t count) {
  return {fn, std::uint8_t(address >> 8), std::uint8_t(address), std::uint8_t(count >> 8), std::uint8_t(count)};
}
Bytes write_pdu(std::uint16_t address, const std::vector<std::uint16_t>& values, int byte_count = -1) {
  const auto n = values.size();
  Bytes p = {16, std::uint8_t(address >> 8), std::uint8_t(address), std::uint8_t(n >> 8), std::uint8_t(n),
             std::uint8_t(byte_count < 0 ? 2 * n : byte_count)};
  for (auto v : values) p.insert(p.end(), {std::uint8_t(v >> 8), std::uint8_t(v)});
  return p;
}
plc::ModbusRequest parse(const Bytes& b) { return plc::parse_request(b.data(), b.size(), 500); }

}  // namespace

TEST(ModbusRequest, ReadHoldingRegistersIsParsed) {
  const auto r = parse(frame(0x1234, read_pdu(3, 200, 125), 9));
  ASSERT_EQ(r.status, plc::FrameStatus::kRequest);
  EXPECT_EQ(r.frame_size, 12u);
  EXPECT_EQ(r.transaction_id, 0x1234);
  EXPECT_EQ(r.unit_id, 9);
  EXPECT_EQ(r.function, 3);
  EXPECT_EQ(r.address, 200);
  EXPECT_EQ(r.count, 125);
  EXPECT_EQ(r.exception, 0);
}

TEST(ModbusRequest, EveryPrefixOfAFrameIsIncomplete) {
  const Bytes f = frame(1, write_pdu(0, {1, 2, 3}));
  for (std::size_t n = 0; n < f.size(); ++n)
    EXPECT_EQ(plc::parse_request(f.data(), n, 500).status, plc::FrameStatus::kIncomplete) << n;
  EXPECT_EQ(parse(f).status, plc::FrameStatus::kRequest);
}

TEST(ModbusRequest, OnlyTheFirstFrameOfPipelinedBytesIsTaken) {
  Bytes two = frame(1, read_pdu(3, 0, 1));
  const Bytes second = frame(2, read_pdu(4, 5, 2));
  two.insert(two.end(), second.begin(), second.end());
  const auto r = parse(two);
  EXPECT_EQ(r.frame_size, 12u);
  EXPECT_EQ(r.transaction_id, 1);
}

TEST(ModbusRequest, WritesCarryTheirValues) {
  const auto r = parse(frame(1, write_pdu(0, {0x0001, 0xBEEF})));
  ASSERT_EQ(r.exception, 0);
  EXPECT_EQ(r.values, (std::vector<std::uint16_t>{0x0001, 0xBEEF}));
  const auto s = parse(frame(1, {6, 0, 2, 0xAB, 0xCD}));
  ASSERT_EQ(s.exception, 0);
  EXPECT_EQ(s.address, 2);
  EXPECT_EQ(s.values, (std::vector<std::uint16_t>{0xABCD}));
}

TEST(ModbusRequest, ExceptionsFollowTheSpecificationsOrder) {
  EXPECT_EQ(parse(frame(1, {7})).exception, plc::kExIllegalFunction);
  EXPECT_EQ(parse(frame(1, read_pdu(1, 0, 1))).exception, plc::kExIllegalFunction);   // coils are not served
  EXPECT_EQ(parse(frame(1, read_pdu(0x83, 0, 1))).exception, plc::kExIllegalFunction);
  EXPECT_EQ(parse(frame(1, read_pdu(3, 0, 0))).exception, plc::kExIllegalDataValue);
  EXPECT_EQ(parse(frame(1, read_pdu(3, 0, 126))).exception, plc::kExIllegalDataValue);
  EXPECT_EQ(parse(frame(1, read_pdu(3, 600, 126))).exception, plc::kExIllegalDataValue);  // count before address
  EXPECT_EQ(parse(frame(1, read_pdu(3, 499, 1))).exception, 0);
  EXPECT_EQ(parse(frame(1, read_pdu(3, 499, 2))).exception, plc::kExIllegalDataAddress);
  EXPECT_EQ(parse(frame(1, read_pdu(4, 500, 1))).exception, plc::kExIllegalDataAddress);
  EXPECT_EQ(parse(frame(1, read_pdu(3, 65535, 125))).exception, plc::kExIllegalDataAddress);  // no 16-bit wrap
  EXPECT_EQ(parse(frame(1, {6, 0x01, 0xF4, 0, 0})).exception, plc::kExIllegalDataAddress);   // 500
  EXPECT_EQ(parse(frame(1, write_pdu(0, std::vector<std::uint16_t>(123, 0)))).exception, 0);
  EXPECT_EQ(parse(frame(1, write_pdu(0, std::vector<std::uint16_t>(124, 0)))).exception, plc::kExIllegalDataValue);
  EXPECT_EQ(parse(frame(1, write_pdu(0, {1, 2}, 3))).exception, plc::kExIllegalDataValue);  // byte count
  EXPECT_EQ(parse(frame(1, write_pdu(450, std::vector<std::uint16_t>(60, 0)))).exception, plc::kExIllegalDataAddress);
  EXPECT_EQ(parse(frame(1, {3, 0, 0, 0})).exception, plc::kExIllegalDataValue);             // short PDU
  EXPECT_EQ(parse(frame(1, {3, 0, 0, 0, 1, 0})).exception, plc::kExIllegalDataValue);       // long PDU
}

TEST(ModbusRequest, NonModbusStreamsAreMalformed) {
  EXPECT_EQ(parse(frame(1, read_pdu(3, 0, 1), 1, 7)).status, plc::FrameStatus::kMalformed);  // protocol id
  const Bytes http = {'G', 'E', 'T', ' ', '/', ' ', 'H', 'T', 'T', 'P'};
  EXPECT_EQ(parse(http).status, plc::FrameStatus::kMalformed);
  Bytes zero_length = {0, 1, 0, 0, 0, 1, 1};
  EXPECT_EQ(parse(zero_length).status, plc::FrameStatus::kMalformed);
  Bytes huge = {0, 1, 0, 0, 0x01, 0x01, 1};  // length 257
  EXPECT_EQ(parse(huge).status, plc::FrameStatus::kMalformed);
}

TEST(ModbusRequest, RandomBytesNeverReadPastTheBuffer) {
  // Each buffer is exactly sized (a heap overread shows under ASan/valgrind);
  // whatever the bytes, a parsed frame fits in them.
  std::mt19937 rng(11);
  for (int i = 0; i < 20000; ++i) {
    Bytes b(rng() % 300);
    for (auto& x : b) x = static_cast<std::uint8_t>(rng());
    if (b.size() >= 4 && (i & 1)) b[2] = b[3] = 0;  // half of them look like Modbus TCP
    const auto r = parse(b);
    if (r.status == plc::FrameStatus::kRequest) {
      EXPECT_LE(r.frame_size, b.size());
      EXPECT_GE(r.frame_size, 8u);
      if (r.exception == 0) {
        EXPECT_LE(r.address + r.count, 500);
      }
    }
  }
  EXPECT_EQ(plc::parse_request(nullptr, 0, 500).status, plc::FrameStatus::kIncomplete);
}
