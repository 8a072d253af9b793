// modbus_pty_pair.cpp — socat pty pair for Modbus RTU on one machine.
#include "ats/thermal/modbus_pty_pair.hpp"

#include <fcntl.h>
#include <signal.h>
#include <sys/stat.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cerrno>
#include <chrono>
#include <cstring>
#include <thread>

namespace ats::thermal {

namespace {
constexpr int kPollLinks_ms = 5;  // how often to look for socat's links while it starts

bool exists(const std::string& p) {
  struct stat st {};
  return ::stat(p.c_str(), &st) == 0;
}
}  // namespace

PtyPair::~PtyPair() { close(); }

Status PtyPair::open(const std::string& dir, int timeout_ms) {
  close();
  a_path_ = dir + "/a";
  b_path_ = dir + "/b";
  ::unlink(a_path_.c_str());
  ::unlink(b_path_.c_str());
  const std::string a_arg = "pty,raw,echo=0,link=" + a_path_;
  const std::string b_arg = "pty,raw,echo=0,link=" + b_path_;
  const pid_t pid = ::fork();
  if (pid < 0) return fatal(std::string("pty pair: fork: ") + std::strerror(errno));
  if (pid == 0) {
    const int devnull = ::open("/dev/null", O_WRONLY);
    if (devnull >= 0) ::dup2(devnull, STDERR_FILENO);  // socat's notices are not ours to print
    ::execlp("socat", "socat", a_arg.c_str(), b_arg.c_str(), static_cast<char*>(nullptr));
    ::_exit(127);
  }
  pid_ = pid;
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::milliseconds(timeout_ms);
  while (std::chrono::steady_clock::now() < deadline) {
    if (exists(a_path_) && exists(b_path_)) return {};
    int status = 0;
    if (::waitpid(pid_, &status, WNOHANG) == pid_) {
      pid_ = -1;
      return fatal("pty pair: socat exited (status " + std::to_string(status) +
                       "); is socat installed? (scripts/setup)");
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(kPollLinks_ms));
  }
  close();
  return fatal("pty pair: links " + a_path_ + ", " + b_path_ + " did not appear within " +
                   std::to_string(timeout_ms) + " ms");
}

void PtyPair::close() {
  if (pid_ > 0) {
    ::kill(pid_, SIGTERM);
    int status = 0;
    ::waitpid(pid_, &status, 0);
    pid_ = -1;
  }
  if (!a_path_.empty()) ::unlink(a_path_.c_str());
  if (!b_path_.empty()) ::unlink(b_path_.c_str());
}

}  // namespace ats::thermal
