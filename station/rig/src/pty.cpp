// pty.cpp — openpty() pair in raw mode, with an optional symlink to the slave.
#include "ats/station/rig/pty.hpp"

#include <cerrno>
#include <cstring>
#include <filesystem>
#include <system_error>

#include <fcntl.h>
#include <pty.h>
#include <sys/stat.h>
#include <termios.h>
#include <unistd.h>

namespace ats::station {

using thermal::Status;
using thermal::fatal;

namespace {
void make_raw(int fd) {
  termios tio{};
  if (::tcgetattr(fd, &tio) == 0) {
    ::cfmakeraw(&tio);
    ::tcsetattr(fd, TCSANOW, &tio);
  }
}
}  // namespace

PtyPair::~PtyPair() { close(); }

PtyPair::PtyPair(PtyPair&& o) noexcept
    : master_fd_(o.master_fd_), slave_fd_(o.slave_fd_), slave_path_(std::move(o.slave_path_)),
      link_path_(std::move(o.link_path_)) {
  o.master_fd_ = o.slave_fd_ = -1;
  o.slave_path_.clear();
  o.link_path_.clear();
}

PtyPair& PtyPair::operator=(PtyPair&& o) noexcept {
  if (this != &o) {
    close();
    master_fd_ = o.master_fd_;
    slave_fd_ = o.slave_fd_;
    slave_path_ = std::move(o.slave_path_);
    link_path_ = std::move(o.link_path_);
    o.master_fd_ = o.slave_fd_ = -1;
    o.slave_path_.clear();
    o.link_path_.clear();
  }
  return *this;
}

Status PtyPair::open(const std::string& link_path) {
  close();
  int master = -1;
  int slave = -1;
  char name[256] = {};
  if (::openpty(&master, &slave, name, nullptr, nullptr) != 0) {
    return fatal(std::string("pty: openpty failed: ") + std::strerror(errno));
  }
  make_raw(master);
  make_raw(slave);
  ::fcntl(master, F_SETFD, FD_CLOEXEC);
  ::fcntl(slave, F_SETFD, FD_CLOEXEC);
  ::fcntl(master, F_SETFL, ::fcntl(master, F_GETFL) | O_NONBLOCK);
  master_fd_ = master;
  slave_fd_ = slave;
  slave_path_ = name;
  if (link_path.empty()) return {};

  namespace fs = std::filesystem;
  std::error_code ec;
  const fs::path link(link_path);
  if (link.has_parent_path()) fs::create_directories(link.parent_path(), ec);
  if (ec) {
    close();
    return fatal("pty: cannot create directory " + link.parent_path().string() + ": " + ec.message());
  }
  struct stat st {};
  if (::lstat(link_path.c_str(), &st) == 0) {
    if (!S_ISLNK(st.st_mode)) {
      close();
      return fatal("pty: " + link_path + " exists and is not a symlink; refusing to replace it");
    }
    ::unlink(link_path.c_str());
  }
  if (::symlink(slave_path_.c_str(), link_path.c_str()) != 0) {
    const int err = errno;
    close();
    return fatal("pty: cannot make symlink " + link_path + " -> " + name + ": " + std::strerror(err));
  }
  link_path_ = link_path;
  return {};
}

void PtyPair::close() {
  if (!link_path_.empty()) {
    // Remove the link only if it still points at our slave (someone may have replaced it).
    char target[256] = {};
    const ssize_t n = ::readlink(link_path_.c_str(), target, sizeof target - 1);
    if (n > 0 && slave_path_ == std::string(target, static_cast<std::size_t>(n))) ::unlink(link_path_.c_str());
    link_path_.clear();
  }
  if (master_fd_ >= 0) ::close(master_fd_);
  if (slave_fd_ >= 0) ::close(slave_fd_);
  master_fd_ = slave_fd_ = -1;
  slave_path_.clear();
}

}  // namespace ats::station
