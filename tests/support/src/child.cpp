#include "ats/test/child.hpp"

#include "ats/test/files.hpp"

#include <fcntl.h>
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cerrno>
#include <cstdlib>
#include <cstring>
#include <stdexcept>
#include <thread>

namespace ats::test {
namespace {

std::filesystem::path make_private_dir() {
  std::string templ = (std::filesystem::temp_directory_path() / "ats-child-XXXXXX").string();
  if (::mkdtemp(templ.data()) == nullptr)
    throw std::runtime_error(std::string("mkdtemp for child output: ") + std::strerror(errno));
  return templ;
}

int open_out(const std::filesystem::path& p) { return ::open(p.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644); }

std::string read_if_exists(const std::filesystem::path& p) {
  std::error_code ec;
  if (p.empty() || !std::filesystem::exists(p, ec)) return "";
  return read_file(p);
}

}  // namespace

Child Child::spawn(const std::filesystem::path& program, const std::vector<std::string>& args,
                   SpawnOptions options) {
  Child c;
  if (!options.stdout_path || (!options.stderr_path && !options.merge_stderr)) c.own_dir_ = make_private_dir();
  c.out_ = options.stdout_path ? *options.stdout_path : c.own_dir_ / "stdout";
  c.err_ = options.merge_stderr ? c.out_ : (options.stderr_path ? *options.stderr_path : c.own_dir_ / "stderr");
  // Everything the child needs is prepared before fork(): after it, only
  // async-signal-safe calls.
  std::vector<std::string> argv_s{program.string()};
  argv_s.insert(argv_s.end(), args.begin(), args.end());
  std::vector<char*> argv;
  for (auto& a : argv_s) argv.push_back(a.data());
  argv.push_back(nullptr);
  const int out_fd = open_out(c.out_);
  const int err_fd = options.merge_stderr ? out_fd : open_out(c.err_);
  if (out_fd < 0 || err_fd < 0) throw std::runtime_error("cannot open child output " + c.out_.string());

  const pid_t pid = ::fork();
  if (pid < 0) throw std::runtime_error(std::string("fork: ") + std::strerror(errno));
  if (pid == 0) {
    ::setpgid(0, 0);  // its own group: a test can signal the child and its children together
    if (options.cwd && ::chdir(options.cwd->c_str()) != 0) ::_exit(126);
    ::dup2(out_fd, 1);
    ::dup2(err_fd, 2);
    ::unsetenv("ATS_DB");
    for (const auto& e : options.env) {
      const auto eq = e.find('=');
      if (eq == std::string::npos) ::unsetenv(e.c_str());
      else ::setenv(e.substr(0, eq).c_str(), e.substr(eq + 1).c_str(), 1);
    }
    ::execv(argv[0], argv.data());
    ::_exit(127);
  }
  ::close(out_fd);
  if (err_fd != out_fd) ::close(err_fd);
  c.pid_ = pid;
  return c;
}

Child Child::spawn_ats(const std::vector<std::string>& args, SpawnOptions options) {
  return spawn(bin_dir() / "ats", args, std::move(options));
}

Child::Child(Child&& o) noexcept
    : pid_(std::exchange(o.pid_, -1)), exit_(o.exit_), out_(std::move(o.out_)), err_(std::move(o.err_)),
      own_dir_(std::move(o.own_dir_)) {
  o.own_dir_.clear();
}

Child& Child::operator=(Child&& o) noexcept {
  if (this != &o) {
    release();
    pid_ = std::exchange(o.pid_, -1);
    exit_ = o.exit_;
    out_ = std::move(o.out_);
    err_ = std::move(o.err_);
    own_dir_ = std::move(o.own_dir_);
    o.own_dir_.clear();
  }
  return *this;
}

Child::~Child() { release(); }

void Child::release() noexcept {
  if (pid_ > 0 && !exit_) {
    ::kill(pid_, SIGKILL);
    int status = 0;
    ::waitpid(pid_, &status, 0);
  }
  if (!own_dir_.empty()) {
    std::error_code ec;
    std::filesystem::remove_all(own_dir_, ec);
    own_dir_.clear();
  }
  pid_ = -1;
}

bool Child::running() {
  if (pid_ <= 0 || exit_) return false;
  int status = 0;
  if (::waitpid(pid_, &status, WNOHANG) == pid_) {
    exit_ = WIFEXITED(status) ? WEXITSTATUS(status) : -WTERMSIG(status);
    return false;
  }
  return true;
}

int Child::wait(std::chrono::milliseconds limit) {
  if (exit_) return *exit_;
  if (pid_ <= 0) return -1;
  const auto until = std::chrono::steady_clock::now() + limit;
  while (std::chrono::steady_clock::now() < until) {
    if (!running()) return *exit_;
    std::this_thread::sleep_for(std::chrono::milliseconds(10));
  }
  ::kill(pid_, SIGKILL);
  int status = 0;
  ::waitpid(pid_, &status, 0);
  exit_ = kTimedOut;
  return kTimedOut;
}

void Child::signal(int sig) {
  if (pid_ > 0 && !exit_) ::kill(pid_, sig);
}

std::string Child::stdout_text() const { return read_if_exists(out_); }
std::string Child::stderr_text() const { return err_ == out_ ? "" : read_if_exists(err_); }

Ran run_ats(const std::vector<std::string>& args, SpawnOptions options, std::chrono::milliseconds limit) {
  Child c = Child::spawn_ats(args, std::move(options));
  Ran r;
  r.code = c.wait(limit);
  r.out = c.stdout_text();
  r.err = c.stderr_text();
  return r;
}

}  // namespace ats::test
