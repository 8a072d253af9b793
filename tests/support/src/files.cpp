#include "ats/test/files.hpp"

#include <fstream>
#include <sstream>
#include <stdexcept>

namespace ats::test {

std::filesystem::path source_dir() { return ATS_SOURCE_DIR; }
std::filesystem::path bin_dir() { return ATS_BIN_DIR; }
std::filesystem::path fixture(std::string_view relative) { return source_dir() / relative; }

std::string read_file(const std::filesystem::path& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw std::runtime_error("cannot read " + path.string());
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

void write_file(const std::filesystem::path& path, std::string_view bytes) {
  std::ofstream out(path, std::ios::binary | std::ios::trunc);
  out.write(bytes.data(), static_cast<std::streamsize>(bytes.size()));
  if (!out) throw std::runtime_error("cannot write " + path.string());
}

int replace_all(std::string& text, std::string_view from, std::string_view to) {
  if (from.empty()) return 0;
  int n = 0;
  for (std::size_t at = 0; (at = text.find(from, at)) != std::string::npos; at += to.size(), ++n)
    text.replace(at, from.size(), to);
  return n;
}

}  // namespace ats::test
