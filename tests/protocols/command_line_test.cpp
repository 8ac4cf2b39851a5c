#include "protocols/command_line.h"

#include <gtest/gtest.h>

#include <vector>

#include "protocols/crc16.h"

using namespace protocols;

TEST(CommandLine, EncodesTheSpecExampleWithTheCrcOfEverythingBeforeTheStar) {
  const std::vector<std::int32_t> args{0, 16000, 8000, 20000};
  const std::string line = encode_line(7, "MOVE", args);
  const std::string body = "7 MOVE 0 16000 8000 20000 ";
  const auto crc = crc16_ccitt({reinterpret_cast<const std::uint8_t*>(body.data()), body.size()});
  char hex[8];
  std::snprintf(hex, sizeof hex, "%04X", crc);
  EXPECT_EQ(line, body + "*" + hex + "\n");
}

TEST(CommandLine, RoundTripsEveryVerbWithArgumentsAtTheInt32Limits) {
  for (const char* verb :
       {"HELLO", "CLOCK", "STATUS", "CONFIG", "ENABLE", "DEADMAN", "HOME", "MOVE", "SINE", "PLAY",
        "STOP", "UNLOCK", "IMUCFG", "MAGCFG", "STREAM"}) {
    for (int seq : {0, 1, 99, 255}) {
      const std::vector<std::int32_t> args{INT32_MIN, -1, 0, 1, INT32_MAX};
      const ParsedLine p = parse_line(encode_line(static_cast<std::uint8_t>(seq), verb, args));
      ASSERT_EQ(p.status, LineStatus::kOk) << verb;
      EXPECT_EQ(*p.seq, seq);
      EXPECT_EQ(p.verb, verb);
      EXPECT_EQ(p.args, args);
    }
  }
}

TEST(CommandLine, AcceptsCrLfAndRejectsMalformedLines) {
  std::string line = encode_line(3, "CLOCK");
  line.insert(line.size() - 1, "\r");
  EXPECT_EQ(parse_line(line).status, LineStatus::kOk);
  EXPECT_EQ(parse_line("3 CLOCK\n").status, LineStatus::kSyntax);  // no CRC field
  const std::string body = "3 clock ";
  EXPECT_EQ(parse_line(body + "*" + line_crc_hex(body)).status,
            LineStatus::kSyntax);  // lower-case verb
  const std::string big = "3 MOVE 99999999999 ";
  EXPECT_EQ(parse_line(big + "*" + line_crc_hex(big)).status, LineStatus::kSyntax);  // 11 digits
  const std::string many = "3 X 1 2 3 4 5 6 7 8 9 ";
  EXPECT_EQ(parse_line(many + "*" + line_crc_hex(many)).status,
            LineStatus::kSyntax);  // 9 arguments
  EXPECT_EQ(parse_line(std::string(RIG_MAX_LINE + 1, '1')).status, LineStatus::kOverflow);
  EXPECT_THROW(encode_line(0, "move"), std::invalid_argument);
  EXPECT_THROW(encode_line(0, "X", std::vector<std::int32_t>(9, 1)), std::invalid_argument);
}

TEST(CommandLine, EverySingleBitErrorInALineIsRejected) {
  const std::vector<std::int32_t> args{1, -250000, 8000, 20000};
  const std::string good = encode_line(42, "MOVE", args);
  for (std::size_t i = 0; i + 1 < good.size(); ++i) {  // the LF ends the line on the device
    for (int b = 0; b < 8; ++b) {
      std::string bad = good;
      bad[i] = static_cast<char>(bad[i] ^ (1 << b));
      if (bad[i] == '\n')
        continue;  // the line would end there: a shorter line, still rejected below
      EXPECT_NE(parse_line(bad).status, LineStatus::kOk) << "byte " << i << " bit " << b;
    }
  }
}

TEST(DeviceSequencer, ExecutesInOrderRepeatsTheLastAckAndRejectsOtherSeqs) {
  DeviceSequencer d;
  auto line = [](int seq, const char* verb) {
    return parse_line(encode_line(static_cast<std::uint8_t>(seq), verb));
  };
  // GIVEN HELLO with seq 200: the device expects 201
  EXPECT_EQ(d.on_line(line(200, "HELLO")).disposition, LineDisposition::kExecute);
  EXPECT_EQ(d.expected(), 201);
  // WHEN 201 comes it runs; a repeat of 201 only repeats its ACK
  EXPECT_EQ(d.on_line(line(201, "STATUS")).disposition, LineDisposition::kExecute);
  d.remember_ack(RIG_CODE_BUSY, 7);
  const auto rep = d.on_line(line(201, "STATUS"));
  EXPECT_EQ(rep.disposition, LineDisposition::kRepeatAck);
  EXPECT_EQ(rep.code, RIG_CODE_BUSY);
  // THEN a jump ahead gets SEQUENCE with the expected seq, and a CRC error gets CRC
  const auto jump = d.on_line(line(205, "STATUS"));
  EXPECT_EQ(jump.disposition, LineDisposition::kReject);
  EXPECT_EQ(jump.code, RIG_CODE_SEQUENCE);
  EXPECT_EQ(jump.next_expected_seq, 202);
  std::string bad = encode_line(202, "CLOCK");
  bad[2] = 'X';
  const auto crc = d.on_line(parse_line(bad));
  EXPECT_EQ(crc.code, RIG_CODE_CRC);
  EXPECT_EQ(crc.next_expected_seq, 202);
  // and the seq wraps from 255 to 0
  d.on_line(line(254, "HELLO"));
  EXPECT_EQ(d.on_line(line(255, "CLOCK")).disposition, LineDisposition::kExecute);
  EXPECT_EQ(d.on_line(line(0, "CLOCK")).disposition, LineDisposition::kExecute);
}

TEST(CommandLine, PdataCarriesSixteenInt16SamplesLowByteFirstWithinTheLineLimit) {
  std::vector<std::int16_t> s(16);
  for (int i = 0; i < 16; ++i)
    s[static_cast<std::size_t>(i)] = static_cast<std::int16_t>(i * 4099 - 32768);
  const std::string line = encode_pdata_line(255, 65535, s);
  EXPECT_LE(line.size(), static_cast<std::size_t>(RIG_MAX_LINE));
  const ParsedLine p = parse_line(line);
  ASSERT_EQ(p.status, LineStatus::kOk);
  EXPECT_EQ(p.verb, "PDATA");
  EXPECT_EQ(p.args, std::vector<std::int32_t>{65535});
  EXPECT_EQ(p.pdata, s);
  EXPECT_EQ(encode_pdata_hex(std::vector<std::int16_t>{0x1234}), "3412");
  EXPECT_FALSE(decode_pdata_hex("123").has_value());
}
