#include "ats/station/serve/run_log.hpp"

#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

#include <array>

namespace ats::station::serve {

std::optional<RunLine> parse_run_line(std::string_view line) {
  if (line.empty() || line.front() != '{') return std::nullopt;
  nlohmann::json j = nlohmann::json::parse(line, nullptr, /*allow_exceptions=*/false);
  if (!j.is_object()) return std::nullopt;
  RunLine out{RunLineType::other, std::move(j)};
  const auto type = out.object.find("type");
  if (type != out.object.end() && type->is_string()) {
    const std::string& t = type->get_ref<const std::string&>();
    if (t == "progress") out.type = RunLineType::progress;
    else if (t == "message") out.type = RunLineType::message;
    else if (t == "verdict") out.type = RunLineType::verdict;
    else if (t == "summary") out.type = RunLineType::summary;
  }
  return out;
}

std::optional<std::string> run_guid_of(const RunLine& line) {
  for (const char* key : {"guid", "run_id"}) {
    const auto it = line.object.find(key);
    if (it != line.object.end() && it->is_string() && !it->get_ref<const std::string&>().empty())
      return it->get<std::string>();
  }
  return std::nullopt;
}

std::vector<std::string> LineSplitter::feed(std::string_view bytes) {
  std::vector<std::string> out;
  while (!bytes.empty()) {
    const auto nl = bytes.find('\n');
    const std::string_view piece = bytes.substr(0, nl);
    if (!skipping_) partial_.append(piece);
    if (partial_.size() > max_) {
      partial_.clear();
      skipping_ = true;
    }
    if (nl == std::string_view::npos) break;
    if (skipping_) {
      ++dropped_;
      skipping_ = false;
    } else {
      if (!partial_.empty() && partial_.back() == '\r') partial_.pop_back();
      out.push_back(std::move(partial_));
    }
    partial_.clear();
    bytes.remove_prefix(nl + 1);
  }
  return out;
}

std::vector<std::string> LogTail::read_new_lines() {
  const int fd = ::open(path_.c_str(), O_RDONLY | O_CLOEXEC);
  if (fd < 0) return {};
  struct stat st{};
  if (::fstat(fd, &st) == 0 && static_cast<std::uint64_t>(st.st_size) < offset_) {
    offset_ = 0;  // the file was replaced: start again
    lines_ = LineSplitter();
  }
  std::vector<std::string> out;
  std::array<char, 64 * 1024> buf{};
  while (true) {
    const ssize_t n = ::pread(fd, buf.data(), buf.size(), static_cast<off_t>(offset_));
    if (n <= 0) break;
    offset_ += static_cast<std::uint64_t>(n);
    for (auto& l : lines_.feed(std::string_view(buf.data(), static_cast<std::size_t>(n)))) out.push_back(std::move(l));
  }
  ::close(fd);
  return out;
}

}  // namespace ats::station::serve
