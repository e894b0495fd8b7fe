// config/galibr.dbc and the table in drivers/can/can_layout.cpp must describe the same messages:
// parse the DBC's BO_/SG_ lines (and GenMsgCycleTime) and compare field by field, both ways.
#include "drivers/can/can_layout.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <fstream>
#include <map>
#include <regex>
#include <string>

namespace galibr::drivers::can {
namespace {

struct DbcSignal {
  int start = 0, length = 0;
  bool intel = false, is_signed = false;
  double factor = 0, offset = 0, min = 0, max = 0;
  std::string unit;
};
struct DbcMessage {
  std::uint32_t id = 0;
  int dlc = 0;
  std::string transmitter;
  int cycle_ms = 0;
  std::map<std::string, DbcSignal> signals;
};

std::map<std::string, DbcMessage> parse_dbc(const std::string& path) {
  std::ifstream in(path);
  EXPECT_TRUE(in.good()) << "cannot open " << path;
  const std::regex bo(R"(^BO_\s+(\d+)\s+(\w+)\s*:\s*(\d+)\s+(\w+)\s*$)");
  const std::regex sg(
      R"(^\s+SG_\s+(\w+)\s*:\s*(\d+)\|(\d+)@([01])([+-])\s+\(([-+.eE\d]+),([-+.eE\d]+)\)\s+\[([-+.eE\d]+)\|([-+.eE\d]+)\]\s+\"([^\"]*)\"\s+.*$)");
  const std::regex cycle(R"(^BA_\s+\"GenMsgCycleTime\"\s+BO_\s+(\d+)\s+(\d+)\s*;)");
  std::map<std::string, DbcMessage> out;
  std::map<std::uint32_t, std::string> by_id;
  std::string current;
  std::string line;
  while (std::getline(in, line)) {
    std::smatch m;
    if (std::regex_match(line, m, bo)) {
      current = m[2];
      DbcMessage msg;
      msg.id = static_cast<std::uint32_t>(std::stoul(m[1]));
      msg.dlc = std::stoi(m[3]);
      msg.transmitter = m[4];
      out[current] = msg;
      by_id[msg.id] = current;
    } else if (std::regex_match(line, m, sg)) {
      EXPECT_FALSE(current.empty()) << "SG_ before BO_: " << line;
      DbcSignal s;
      s.start = std::stoi(m[2]);
      s.length = std::stoi(m[3]);
      s.intel = m[4] == "1";
      s.is_signed = m[5] == "-";
      s.factor = std::stod(m[6]);
      s.offset = std::stod(m[7]);
      s.min = std::stod(m[8]);
      s.max = std::stod(m[9]);
      s.unit = m[10];
      out[current].signals[m[1]] = s;
    } else if (std::regex_search(line, m, cycle)) {
      const auto id = static_cast<std::uint32_t>(std::stoul(m[1]));
      if (by_id.count(id)) out[by_id[id]].cycle_ms = std::stoi(m[2]);
    } else if (line.rfind(" SG_", 0) == 0) {
      ADD_FAILURE() << "unparsed signal line: " << line;
    } else if (line.rfind("BO_ ", 0) == 0) {
      ADD_FAILURE() << "unparsed message line: " << line;
    }
  }
  return out;
}

TEST(CanDbc, FileAndCodeTableAgree) {
  const auto dbc = parse_dbc(std::string(GALIBR_SOURCE_DIR) + "/config/galibr.dbc");
  ASSERT_EQ(dbc.size(), message_table().size());
  for (const MessageLayout& m : message_table()) {
    SCOPED_TRACE(m.name);
    ASSERT_EQ(dbc.count(m.name), 1u) << "message missing from the DBC";
    const DbcMessage& d = dbc.at(m.name);
    EXPECT_EQ(d.id, m.id);
    EXPECT_EQ(d.dlc, m.dlc);
    EXPECT_EQ(d.transmitter, m.transmitter);
    EXPECT_EQ(d.cycle_ms, static_cast<int>(m.cycle_ms));
    ASSERT_EQ(d.signals.size(), m.signals.size());
    int bits_used[64] = {};
    for (const SignalLayout& s : m.signals) {
      SCOPED_TRACE(s.name);
      ASSERT_EQ(d.signals.count(s.name), 1u) << "signal missing from the DBC";
      const DbcSignal& ds = d.signals.at(s.name);
      EXPECT_EQ(ds.start, s.start_bit);
      EXPECT_EQ(ds.length, s.length);
      EXPECT_TRUE(ds.intel);
      EXPECT_EQ(ds.is_signed, s.is_signed);
      EXPECT_DOUBLE_EQ(ds.factor, s.factor);
      EXPECT_DOUBLE_EQ(ds.offset, s.offset);
      EXPECT_DOUBLE_EQ(ds.min, s.min);
      EXPECT_DOUBLE_EQ(ds.max, s.max);
      EXPECT_EQ(ds.unit, s.unit);
      for (int b = s.start_bit; b < s.start_bit + s.length; ++b) {
        ASSERT_LT(b, 8 * m.dlc) << "signal runs past the DLC";
        ++bits_used[b];
      }
      // The physical range must be representable in the raw bits.
      const double raw_lo = s.is_signed ? -std::ldexp(1.0, s.length - 1) : 0;
      const double raw_hi = s.is_signed ? std::ldexp(1.0, s.length - 1) - 1 : std::ldexp(1.0, s.length) - 1;
      EXPECT_GE((s.min - s.offset) / s.factor, raw_lo - 1e-6);
      EXPECT_LE((s.max - s.offset) / s.factor, raw_hi + 1e-6);
    }
    for (int b = 0; b < 64; ++b) EXPECT_LE(bits_used[b], 1) << "overlapping signals at bit " << b;
    // Protection layout shared by every message.
    ASSERT_NE(find_signal(m, "Crc"), nullptr);
    EXPECT_EQ(find_signal(m, "Crc")->start_bit, 0);
    ASSERT_NE(find_signal(m, "AliveCounter"), nullptr);
    EXPECT_EQ(find_signal(m, "AliveCounter")->start_bit, 8);
    EXPECT_EQ(find_signal(m, "AliveCounter")->length, 4);
  }
}

}  // namespace
}  // namespace galibr::drivers::can
