// html_decimate.cpp — min/max decimation of aligned chart series (see html_page.hpp).
#include "ats/reports/html_page.hpp"

#include <cmath>
#include <limits>

namespace ats::reports {

DecimatedSeries decimate_min_max(const std::vector<double>& x,
                                 const std::vector<std::vector<double>>& ys,
                                 std::size_t max_points) {
  const std::size_t n = x.size();
  if (n <= max_points || max_points < 4) return {x, ys};
  const std::size_t buckets = max_points / 2;
  const double nan = std::numeric_limits<double>::quiet_NaN();
  DecimatedSeries out;
  out.x.reserve(2 * buckets);
  out.ys.assign(ys.size(), {});
  for (auto& y : out.ys) y.reserve(2 * buckets);
  for (std::size_t b = 0; b < buckets; ++b) {
    // Bucket b holds indices [lo, hi): equal shares of n, so sizes differ by at most one.
    const std::size_t lo = b * n / buckets;
    const std::size_t hi = (b + 1) * n / buckets;
    if (hi <= lo) continue;
    out.x.push_back(x[lo]);
    out.x.push_back(x[hi - 1]);
    for (std::size_t s = 0; s < ys.size(); ++s) {
      const auto& y = ys[s];
      std::size_t i_min = hi, i_max = hi;
      for (std::size_t i = lo; i < hi && i < y.size(); ++i) {
        if (!std::isfinite(y[i])) continue;
        if (i_min == hi || y[i] < y[i_min]) i_min = i;
        if (i_max == hi || y[i] > y[i_max]) i_max = i;
      }
      if (i_min == hi) {
        out.ys[s].push_back(nan);
        out.ys[s].push_back(nan);
      } else if (i_min <= i_max) {  // in the order they occurred
        out.ys[s].push_back(y[i_min]);
        out.ys[s].push_back(y[i_max]);
      } else {
        out.ys[s].push_back(y[i_max]);
        out.ys[s].push_back(y[i_min]);
      }
    }
  }
  return out;
}

}  // namespace ats::reports
