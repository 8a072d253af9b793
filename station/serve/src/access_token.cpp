#include "ats/station/serve/access_token.hpp"

#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

#include <array>
#include <cerrno>
#include <cstdio>
#include <cstring>

namespace ats::station::serve {

namespace fs = std::filesystem;
using thermal::fatal;

namespace {

constexpr std::size_t kTokenHexDigits = 32;  // 128 bits

std::string os_error(const fs::path& p, std::string_view what) {
  return p.string() + ": " + std::string(what) + ": " + std::strerror(errno);
}

bool is_token_text(std::string_view t) {
  if (t.size() != kTokenHexDigits) return false;
  for (char c : t)
    if (!((c >= '0' && c <= '9') || (c >= 'a' && c <= 'f'))) return false;
  return true;
}

thermal::Result<std::string> random_token() {
  std::array<unsigned char, kTokenHexDigits / 2> bytes{};
  const int fd = ::open("/dev/urandom", O_RDONLY | O_CLOEXEC);
  if (fd < 0) return fatal(os_error("/dev/urandom", "cannot open"));
  const ssize_t n = ::read(fd, bytes.data(), bytes.size());
  ::close(fd);
  if (n != static_cast<ssize_t>(bytes.size())) return fatal("/dev/urandom: short read");
  static constexpr char kHex[] = "0123456789abcdef";
  std::string out;
  for (unsigned char b : bytes) {
    out += kHex[b >> 4];
    out += kHex[b & 15];
  }
  return out;
}

thermal::Result<std::string> read_token(const fs::path& file) {
  struct stat st{};
  if (::stat(file.c_str(), &st) != 0) return fatal(os_error(file, "cannot stat"));
  if (!S_ISREG(st.st_mode)) return fatal(file.string() + ": not a regular file");
  if ((st.st_mode & 077) != 0) {
    char mode[8];
    std::snprintf(mode, sizeof mode, "%03o", static_cast<unsigned>(st.st_mode & 0777));
    return fatal(file.string() + ": mode " + mode + " lets others read or change the token; run: chmod 600 " +
                 file.string());
  }
  const int fd = ::open(file.c_str(), O_RDONLY | O_CLOEXEC);
  if (fd < 0) return fatal(os_error(file, "cannot open"));
  std::array<char, 128> buf{};
  const ssize_t n = ::read(fd, buf.data(), buf.size());
  ::close(fd);
  if (n < 0) return fatal(os_error(file, "cannot read"));
  std::string_view text(buf.data(), static_cast<std::size_t>(n));
  if (text.ends_with('\n')) text.remove_suffix(1);
  if (!is_token_text(text))
    return fatal(file.string() + ": expected 32 lowercase hex digits (delete the file to make a new token)");
  return std::string(text);
}

}  // namespace

fs::path state_dir_for(const fs::path& db_path) {
  const fs::path abs = fs::absolute(db_path);
  return abs.parent_path() / (abs.stem().string() + "-serve");
}

thermal::Status ensure_private_dir(const fs::path& dir) {
  std::error_code ec;
  if (!dir.parent_path().empty()) fs::create_directories(dir.parent_path(), ec);
  if (ec) return fatal(dir.parent_path().string() + ": cannot create folder: " + ec.message());
  if (::mkdir(dir.c_str(), 0700) != 0 && errno != EEXIST) return fatal(os_error(dir, "cannot create folder"));
  if (!fs::is_directory(dir, ec)) return fatal(dir.string() + ": exists and is not a folder");
  return {};
}

thermal::Result<std::string> load_or_create_token(const fs::path& file) {
  std::error_code ec;
  if (fs::exists(file, ec)) return read_token(file);
  auto token = random_token();
  if (!token) return std::unexpected(token.error());
  const fs::path tmp = file.string() + ".tmp-" + std::to_string(::getpid());
  const int fd = ::open(tmp.c_str(), O_WRONLY | O_CREAT | O_TRUNC | O_CLOEXEC, 0600);
  if (fd < 0) return fatal(os_error(tmp, "cannot create"));
  const std::string line = token.value() + "\n";
  const bool ok = ::write(fd, line.data(), line.size()) == static_cast<ssize_t>(line.size()) && ::fsync(fd) == 0;
  ::close(fd);
  if (!ok || ::rename(tmp.c_str(), file.c_str()) != 0) {
    const std::string why = os_error(file, "cannot write");
    ::unlink(tmp.c_str());
    return fatal(why);
  }
  return token;
}

bool token_matches(std::string_view token, std::string_view given) {
  if (token.empty() || given.size() != token.size()) return false;
  unsigned char diff = 0;
  for (std::size_t i = 0; i < token.size(); ++i)
    diff |= static_cast<unsigned char>(token[i] ^ given[i]);
  return diff == 0;
}

}  // namespace ats::station::serve
