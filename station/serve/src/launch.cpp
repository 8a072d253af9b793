#include "ats/station/serve/launch.hpp"

#include <fcntl.h>
#include <signal.h>
#include <sys/stat.h>
#include <unistd.h>

#include <algorithm>
#include <array>
#include <cerrno>
#include <chrono>
#include <cstring>
#include <ctime>
#include <fstream>
#include <random>
#include <sstream>

namespace ats::station::serve {

namespace fs = std::filesystem;
using nlohmann::json;
using thermal::fatal;

json launch_to_json(const LaunchRecord& r) {
  return {{"id", r.id},
          {"pid", r.pid},
          {"host", r.host},
          {"plan_name", r.plan_name},
          {"plan_file", r.plan_file.string()},
          {"log_file", r.log_file.string()},
          {"err_file", r.err_file.string()},
          {"chamber", r.resources.chamber},
          {"scanner", r.resources.scanner},
          {"positioner", r.resources.positioner},
          {"operator", r.operator_name},
          {"started_at", r.started_at_utc},
          {"guid", r.guid},
          {"run_id", r.run_id},
          {"ended", r.ended}};
}

thermal::Result<LaunchRecord> launch_from_json(const json& j) {
  if (!j.is_object()) return fatal("launch record: expected a JSON object");
  LaunchRecord r;
  try {
    r.id = j.at("id").get<std::string>();
    r.pid = j.at("pid").get<pid_t>();
    r.host = j.at("host").get<std::string>();
    r.plan_name = j.at("plan_name").get<std::string>();
    r.plan_file = j.at("plan_file").get<std::string>();
    r.log_file = j.at("log_file").get<std::string>();
    r.err_file = j.at("err_file").get<std::string>();
    r.resources = {j.at("chamber").get<std::string>(), j.at("scanner").get<std::string>(),
                   j.at("positioner").get<std::string>()};
    r.operator_name = j.at("operator").get<std::string>();
    r.started_at_utc = j.at("started_at").get<std::string>();
    r.guid = j.at("guid").get<std::string>();
    r.run_id = j.at("run_id").get<db::RowId>();
    r.ended = j.at("ended").get<bool>();
  } catch (const json::exception& e) {
    return fatal(std::string("launch record: ") + e.what());
  }
  return r;
}

thermal::Status save_launch(const fs::path& dir, const LaunchRecord& r) {
  const fs::path file = dir / (r.id + ".json");
  const fs::path tmp = file.string() + ".tmp";
  const std::string text = launch_to_json(r).dump(2) + "\n";
  const int fd = ::open(tmp.c_str(), O_WRONLY | O_CREAT | O_TRUNC | O_CLOEXEC, 0600);
  if (fd < 0) return fatal(tmp.string() + ": cannot create: " + std::strerror(errno));
  const bool ok = ::write(fd, text.data(), text.size()) == static_cast<ssize_t>(text.size());
  ::close(fd);
  if (!ok || ::rename(tmp.c_str(), file.c_str()) != 0) {
    ::unlink(tmp.c_str());
    return fatal(file.string() + ": cannot write: " + std::strerror(errno));
  }
  return {};
}

std::vector<LaunchRecord> load_launches(const fs::path& dir, std::vector<std::string>& problems) {
  std::vector<LaunchRecord> out;
  std::error_code ec;
  for (const auto& e : fs::directory_iterator(dir, ec)) {
    if (e.path().extension() != ".json") continue;
    std::ifstream f(e.path());
    const json j = json::parse(f, nullptr, /*allow_exceptions=*/false);
    auto r = launch_from_json(j);
    if (r) out.push_back(std::move(r).value());
    else problems.push_back(e.path().string() + ": " + r.error().message);
  }
  std::sort(out.begin(), out.end(), [](const auto& a, const auto& b) { return a.id < b.id; });
  return out;
}

std::string new_launch_id() {
  const std::time_t now = std::time(nullptr);
  std::tm tm{};
  ::gmtime_r(&now, &tm);
  char stamp[32];
  std::strftime(stamp, sizeof stamp, "%Y%m%dT%H%M%SZ", &tm);
  std::random_device rd;
  char suffix[8];
  std::snprintf(suffix, sizeof suffix, "%04x", static_cast<unsigned>(rd() & 0xFFFF));
  return std::string(stamp) + "-" + suffix;
}

std::string this_host() {
  std::array<char, 256> name{};
  if (::gethostname(name.data(), name.size() - 1) != 0) return "";
  return name.data();
}

thermal::Result<pid_t> spawn_detached(const SpawnSpec& spec) {
  // Everything the child needs is prepared before fork(): after it, only
  // async-signal-safe calls (the server has threads).
  std::vector<std::string> argv_text{"ats"};
  argv_text.insert(argv_text.end(), spec.args.begin(), spec.args.end());
  std::vector<char*> argv;
  for (auto& a : argv_text) argv.push_back(a.data());
  argv.push_back(nullptr);
  const std::string program = spec.program.string();
  const int out = ::open(spec.stdout_file.c_str(), O_WRONLY | O_CREAT | O_APPEND | O_CLOEXEC, 0600);
  if (out < 0) return fatal(spec.stdout_file.string() + ": cannot open: " + std::strerror(errno));
  const int err = ::open(spec.stderr_file.c_str(), O_WRONLY | O_CREAT | O_APPEND | O_CLOEXEC, 0600);
  if (err < 0) {
    ::close(out);
    return fatal(spec.stderr_file.string() + ": cannot open: " + std::strerror(errno));
  }
  const int in = ::open("/dev/null", O_RDONLY | O_CLOEXEC);
  const pid_t pid = ::fork();
  if (pid == 0) {
    // The server blocks its stop signals in every thread (a signal thread waits for
    // them) and a blocked mask survives exec: the run must get its signals.
    sigset_t none;
    ::sigemptyset(&none);
    ::sigprocmask(SIG_SETMASK, &none, nullptr);
    ::signal(SIGPIPE, SIG_DFL);
    ::setsid();
    if (in >= 0) ::dup2(in, 0);
    ::dup2(out, 1);
    ::dup2(err, 2);
    ::close_range(3, ~0U, 0);
    ::execv(program.c_str(), argv.data());
    static constexpr char kMsg[] = "ats serve: cannot execute the station program\n";
    (void)!::write(2, kMsg, sizeof kMsg - 1);
    ::_exit(127);
  }
  const int fork_errno = errno;
  ::close(out);
  ::close(err);
  if (in >= 0) ::close(in);
  if (pid < 0) return fatal(std::string("fork: ") + std::strerror(fork_errno));
  return pid;
}

bool is_station_process(pid_t pid) {
  if (pid <= 0) return false;
  std::ifstream f("/proc/" + std::to_string(pid) + "/cmdline", std::ios::binary);
  std::string text((std::istreambuf_iterator<char>(f)), std::istreambuf_iterator<char>());
  std::vector<std::string> args;
  std::stringstream s(text);
  for (std::string a; std::getline(s, a, '\0');) args.push_back(a);
  return args.size() >= 2 && args[1] == "run";
}

std::string last_line_of(const fs::path& file) {
  std::ifstream f(file);
  std::string line, last;
  while (std::getline(f, line))
    if (!line.empty()) last = line;
  return last;
}

}  // namespace ats::station::serve
