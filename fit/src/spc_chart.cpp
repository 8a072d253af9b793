// spc_chart.cpp — I-MR limits and Nelson rules (see ats/fit/spc.hpp).
#include "ats/fit/spc.hpp"

#include <algorithm>
#include <cmath>
#include <map>
#include <stdexcept>
#include <string>

namespace ats::fit::spc {

std::vector<std::optional<double>> moving_ranges(std::span<const double> x) {
  std::vector<std::optional<double>> mr(x.size());
  for (std::size_t i = 1; i < x.size(); ++i) mr[i] = std::fabs(x[i] - x[i - 1]);
  return mr;
}

// centre = x̄(baseline), MR̄ = mean |x_i − x_{i−1}| for begin < i < end,
// limits centre ± E2·MR̄, MR UCL = D4·MR̄.
Result<ImrLimits> imr_limits(std::span<const double> x, std::size_t begin, std::size_t end) {
  if (end > x.size() || begin >= end) {
    return std::unexpected(FitError{"baseline runs " + std::to_string(begin + 1) + ".." + std::to_string(end) +
                                    " are outside the series of " + std::to_string(x.size()) + " runs"});
  }
  if (end - begin < 2) {
    return std::unexpected(FitError{"baseline needs at least 2 runs for a moving range, got " +
                                    std::to_string(end - begin)});
  }
  double sum = 0.0;
  for (std::size_t i = begin; i < end; ++i) sum += x[i];
  double mr_sum = 0.0;
  for (std::size_t i = begin + 1; i < end; ++i) mr_sum += std::fabs(x[i] - x[i - 1]);
  ImrLimits l;
  l.baseline_begin = begin;
  l.baseline_end = end;
  l.centre = sum / static_cast<double>(end - begin);
  l.mr_bar = mr_sum / static_cast<double>(end - begin - 1);
  l.ucl = l.centre + kE2 * l.mr_bar;
  l.lcl = l.centre - kE2 * l.mr_bar;
  l.mr_ucl = kD4 * l.mr_bar;
  l.sigma_within = l.mr_bar / kD2;
  return l;
}

std::vector<std::size_t> mr_flags(std::span<const std::optional<double>> moving_range, double mr_ucl) {
  std::vector<std::size_t> out;
  for (std::size_t i = 0; i < moving_range.size(); ++i)
    if (moving_range[i] && *moving_range[i] > mr_ucl) out.push_back(i);
  return out;
}

// x_i − x̄_g(i), x̄_g = mean of the values of group g.
std::vector<double> centre_by_group(std::span<const double> x, std::span<const long long> group) {
  if (x.size() != group.size()) throw std::invalid_argument("centre_by_group: x and group sizes differ");
  std::map<long long, std::pair<double, std::size_t>> sums;
  for (std::size_t i = 0; i < x.size(); ++i) {
    auto& [sum, n] = sums[group[i]];
    sum += x[i];
    ++n;
  }
  std::vector<double> out(x.size());
  for (std::size_t i = 0; i < x.size(); ++i) {
    const auto& [sum, n] = sums[group[i]];
    out[i] = x[i] - sum / static_cast<double>(n);
  }
  return out;
}

namespace {

// z-score of each point against the chart; side: +1 above, −1 below, 0 on the line.
int side_of(double z) { return z > 0.0 ? 1 : (z < 0.0 ? -1 : 0); }

// Does the window x[i−len+1 .. i] complete rule `rule`?  z = (x − centre)/σ.
bool window_matches(int rule, const std::vector<double>& z, std::span<const double> x,
                    std::size_t i) {
  const std::size_t len = static_cast<std::size_t>(kNelsonWindow[rule]);
  if (i + 1 < len) return false;
  const std::size_t first = i + 1 - len;
  switch (rule) {
    case 1:
      return std::fabs(z[i]) > 3.0;
    case 2: {
      const int s = side_of(z[first]);
      if (s == 0) return false;
      for (std::size_t j = first; j <= i; ++j)
        if (side_of(z[j]) != s) return false;
      return true;
    }
    case 3: {
      bool up = true, down = true;
      for (std::size_t j = first + 1; j <= i; ++j) {
        up = up && x[j] > x[j - 1];
        down = down && x[j] < x[j - 1];
      }
      return up || down;
    }
    case 4: {
      for (std::size_t j = first + 1; j <= i; ++j) {
        const double d = x[j] - x[j - 1];
        if (d == 0.0) return false;
        if (j >= first + 2) {
          const double prev = x[j - 1] - x[j - 2];
          if ((d > 0.0) == (prev > 0.0)) return false;
        }
      }
      return true;
    }
    case 5:
    case 6: {
      const double zone = rule == 5 ? 2.0 : 1.0;
      const int need = rule == 5 ? 2 : 4;
      int above = 0, below = 0;
      for (std::size_t j = first; j <= i; ++j) {
        above += z[j] > zone ? 1 : 0;
        below += z[j] < -zone ? 1 : 0;
      }
      return above >= need || below >= need;
    }
    case 7:
      for (std::size_t j = first; j <= i; ++j)
        if (std::fabs(z[j]) >= 1.0) return false;
      return true;
    case 8:
      for (std::size_t j = first; j <= i; ++j)
        if (std::fabs(z[j]) <= 1.0) return false;
      return true;
    default:
      return false;
  }
}

}  // namespace

std::vector<NelsonFlag> nelson_rules(std::span<const double> x, double centre, double sigma,
                                     std::span<const int> rules) {
  std::vector<NelsonFlag> flags;
  if (!(sigma > 0.0)) return flags;
  std::vector<int> selected(rules.begin(), rules.end());
  if (selected.empty()) selected = {1, 2, 3, 4, 5, 6, 7, 8};
  std::sort(selected.begin(), selected.end());
  std::vector<double> z(x.size());
  for (std::size_t i = 0; i < x.size(); ++i) z[i] = (x[i] - centre) / sigma;
  for (std::size_t i = 0; i < x.size(); ++i) {
    for (int rule : selected) {
      if (rule < 1 || rule > 8) continue;
      if (window_matches(rule, z, x, i)) flags.push_back({i, rule});
    }
  }
  return flags;
}

std::vector<std::vector<int>> flags_per_point(std::size_t n, std::span<const NelsonFlag> flags) {
  std::vector<std::vector<int>> out(n);
  for (const NelsonFlag& f : flags)
    if (f.index < n) out[f.index].push_back(f.rule);
  for (auto& v : out) std::sort(v.begin(), v.end());
  return out;
}

}  // namespace ats::fit::spc
