// temp_dir.hpp — a fresh directory for one test, removed with everything in it
// when the object goes out of scope.
#pragma once

#include <filesystem>
#include <string>
#include <string_view>

namespace ats::test {

class TempDir {
 public:
  /// Creates $TMPDIR/<prefix>-XXXXXX (mkdtemp). Throws std::runtime_error with
  /// the errno text when it cannot: a test cannot run without its folder.
  explicit TempDir(std::string_view prefix = "ats-test");
  ~TempDir();
  TempDir(const TempDir&) = delete;             // owns the folder on disk
  TempDir& operator=(const TempDir&) = delete;  // owns the folder on disk

  const std::filesystem::path& path() const { return path_; }
  std::filesystem::path operator/(const std::string& name) const { return path_ / name; }

 private:
  std::filesystem::path path_;
};

}  // namespace ats::test
