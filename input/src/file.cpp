// file.cpp — reading an input file under a size limit (contract in file.hpp).
#include "ats/input/file.hpp"

#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <cstring>

namespace ats::input {
namespace {

std::unexpected<InputError> fail(InputErrorCode code, std::string message) {
  return std::unexpected(InputError{code, std::move(message), 0, 0});
}

const char* kind_of(mode_t mode) {
  if (S_ISDIR(mode)) return "a directory";
  if (S_ISCHR(mode)) return "a character device";
  if (S_ISBLK(mode)) return "a block device";
  if (S_ISFIFO(mode)) return "a FIFO (named pipe)";
  if (S_ISSOCK(mode)) return "a socket";
  return "not a plain file";
}

/// Closes the descriptor on every return path.
struct Fd {
  int fd = -1;
  ~Fd() {
    if (fd >= 0) ::close(fd);
  }
};

}  // namespace

std::string format_bytes(std::size_t bytes) {
  constexpr std::size_t kMiB = std::size_t{1} << 20;
  constexpr std::size_t kKiB = std::size_t{1} << 10;
  if (bytes >= kMiB && bytes % kMiB == 0) return std::to_string(bytes / kMiB) + " MiB";
  if (bytes >= kKiB && bytes % kKiB == 0) return std::to_string(bytes / kKiB) + " KiB";
  return std::to_string(bytes) + (bytes == 1 ? " byte" : " bytes");
}

std::string format_input_error(const std::filesystem::path& path, const InputError& e) {
  std::string out = path.string();
  if (e.line > 0) {  // appended piece by piece: g++ 12 warns (-Wrestrict, falsely) on ":" + to_string()
    out += ':';
    out += std::to_string(e.line);
    out += ':';
    out += std::to_string(e.column);
  }
  out += ": ";
  out += e.message;
  return out;
}

std::expected<std::string, InputError> read_regular_file(const std::filesystem::path& path, std::size_t max_bytes) {
  // O_NONBLOCK: opening a FIFO with no writer must not hang; it is refused below.
  Fd f{::open(path.c_str(), O_RDONLY | O_CLOEXEC | O_NOCTTY | O_NONBLOCK)};
  if (f.fd < 0) {
    const int e = errno;
    if (e == ENOENT || e == ENOTDIR) return fail(InputErrorCode::not_found, "no such file");
    return fail(InputErrorCode::unreadable, std::string("cannot open: ") + std::strerror(e));
  }
  struct stat st {};
  if (::fstat(f.fd, &st) != 0) return fail(InputErrorCode::unreadable, std::string("cannot stat: ") + std::strerror(errno));
  if (!S_ISREG(st.st_mode)) {
    return fail(InputErrorCode::not_regular, std::string("is ") + kind_of(st.st_mode) + ", not a regular file");
  }
  const auto size = static_cast<std::size_t>(st.st_size);
  auto too_large = [&](const std::string& what) {
    return fail(InputErrorCode::too_large, what + ", more than the limit of " + format_bytes(max_bytes));
  };
  if (size > max_bytes) return too_large(std::to_string(size) + " bytes");
  std::string bytes;
  bytes.resize(size + 1 <= max_bytes ? size + 1 : max_bytes + 1);
  std::size_t got = 0;
  while (true) {
    if (got == bytes.size()) {
      if (got > max_bytes) return too_large("more than " + std::to_string(max_bytes) + " bytes (the file grew)");
      bytes.resize(std::min(max_bytes + 1, std::max<std::size_t>(2 * bytes.size(), 4096)));
    }
    const ssize_t n = ::read(f.fd, bytes.data() + got, bytes.size() - got);
    if (n < 0) {
      if (errno == EINTR) continue;
      return fail(InputErrorCode::unreadable, std::string("cannot read: ") + std::strerror(errno));
    }
    if (n == 0) break;
    got += static_cast<std::size_t>(n);
  }
  if (got > max_bytes) return too_large("more than " + std::to_string(max_bytes) + " bytes (the file grew)");
  bytes.resize(got);
  return bytes;
}

std::optional<InputError> check_text(std::string_view text) {
  const auto issue = first_text_issue(text);
  if (!issue) return std::nullopt;
  return InputError{InputErrorCode::bad_text, issue->message + "; expected UTF-8 text without control characters",
                    issue->line, issue->column};
}

std::expected<std::string, InputError> read_text_file(const std::filesystem::path& path, std::size_t max_bytes) {
  auto bytes = read_regular_file(path, max_bytes);
  if (!bytes) return bytes;
  if (auto bad = check_text(*bytes)) return std::unexpected(std::move(*bad));
  return bytes;
}

}  // namespace ats::input
