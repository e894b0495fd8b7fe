#pragma once
// Child processes for the tests that run our binaries (galibrd, galibr): fork/exec with stdout and
// stderr to a log file, bounded waits that kill on timeout, and the child's peak resident memory.
#include <sys/types.h>

#include <chrono>
#include <filesystem>
#include <string>
#include <vector>

namespace galibr::test {

struct Child {
  pid_t pid = -1;
  std::filesystem::path log;
};

struct ChildExit {
  int code = -1;              // exit code; -1 when killed by a signal or after the timeout
  bool timed_out = false;
  long peak_rss_kb = 0;       // ru_maxrss of the child (kB), from wait4
};

// Starts args[0] (an absolute path) with args; stdout and stderr go to `log`.
Child spawn(const std::vector<std::string>& args, const std::filesystem::path& log);
// Waits up to `timeout` for the child; SIGKILLs it when it does not exit in time.
ChildExit wait_child(const Child& c, std::chrono::milliseconds timeout);
// wait_child(...).code, for callers that only need the exit code.
int wait_for(const Child& c, std::chrono::milliseconds timeout);
// spawn + wait_for.
int run(const std::vector<std::string>& args, const std::filesystem::path& log, std::chrono::milliseconds timeout);
// A UDP port on 127.0.0.1 that was free a moment ago (bound, read, released).
int free_udp_port();
// Whole file as a string ("" when it cannot be read).
std::string slurp(const std::filesystem::path& p);

}  // namespace galibr::test
