// spc.hpp — statistical process control of per-run parameters (pure math, no I/O).
//
// Conventions (docs/spc.md):
//   * Individuals + moving-range (I-MR) chart, limits from a baseline index range
//     [begin, end) the engineer chooses:
//         MR_i   = |x_i − x_{i−1}|                     (i ≥ 1; MR_0 undefined)
//         MR̄     = mean of MR_i over the baseline (pairs with both points inside it)
//         centre = x̄ of the baseline
//         UCL/LCL = x̄ ± 2.66·MR̄      (2.66 = 3/d2, d2 = 1.128 for n = 2)
//         MR UCL  = 3.267·MR̄         (D4 for n = 2), MR LCL = 0
//         σ̂_within = MR̄ / 1.128
//   * Nelson rules 1–8 on the zones of σ̂_within around the centre (see NelsonRule).
//   * Cp/Cpk from σ̂_within, Pp/Ppk from the overall sample standard deviation.
//   * MR chart: a moving range above MR UCL is flagged (mr_flags).
//   * Lot / station charts: values centred on each device's own mean (centre_by_group), so
//     the device-to-device spread does not masquerade as run-to-run variation.
//   * Group comparison: Welch t-test (2 groups), one-way ANOVA and Welch ANOVA (k ≥ 2);
//     stations measured on the same devices: a randomized complete block ANOVA with the
//     devices as blocks (block_anova), which removes the device spread from the error;
//     with each test the offset it would detect (detectable_offset, 80 % power).
//     p-values from the t and F distributions through the regularized incomplete beta.
// Every function is pure; expected failures (too few points, bad ranges) are values.
#pragma once

#include "ats/fit/error.hpp"

#include <cstddef>
#include <optional>
#include <span>
#include <string>
#include <vector>

namespace ats::fit::spc {

/// Control-chart constants for subgroups of size 2 (moving range of 2 points).
inline constexpr double kD2 = 1.128;   ///< E[MR]/σ for n = 2
inline constexpr double kE2 = 2.66;    ///< 3/d2, individuals limits factor
inline constexpr double kD4 = 3.267;   ///< MR upper limit factor

// ---------------------------------------------------------------- I-MR chart
struct ImrLimits {
  std::size_t baseline_begin = 0;  ///< first index of the baseline
  std::size_t baseline_end = 0;    ///< one past the last index of the baseline
  double centre = 0.0;             ///< x̄ of the baseline, value unit
  double mr_bar = 0.0;             ///< mean moving range of the baseline, value unit
  double ucl = 0.0;                ///< centre + 2.66·MR̄
  double lcl = 0.0;                ///< centre − 2.66·MR̄
  double mr_ucl = 0.0;             ///< 3.267·MR̄
  double sigma_within = 0.0;       ///< MR̄ / 1.128
};

/// Moving ranges of x: element 0 is nullopt, element i is |x_i − x_{i−1}|.
std::vector<std::optional<double>> moving_ranges(std::span<const double> x);

/// I-MR limits from x[begin, end). Fails when end > x.size(), begin ≥ end or the
/// baseline has fewer than 2 points (no moving range).
[[nodiscard]] Result<ImrLimits> imr_limits(std::span<const double> x, std::size_t begin, std::size_t end);

/// Indices i whose moving range |x_i − x_{i−1}| exceeds mr_ucl (the MR chart's rule 1).
std::vector<std::size_t> mr_flags(std::span<const std::optional<double>> moving_range, double mr_ucl);

/// x_i − mean of the values of its group (group[i], any id; same size as x, else throws
/// std::invalid_argument): per-device-centred values of a lot or station series.
std::vector<double> centre_by_group(std::span<const double> x, std::span<const long long> group);

// ---------------------------------------------------------------- Nelson rules
/// Nelson (1984) rules, zones in units of σ around the centre line:
///  1 one point beyond 3σ
///  2 nine points in a row on the same side of the centre
///  3 six points in a row steadily increasing or decreasing
///  4 fourteen points in a row alternating up and down
///  5 two out of three points in a row beyond 2σ on the same side
///  6 four out of five points in a row beyond 1σ on the same side
///  7 fifteen points in a row within 1σ (either side)
///  8 eight points in a row beyond 1σ, on either side, none within 1σ
/// A rule is flagged at the index of the point that completes the pattern; a
/// longer pattern keeps flagging every further point that still completes it.
struct NelsonFlag {
  std::size_t index = 0;  ///< point (run) index in the series, 0-based
  int rule = 0;           ///< 1..8
};

/// Rule window lengths (points that complete a pattern), index = rule number.
inline constexpr int kNelsonWindow[9] = {0, 1, 9, 6, 14, 3, 5, 15, 8};

/// All Nelson flags of x against centre and sigma (sigma > 0; sigma ≤ 0 gives no
/// flags). `rules` selects which rules to evaluate (empty = all 1..8). Sorted by
/// index, then rule.
std::vector<NelsonFlag> nelson_rules(std::span<const double> x, double centre, double sigma,
                                     std::span<const int> rules = {});

/// Flags grouped per point: result[i] = sorted rule numbers flagged at i.
std::vector<std::vector<int>> flags_per_point(std::size_t n, std::span<const NelsonFlag> flags);

// ---------------------------------------------------------------- capability
struct SpecLimits {
  std::optional<double> lower;  ///< LSL, value unit; nullopt = one-sided
  std::optional<double> upper;  ///< USL, value unit
};

/// Process capability:  Cp = (USL − LSL)/(6σ_w),  Cpu = (USL − μ)/(3σ_w),
/// Cpl = (μ − LSL)/(3σ_w), Cpk = min(Cpu, Cpl) over the limits given; Pp/Ppk the
/// same with the overall σ. Cp/Pp only when both limits are given.
struct Capability {
  std::optional<double> cp, cpk, pp, ppk;
};

/// Fails when no limit is given, lower ≥ upper, or a σ ≤ 0.
[[nodiscard]] Result<Capability> capability(double mean, double sigma_within, double sigma_overall,
                                            const SpecLimits& spec);

// ---------------------------------------------------------------- repeatability
struct Repeatability {
  std::size_t n = 0;
  double mean = 0.0;
  double stddev = 0.0;             ///< sample std over all values (n−1); 0 for n < 2
  std::size_t last_n = 0;          ///< points used for stddev_last (≤ requested)
  double stddev_last = 0.0;        ///< sample std of the last `last_n` values; 0 if < 2
};

/// Run-to-run repeatability: mean and sample standard deviation (two-pass), and
/// the same over the last `last_n` values. Empty input gives n = 0.
Repeatability repeatability(std::span<const double> x, std::size_t last_n);

// ---------------------------------------------------------------- group tests
struct GroupTest {
  std::string method;     ///< "welch_t", "anova", "welch_anova"
  double statistic = 0.0; ///< t (welch_t) or F
  double df1 = 0.0;       ///< t: Welch–Satterthwaite df; F: numerator df
  double df2 = 0.0;       ///< F: denominator df (0 for t)
  double p_value = 1.0;   ///< two-sided for t; upper tail for F
};

/// Welch's t-test of equal means:  t = (x̄a − x̄b)/√(sa²/na + sb²/nb),
/// ν = (sa²/na + sb²/nb)² / ((sa²/na)²/(na−1) + (sb²/nb)²/(nb−1)), p = 2·P(T_ν > |t|).
/// Fails when a group has < 2 values or both variances are 0.
[[nodiscard]] Result<GroupTest> welch_t_test(std::span<const double> a, std::span<const double> b);

/// Classic one-way ANOVA F = MS_between/MS_within, df (k−1, N−k), p = P(F > f).
/// Fails when k < 2, a group is empty, N − k < 1 or MS_within = 0.
[[nodiscard]] Result<GroupTest> one_way_anova(const std::vector<std::vector<double>>& groups);

/// Welch's ANOVA (unequal variances): w_i = n_i/s_i², weighted mean, F* = A/B with
///   A = Σ w_i(x̄_i − x̄_w)²/(k−1),  Λ = Σ (1 − w_i/W)²/(n_i − 1),
///   B = 1 + 2(k−2)Λ/(k²−1),  df = (k−1, (k²−1)/(3Λ)).
/// Fails when k < 2, a group has < 2 values or zero variance.
[[nodiscard]] Result<GroupTest> welch_anova(const std::vector<std::vector<double>>& groups);

/// Randomized complete block ANOVA (two-way, no interaction) on a table y[block][treatment]
/// (every block has every treatment; e.g. blocks = devices, treatments = stations, y = the
/// device's mean on the station):
///   SS_T = b Σ_j (ȳ.j − ȳ..)²,  SS_B = t Σ_i (ȳi. − ȳ..)²,  SS_E = Σ_ij (y_ij − ȳi. − ȳ.j + ȳ..)²
///   F = (SS_T/(t−1)) / (SS_E/((b−1)(t−1))),  df (t−1, (b−1)(t−1)),  p = P(F > f).
/// For t = 2 this is the paired t-test (F = t²). Fails when b < 2, t < 2, a row has another
/// length, or SS_E = 0.
struct BlockAnova {
  GroupTest test;                        ///< method "block_anova"
  std::vector<double> treatment_means;   ///< ȳ.j, value unit
  double mse = 0.0;                      ///< SS_E / df2, value unit²
  std::size_t blocks = 0;
};
[[nodiscard]] Result<BlockAnova> block_anova(const std::vector<std::vector<double>>& table);

/// The smallest true difference between two means that a two-sided test at `alpha` finds
/// with probability `power`, given the standard error of that difference and its degrees of
/// freedom:  δ = (t_{1−α/2, ν} + t_{power, ν}) · se.
///   paired / block design: se = √(2·MSE / b);  Welch: se = √(s_a²/n_a + s_b²/n_b).
/// NaN when se or ν is not positive, alpha outside (0, 1) or power outside (0, 1).
double detectable_offset(double standard_error, double df, double alpha, double power = 0.8);

// ---------------------------------------------------------------- distributions
/// Regularized incomplete beta I_x(a, b), a, b > 0, x in [0, 1] (continued
/// fraction, Lentz; relative accuracy ~1e-14). NaN outside the domain.
double incomplete_beta(double a, double b, double x);
/// Student t CDF P(T_ν ≤ t), ν > 0 (NaN otherwise).
double student_t_cdf(double t, double df);
/// F distribution CDF P(F_{d1,d2} ≤ f), d1, d2 > 0 (0 for f ≤ 0).
double f_cdf(double f, double d1, double d2);
/// Student t quantile: the t with P(T_ν ≤ t) = p, p in (0, 1), ν > 0 (NaN otherwise);
/// bisection on student_t_cdf to |Δp| ≤ 1e-12.
double student_t_quantile(double p, double df);

}  // namespace ats::fit::spc
