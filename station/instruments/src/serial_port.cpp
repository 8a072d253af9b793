// serial_port.cpp — termios setup, the device lock; line I/O in fd_line_io.cpp.
#include "ats/station/instruments/serial_port.hpp"

#include "ats/station/instruments/instrument_settings.hpp"
#include "fd_line_io.hpp"

#include <cerrno>
#include <cstring>
#include <stdexcept>

#include <fstream>
#include <sstream>

#include <fcntl.h>
#include <sys/file.h>
#include <sys/stat.h>
#include <sys/sysmacros.h>
#include <termios.h>
#include <unistd.h>

namespace ats::station {

using thermal::Error;
using thermal::OutcomeKind;
using thermal::Result;
using thermal::Status;
using thermal::fatal;

namespace {

constexpr detail::FdKind kSerial{.socket = false, .hung_up = "device hung up"};
static_assert(SerialPort::kMaxLineBytes == detail::kMaxLineBytes);

/// The termios constant of each rate of kSerialBaudRates (the table decides what is supported).
bool baud_to_speed(int baud, speed_t& speed) {
  if (!serial_baud_supported(baud)) return false;
  switch (baud) {
    case 1200: speed = B1200; return true;
    case 2400: speed = B2400; return true;
    case 4800: speed = B4800; return true;
    case 9600: speed = B9600; return true;
    case 19200: speed = B19200; return true;
    case 38400: speed = B38400; return true;
    case 57600: speed = B57600; return true;
    case 115200: speed = B115200; return true;
    case 230400: speed = B230400; return true;
    default: return false;
  }
}

/// "pid 1234 (ats run plan.toml)" of the process holding a flock on `fd`'s
/// file, from /proc/locks; "another process" when it cannot be told.
std::string lock_holder(int fd) {
  struct stat st {};
  if (::fstat(fd, &st) != 0) return "another process";
  std::ifstream locks("/proc/locks");
  std::string line;
  while (std::getline(locks, line)) {
    // "1: FLOCK  ADVISORY  WRITE 1234 00:19:5 0 EOF"; waiters carry "->" and are skipped.
    std::istringstream in(line);
    std::string id, type, mode, access, pid, where;
    if (!(in >> id >> type >> mode >> access >> pid >> where) || type != "FLOCK") continue;
    unsigned maj = 0, min = 0;
    unsigned long ino = 0;
    if (std::sscanf(where.c_str(), "%x:%x:%lu", &maj, &min, &ino) != 3) continue;
    if (maj != major(st.st_dev) || min != minor(st.st_dev) || ino != st.st_ino) continue;
    std::ifstream cmd("/proc/" + pid + "/cmdline");
    std::string args((std::istreambuf_iterator<char>(cmd)), std::istreambuf_iterator<char>());
    for (char& c : args)
      if (c == '\0') c = ' ';
    while (!args.empty() && args.back() == ' ') args.pop_back();
    return "pid " + pid + (args.empty() ? "" : " (" + args + ")");
  }
  return "another process";
}

}  // namespace

std::string describe(const SerialSettings& s) {
  const char parity = s.parity == Parity::none ? 'N' : (s.parity == Parity::even ? 'E' : 'O');
  return std::to_string(s.baud) + " " + std::to_string(s.data_bits) + parity + std::to_string(s.stop_bits);
}

SerialPort::~SerialPort() { close(); }

SerialPort::SerialPort(SerialPort&& other) noexcept
    : fd_(other.fd_), device_(std::move(other.device_)), settings_(other.settings_),
      buffer_(std::move(other.buffer_)) {
  other.fd_ = -1;
}

SerialPort& SerialPort::operator=(SerialPort&& other) noexcept {
  if (this != &other) {
    close();
    fd_ = other.fd_;
    device_ = std::move(other.device_);
    settings_ = other.settings_;
    buffer_ = std::move(other.buffer_);
    other.fd_ = -1;
  }
  return *this;
}

Error SerialPort::sys_error(OutcomeKind kind, const std::string& what, int err) const {
  return Error{kind, "serial " + device_ + ": " + what + ": " + std::strerror(err)};
}

Status SerialPort::open(const std::string& device, const SerialSettings& settings) {
  close();
  device_ = device;
  settings_ = settings;
  speed_t speed{};
  if (!baud_to_speed(settings.baud, speed)) {
    return fatal("serial " + device + ": unsupported baud rate " +
                     std::to_string(settings.baud) +
                     " (expected 1200, 2400, 4800, 9600, 19200, 38400, 57600, 115200 or 230400)");
  }
  if (settings.data_bits < 5 || settings.data_bits > 8) {
    return fatal("serial " + device + ": data bits " + std::to_string(settings.data_bits) +
                     " (expected 5 to 8)");
  }
  if (settings.stop_bits != 1 && settings.stop_bits != 2) {
    return fatal("serial " + device + ": stop bits " + std::to_string(settings.stop_bits) +
                     " (expected 1 or 2)");
  }
  const int fd = ::open(device.c_str(), O_RDWR | O_NOCTTY | O_NONBLOCK | O_CLOEXEC);
  if (fd < 0) return std::unexpected(sys_error(OutcomeKind::fatal, "cannot open", errno));
  fd_ = fd;
  // One instrument, one owner: an advisory lock that every ATS process takes.
  if (::flock(fd_, LOCK_EX | LOCK_NB) != 0) {
    const int err = errno;
    const std::string holder = err == EWOULDBLOCK ? lock_holder(fd_) : "";
    close();
    if (err == EWOULDBLOCK) return fatal("serial " + device + ": in use by " + holder + " (it holds the device lock)");
    return std::unexpected(sys_error(OutcomeKind::fatal, "cannot lock", err));
  }
  termios tio{};
  if (::tcgetattr(fd_, &tio) != 0) {
    const int err = errno;
    close();
    return std::unexpected(sys_error(OutcomeKind::fatal, "not a serial line (tcgetattr)", err));
  }
  ::cfmakeraw(&tio);
  tio.c_cflag |= CLOCAL | CREAD;
  tio.c_cflag &= ~static_cast<tcflag_t>(CSIZE | PARENB | PARODD | CSTOPB | CRTSCTS);
  static constexpr tcflag_t kSize[] = {CS5, CS6, CS7, CS8};
  tio.c_cflag |= kSize[settings.data_bits - 5];
  if (settings.parity != Parity::none) {
    tio.c_cflag |= PARENB;
    if (settings.parity == Parity::odd) tio.c_cflag |= PARODD;
    tio.c_iflag |= INPCK;
  }
  if (settings.stop_bits == 2) tio.c_cflag |= CSTOPB;
  tio.c_iflag &= ~static_cast<tcflag_t>(IXON | IXOFF | IXANY);
  tio.c_cc[VMIN] = 0;
  tio.c_cc[VTIME] = 0;
  if (::cfsetispeed(&tio, speed) != 0 || ::cfsetospeed(&tio, speed) != 0 || ::tcsetattr(fd_, TCSANOW, &tio) != 0) {
    const int err = errno;
    close();
    return std::unexpected(sys_error(OutcomeKind::fatal, "cannot apply " + describe(settings), err));
  }
  ::tcflush(fd_, TCIOFLUSH);
  return {};
}

void SerialPort::close() {
  if (fd_ >= 0) ::close(fd_);
  fd_ = -1;
  buffer_.clear();
}

Status SerialPort::write_line(std::string_view line, int timeout_ms) {
  if (line.find('\n') != std::string_view::npos) {
    throw std::invalid_argument("SerialPort::write_line: line contains '\\n'");
  }
  if (fd_ < 0) return fatal("serial " + device_ + ": write on a closed port");
  std::string out(line);
  out += '\n';
  if (auto s = detail::write_all(fd_, kSerial, out, timeout_ms, "serial " + device_, line); !s) return s;
  ::tcdrain(fd_);
  return {};
}

Result<std::string> SerialPort::read_line(int timeout_ms) {
  if (fd_ < 0) return fatal("serial " + device_ + ": read on a closed port");
  return detail::read_line(fd_, kSerial, buffer_, timeout_ms, "serial " + device_);
}

void SerialPort::discard_input() {
  buffer_.clear();
  if (fd_ < 0) return;
  ::tcflush(fd_, TCIFLUSH);
  detail::drain_input(fd_, buffer_);
}

}  // namespace ats::station
