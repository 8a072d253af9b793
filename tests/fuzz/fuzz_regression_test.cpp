// fuzz_regression_test.cpp — every seed and every reproducer through its fuzz target.
//
// tests/fuzz/targets.txt names the targets and their seeds (fixtures and
// tests/fuzz/seeds/<name>/); tests/fuzz/findings/<name>/ holds the inputs that once
// broke a property (found by scripts/fuzz or measured in issue #14). Each input must
// pass its target's properties here, in the normal build, so a fixed defect stays fixed.
#include "harness.hpp"

#include "ats/test/files.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <filesystem>
#include <fstream>
#include <map>
#include <sstream>
#include <string>
#include <vector>

namespace fuzz_regression_test {

namespace fs = std::filesystem;
using Target = int (*)(const std::uint8_t*, std::size_t);

const std::map<std::string, Target>& targets() {
  static const std::map<std::string, Target> t{
      {"csv", ats::fuzz::fuzz_csv},           {"plan", ats::fuzz::fuzz_plan},
      {"register_map", ats::fuzz::fuzz_register_map}, {"scpi", ats::fuzz::fuzz_scpi},
      {"modbus_reply", ats::fuzz::fuzz_modbus_reply}, {"blob", ats::fuzz::fuzz_blob},
      {"blob_c", ats::fuzz::fuzz_blob_c}};
  return t;
}

/// name -> seed paths (relative to the repository), from targets.txt.
std::map<std::string, std::vector<std::string>> seed_table() {
  std::ifstream in(ats::test::fixture("tests/fuzz/targets.txt"));
  std::map<std::string, std::vector<std::string>> out;
  std::string line;
  while (std::getline(in, line)) {
    if (line.empty() || line[0] == '#') continue;
    std::istringstream words(line);
    std::string name, max_len, seed;
    words >> name >> max_len;
    auto& seeds = out[name];
    while (words >> seed) seeds.push_back(seed);
  }
  return out;
}

std::vector<fs::path> files_below(const fs::path& p) {
  std::vector<fs::path> out;
  std::error_code ec;
  if (fs::is_regular_file(p, ec)) return {p};
  if (!fs::is_directory(p, ec)) return out;
  for (const auto& e : fs::recursive_directory_iterator(p))
    if (e.is_regular_file() && e.path().filename() != "README.md") out.push_back(e.path());
  std::sort(out.begin(), out.end());
  return out;
}

std::size_t run_all(const std::string& name, const std::vector<fs::path>& inputs) {
  const Target target = targets().at(name);
  for (const auto& f : inputs) {
    const std::string bytes = ats::test::read_file(f);
    try {
      target(reinterpret_cast<const std::uint8_t*>(bytes.data()), bytes.size());
    } catch (const std::exception& e) {
      ADD_FAILURE() << name << ": " << f.string() << ": " << e.what();
    }
  }
  return inputs.size();
}

TEST(FuzzTargets, TargetsTxtNamesEveryTargetOnce) {
  const auto table = seed_table();
  EXPECT_EQ(table.size(), targets().size());
  for (const auto& [name, fn] : targets()) EXPECT_TRUE(table.count(name)) << name << " missing in targets.txt";
}

TEST(FuzzTargets, EverySeedPassesItsTargetsProperties) {
  for (const auto& [name, seeds] : seed_table()) {
    std::vector<fs::path> inputs;
    for (const auto& s : seeds)
      for (auto& f : files_below(ats::test::fixture(s))) inputs.push_back(std::move(f));
    EXPECT_GT(run_all(name, inputs), 0u) << name << " has no seed";
  }
}

TEST(FuzzTargets, EveryReproducerInFindingsPasses) {
  std::size_t n = 0;
  for (const auto& [name, fn] : targets()) n += run_all(name, files_below(ats::test::fixture("tests/fuzz/findings/" + name)));
  EXPECT_GT(n, 0u) << "tests/fuzz/findings/ holds no reproducer";
}

}  // namespace fuzz_regression_test
