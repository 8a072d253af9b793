// child.hpp — run a program (usually build/bin/ats) as a child process of a test,
// with its output captured in files, and wait for it with a time limit.
//
// A Child that is still running when destroyed is killed (SIGKILL) and reaped,
// so a failed assertion never leaves a station process behind.
#pragma once

#include <chrono>
#include <filesystem>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include <sys/types.h>

namespace ats::test {

/// wait() result when the time limit passed (the child was then SIGKILLed).
inline constexpr int kTimedOut = -1000;

struct SpawnOptions {
  std::optional<std::filesystem::path> cwd;  ///< working directory (default: the test's)
  /// Environment changes: name=value sets, a name without '=' unsets. ATS_DB is
  /// always unset unless set here, so a user's setting never leaks into a test.
  std::vector<std::string> env;
  /// Where stdout / stderr go (default: files in a private temporary folder,
  /// read back by stdout_text() / stderr_text()).
  std::optional<std::filesystem::path> stdout_path, stderr_path;
  bool merge_stderr = false;  ///< stderr into the stdout file
};

class Child {
 public:
  /// Starts `program` with `args` (argv[1..]). Throws std::runtime_error when
  /// fork/exec setup fails; an exec failure shows as exit code 127.
  static Child spawn(const std::filesystem::path& program, const std::vector<std::string>& args,
                     SpawnOptions options = {});
  /// build/bin/ats with `args`.
  static Child spawn_ats(const std::vector<std::string>& args, SpawnOptions options = {});

  Child(Child&& other) noexcept;
  Child& operator=(Child&& other) noexcept;
  Child(const Child&) = delete;             // owns a process
  Child& operator=(const Child&) = delete;  // owns a process
  ~Child();

  pid_t pid() const { return pid_; }
  /// True while the process has not been reaped and has not exited.
  bool running();
  /// Exit code; -N when killed by signal N; kTimedOut after `limit` (then SIGKILLed).
  int wait(std::chrono::milliseconds limit = std::chrono::seconds(240));
  /// Sends `signal` (no-op once reaped).
  void signal(int signal);

  std::string stdout_text() const;
  std::string stderr_text() const;
  const std::filesystem::path& stdout_path() const { return out_; }

 private:
  Child() = default;
  void release() noexcept;  ///< kill and reap a running child, remove the private folder
  pid_t pid_ = -1;
  std::optional<int> exit_;
  std::filesystem::path out_, err_, own_dir_;
};

struct Ran {
  int code = -1;  ///< as Child::wait()
  std::string out, err;
};

/// Runs build/bin/ats with `args` to its end (at most `limit`).
Ran run_ats(const std::vector<std::string>& args, SpawnOptions options = {},
            std::chrono::milliseconds limit = std::chrono::seconds(240));

}  // namespace ats::test
