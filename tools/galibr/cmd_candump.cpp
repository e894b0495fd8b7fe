// `galibr candump FILE`: decodes a candump log (can-utils format) of Galibr CAN traffic for humans,
// using the message layout of config/galibr.dbc (drivers/can/can_layout.hpp mirrors it). Frames
// with other ids are listed as "unknown"; CRC and alive-counter continuity are checked.
#include "drivers/can/can_layout.hpp"
#include "drivers/can/candump_format.hpp"
#include "drivers/can/galibr_messages.hpp"
#include "tools/galibr/command.hpp"

#include <cstdio>
#include <fstream>
#include <iostream>
#include <map>
#include <memory>
#include <string>

namespace galibr::tools {
namespace {

int run_candump(const std::string& path, bool only_changes) {
  using namespace drivers::can;
  std::ifstream in(path);
  if (!in) throw std::runtime_error(path + ": cannot open for reading");
  std::map<std::uint32_t, int> last_alive;
  std::map<std::uint32_t, std::string> last_text;
  std::size_t lines = 0, bad_crc = 0, gaps = 0, unparsed = 0;
  std::string line;
  while (std::getline(in, line)) {
    ++lines;
    CandumpRecord rec;
    if (!parse_candump_line(line, &rec)) {
      ++unparsed;
      continue;
    }
    const MessageLayout* m = rec.frame.extended() ? nullptr : find_message(rec.frame.id());
    char stamp[32];
    std::snprintf(stamp, sizeof stamp, "%lld.%06lld", static_cast<long long>(rec.unix_time_us / 1000000),
                  static_cast<long long>(rec.unix_time_us % 1000000));
    if (!m) {
      std::cout << stamp << " " << rec.iface << " unknown id 0x" << std::hex << rec.frame.id() << std::dec << "\n";
      continue;
    }
    const CheckResult ok = check(rec.frame);
    if (ok != CheckResult::kOk) ++bad_crc;
    const int alive = alive_counter(rec.frame);
    if (last_alive.count(m->id) && ((last_alive[m->id] + 1) & 0x0F) != alive) ++gaps;
    last_alive[m->id] = alive;
    std::string text;
    for (const SignalLayout& s : m->signals) {
      if (std::string(s.name) == "Crc" || std::string(s.name) == "AliveCounter") continue;
      const std::int64_t raw = read_raw(rec.frame.data, s);
      char value[64];
      if (raw == sna_raw(s) && s.length > 1) std::snprintf(value, sizeof value, "SNA");
      else std::snprintf(value, sizeof value, "%g%s", raw_to_physical(s, raw), s.unit);
      text += std::string(" ") + s.name + "=" + value;
    }
    if (only_changes && last_text[m->id] == text) continue;
    last_text[m->id] = text;
    std::cout << stamp << " " << rec.iface << " " << m->name << " alive=" << alive
              << (ok == CheckResult::kOk ? "" : " CRC-ERROR") << text << "\n";
  }
  std::cout << "# " << lines << " lines, " << unparsed << " unparsed, " << bad_crc << " bad CRC/length, " << gaps
            << " alive-counter gaps\n";
  return bad_crc == 0 ? 0 : 1;
}

const bool registered = register_command(
    {"candump", "decode a candump log of Galibr CAN messages (layout of config/galibr.dbc)", [](CLI::App& app) {
       auto path = std::make_shared<std::string>();
       auto changes = std::make_shared<bool>(false);
       app.add_option("file", *path, "candump log (candump -l / galibrd --can log:FILE)")->required();
       app.add_flag("--changes", *changes, "print a message only when its signals change");
       return CommandRun([path, changes] { return run_candump(*path, *changes); });
     }});

}  // namespace
}  // namespace galibr::tools
