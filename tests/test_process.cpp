#include "tests/test_process.hpp"

#include "drivers/net/udp_socket.hpp"

#include <fcntl.h>
#include <signal.h>
#include <sys/resource.h>
#include <sys/wait.h>
#include <unistd.h>

#include <fstream>
#include <sstream>
#include <thread>

namespace galibr::test {

Child spawn(const std::vector<std::string>& args, const std::filesystem::path& log) {
  Child c;
  c.log = log;
  c.pid = ::fork();
  if (c.pid == 0) {
    const int fd = ::open(log.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
    if (fd >= 0) {
      ::dup2(fd, 1);
      ::dup2(fd, 2);
    }
    std::vector<char*> argv;
    for (const auto& a : args) argv.push_back(const_cast<char*>(a.c_str()));
    argv.push_back(nullptr);
    ::execv(argv[0], argv.data());
    ::_exit(127);
  }
  return c;
}

ChildExit wait_child(const Child& c, std::chrono::milliseconds timeout) {
  ChildExit e;
  if (c.pid <= 0) return e;
  const auto deadline = std::chrono::steady_clock::now() + timeout;
  int status = 0;
  rusage usage{};
  for (;;) {
    const pid_t r = ::wait4(c.pid, &status, WNOHANG, &usage);
    if (r == c.pid) break;
    if (std::chrono::steady_clock::now() >= deadline) {
      ::kill(c.pid, SIGKILL);
      ::wait4(c.pid, &status, 0, &usage);
      e.timed_out = true;
      break;
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
  }
  e.peak_rss_kb = usage.ru_maxrss;
  e.code = (!e.timed_out && WIFEXITED(status)) ? WEXITSTATUS(status) : -1;
  return e;
}

int wait_for(const Child& c, std::chrono::milliseconds timeout) { return wait_child(c, timeout).code; }

int run(const std::vector<std::string>& args, const std::filesystem::path& log, std::chrono::milliseconds timeout) {
  return wait_for(spawn(args, log), timeout);
}

int free_udp_port() {
  auto s = drivers::net::UdpSocket::bind({0x7F000001, 0});
  return static_cast<int>(s.local_endpoint().port);
}

std::string slurp(const std::filesystem::path& p) {
  std::ifstream in(p);
  std::ostringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

}  // namespace galibr::test
