// cost_functors.hpp — internal: the Ceres residuals of the thermal model.
// Include only from the few translation units that build Ceres problems (slow headers).
//
// Both functors take kNumParams parameter blocks of size 1 (param_layout.hpp), so a
// coefficient can be held constant on its own. Residuals are in scaled output units
// (output / k1_scale ≈ g, input-referred).
#pragma once

#include <ceres/ceres.h>

#include <memory>
#include <vector>

#include "ats/fit/lag.hpp"
#include "prepared.hpp"

namespace ats::fit::detail {

inline double scalar_part(double x) { return x; }
template <class J>
double scalar_part(const J& j) {
  return j.a;
}

/// Lagged temperature of every prepared sample for the τ last asked for, with ∂T/∂τ.
/// Ceres evaluates all residuals at one τ, so the trajectory is recomputed once per
/// evaluation (single-threaded solve; not thread-safe by design).
class LagCache {
 public:
  explicit LagCache(const Prepared& p) : p_(p) {}
  LagCache(const LagCache&) = delete;
  LagCache& operator=(const LagCache&) = delete;

  // T_i(τ) as double, or as a Jet carrying ∂T_i/∂τ·dτ.
  template <class T>
  T temperature(std::size_t i, const T& tau) const {
    const double tv = scalar_part(tau);
    if (tv != tau_) update(tv);
    if constexpr (std::is_same_v<T, double>) {
      return temp_[i];
    } else {
      return T(temp_[i]) + dtemp_[i] * (tau - T(tv));
    }
  }

 private:
  void update(double tau) const {
    temp_.resize(p_.size());
    dtemp_.resize(p_.size());
    for (const auto& [b, e] : p_.runs) {
      const std::size_t n = e - b;
      lag_temperature(std::span<const double>(p_.time_s.data() + b, n), std::span<const double>(p_.case_c.data() + b, n),
                      tau, std::span<double>(temp_.data() + b, n), std::span<double>(dtemp_.data() + b, n));
    }
    tau_ = tau;
  }
  const Prepared& p_;
  mutable double tau_ = -1.0;
  mutable std::vector<double> temp_, dtemp_;
};

/// One sample:
///   r = y − K1·S(u)·(B(u) + a_i + K2·a_i² + δo·a_p − δp·a_o) − K1·(h·branch + c·rate)
///   u = (T − T_ref)/T_scale, T = T_i(τ) from the lag (lag != nullptr) or the fixed temp_c.
class SampleResidual {
 public:
  SampleResidual(const Prepared& p, std::size_t i, const LagCache* lag)
      : y_(p.y[i]), ai_(p.ai[i]), ap_(p.ap[i]), ao_(p.ao[i]), branch_(p.branch[i]),
        rate_(p.rate_c_per_min[i]), temp_c_(p.temp_c[i]), t_ref_c_(p.t_ref_c),
        t_scale_c_(p.t_scale_c), i_(i), lag_(lag) {}

  template <class T>
  bool operator()(T const* const* q, T* r) const {
    const T temp = lag_ ? lag_->temperature(i_, q[kTau][0]) : T(temp_c_);
    const T u = (temp - t_ref_c_) / t_scale_c_;
    T b = q[b_id(kMaxOrder)][0];
    for (int k = kMaxOrder - 1; k >= 0; --k) b = b * u + q[b_id(k)][0];
    T s = q[s_id(kMaxOrder)][0] * u;
    for (int k = kMaxOrder - 1; k >= 1; --k) s = (s + q[s_id(k)][0]) * u;
    const T a = b + ai_ + q[kK2][0] * (ai_ * ai_) + q[kDeltaO][0] * ap_ - q[kDeltaP][0] * ao_;
    const T k1 = q[kK1][0];
    r[0] = y_ - k1 * ((T(1.0) + s) * a + q[kH][0] * branch_ + q[kC][0] * rate_);
    return true;
  }

  static ceres::CostFunction* Create(const Prepared& p, std::size_t i, const LagCache* lag) {
    auto* f = new ceres::DynamicAutoDiffCostFunction<SampleResidual, 6>(new SampleResidual(p, i, lag));
    for (int k = 0; k < kNumParams; ++k) f->AddParameterBlock(1);
    f->SetNumResiduals(1);
    return f;
  }

 private:
  const double y_, ai_, ap_, ao_, branch_, rate_, temp_c_, t_ref_c_, t_scale_c_;
  const std::size_t i_;
  const LagCache* lag_;
};

/// All samples at once, for least squares with T known:
///   r = R·c(θ) − z,  ||r||² + ssr_const = Σ_i (y_i − model_i)²   (prepared.hpp: compress)
/// With a lag column the coefficient vector ends with (τ − τ0): the full model to first
/// order in τ about τ0 (exact value and Jacobian at τ0).
class CompressedResidual {
 public:
  explicit CompressedResidual(std::shared_ptr<const Compressed> c) : c_(std::move(c)) {}

  template <class T>
  bool operator()(T const* const* q, T* r) const {
    const int f = static_cast<int>(c_->r.cols());
    std::vector<T> coef(static_cast<std::size_t>(f));
    expand_coefficients<T>(c_->fs, [&](int id) { return q[id][0]; }, coef.data());
    if (c_->lag_column) coef[static_cast<std::size_t>(f - 1)] = q[kTau][0] - T(c_->tau0_s);
    for (int row = 0; row < c_->r.rows(); ++row) {
      T acc = T(-c_->z[row]);
      for (int j = 0; j < f; ++j) acc += c_->r(row, j) * coef[static_cast<std::size_t>(j)];
      r[row] = acc;
    }
    return true;
  }

  static ceres::CostFunction* Create(std::shared_ptr<const Compressed> c) {
    const int rows = static_cast<int>(c->r.rows());
    auto* f = new ceres::DynamicAutoDiffCostFunction<CompressedResidual, 6>(
        new CompressedResidual(std::move(c)));
    for (int k = 0; k < kNumParams; ++k) f->AddParameterBlock(1);
    f->SetNumResiduals(rows);
    return f;
  }

 private:
  std::shared_ptr<const Compressed> c_;
};

}  // namespace ats::fit::detail
