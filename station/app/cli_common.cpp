// cli_common.cpp — store opening, exit codes, dates, output folders, row ids (see cli_common.hpp).
#include "cli_common.hpp"

#include "command_registry.hpp"

#include <pwd.h>
#include <unistd.h>

#include <charconv>
#include <cstdio>
#include <iostream>
#include <system_error>

namespace ats::app {

std::filesystem::path database_path(const std::string& db_option) {
  return db_option.empty() ? db::default_database_path() : std::filesystem::path(db_option);
}

int fail(std::string_view command, int code, std::string_view message) {
  std::cerr << "ats " << command << ": " << message << "\n";
  return code;
}

std::expected<db::Database, int> open_existing_store(std::string_view command, const std::filesystem::path& path,
                                                     bool read_only) {
  std::error_code ec;
  if (!std::filesystem::exists(path, ec))
    return std::unexpected(fail(command, kExitBadInput,
                                path.string() + ": no such database file (give --db FILE or set ATS_DB)"));
  db::OpenOptions o;
  o.read_only = read_only;
  auto opened = db::Database::open(path, o);
  if (!opened) return std::unexpected(fail(command, kExitRuntime, opened.error().message));
  return std::move(opened.value());
}

int exit_code_for(const db::Error& e) {
  return e.code == db::ErrorCode::not_found || e.code == db::ErrorCode::invalid_argument ? kExitBadInput : kExitRuntime;
}

namespace {

/// Reads `digits` decimal digits at s[pos]; nullopt otherwise.
std::optional<int> digits_at(std::string_view s, std::size_t pos, std::size_t digits) {
  if (pos + digits > s.size()) return std::nullopt;
  int v = 0;
  const auto [end, ec] = std::from_chars(s.data() + pos, s.data() + pos + digits, v);
  if (ec != std::errc() || end != s.data() + pos + digits) return std::nullopt;
  return v;
}

bool leap(int y) { return (y % 4 == 0 && y % 100 != 0) || y % 400 == 0; }

}  // namespace

std::optional<std::string> check_utc_date(std::string_view t) {
  const std::string expected = "'" + std::string(t) +
                               "': expected a UTC date YYYY-MM-DD, optionally with a time THH:MM[:SS[.fff]][Z] "
                               "(e.g. 2026-11-01 or 2026-11-01T08:30Z)";
  const auto y = digits_at(t, 0, 4), mo = digits_at(t, 5, 2), d = digits_at(t, 8, 2);
  if (t.size() < 10 || !y || !mo || !d || t[4] != '-' || t[7] != '-') return expected;
  static constexpr int kDays[] = {31, 28, 31, 30, 31, 30, 31, 31, 30, 31, 30, 31};
  if (*mo < 1 || *mo > 12) return "'" + std::string(t) + "': month " + std::to_string(*mo) + " does not exist";
  const int days = kDays[*mo - 1] + (*mo == 2 && leap(*y) ? 1 : 0);
  if (*d < 1 || *d > days)
    return "'" + std::string(t) + "': day " + std::to_string(*d) + " does not exist in that month";
  std::string_view rest = t.substr(10);
  if (rest.empty()) return std::nullopt;
  if (rest.back() == 'Z') rest.remove_suffix(1);
  if (rest.empty() || rest[0] != 'T') return expected;
  const auto h = digits_at(rest, 1, 2), mi = digits_at(rest, 4, 2);
  if (rest.size() < 6 || !h || !mi || rest[3] != ':' || *h > 23 || *mi > 59) return expected;
  rest = rest.substr(6);
  if (rest.empty()) return std::nullopt;
  const auto sec = digits_at(rest, 1, 2);
  if (rest[0] != ':' || !sec || *sec > 59) return expected;
  rest = rest.substr(3);
  if (rest.empty()) return std::nullopt;
  if (rest[0] != '.' || rest.size() < 2) return expected;
  for (char c : rest.substr(1))
    if (c < '0' || c > '9') return expected;
  return std::nullopt;
}

std::optional<std::string> check_output_folder(const std::filesystem::path& file) {
  const std::filesystem::path folder = file.parent_path();
  if (folder.empty()) return std::nullopt;
  std::error_code ec;
  if (std::filesystem::is_directory(folder, ec)) return std::nullopt;
  if (std::filesystem::exists(folder, ec)) return folder.string() + ": not a folder";
  return folder.string() + ": no such folder (create it first)";
}

CLI::Validator row_id(std::string what) {
  return CLI::Validator(
      [what](std::string& text) -> std::string {
        long long v = 0;
        const auto [end, ec] = std::from_chars(text.data(), text.data() + text.size(), v);
        if (ec == std::errc() && end == text.data() + text.size() && v > 0) return {};
        return "expected a " + what + " id, a positive integer such as 12, got '" + text + "'";
      },
      "ID");
}

std::string person_or_login(const std::string& given) {
  if (!given.empty()) return given;
  char name[256] = {};
  if (getlogin_r(name, sizeof name) == 0 && name[0] != '\0') return name;
  if (const passwd* pw = getpwuid(geteuid()); pw != nullptr && pw->pw_name != nullptr) return pw->pw_name;
  return "unknown";
}

}  // namespace ats::app
