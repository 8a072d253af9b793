// param_layout.hpp — internal: one Ceres parameter block (size 1) per scalar coefficient.
//
// Internal (scaled) parametrisation, u = (T − T_ref)/T_scale, y = output / k1_scale:
//   y = K1·S(u)·(B(u) + a_i + K2·a_i² + δo·a_p − δp·a_o) + K1·(h·branch + c·rate)
//   B(u) = Σ β_k u^k  (β_k = b_k·T_scale^k),  S(u) = 1 + Σ σ_k u^k  (σ_k = s_k·T_scale^k),
//   K1 = K1_ref / k1_scale.
#pragma once

#include <array>
#include <string>

namespace ats::fit::detail {

inline constexpr int kMaxOrder = 5;
enum ParamId : int {
  kB0 = 0,   // β_0..β_5 → 0..5
  kK1 = 6,
  kS1 = 7,   // σ_1..σ_5 → 7..11
  kK2 = 12,
  kDeltaO = 13,
  kDeltaP = 14,
  kH = 15,
  kC = 16,
  kTau = 17,
  kNumParams = 18
};
inline constexpr int b_id(int k) { return kB0 + k; }
inline constexpr int s_id(int k) { return kS1 + k - 1; }

inline std::string param_name(int id) {
  if (id >= kB0 && id <= kB0 + kMaxOrder) return "b" + std::to_string(id - kB0);
  if (id >= kS1 && id < kS1 + kMaxOrder) return "s" + std::to_string(id - kS1 + 1);
  switch (id) {
    case kK1: return "K1_ref";
    case kK2: return "K2";
    case kDeltaO: return "delta_o";
    case kDeltaP: return "delta_p";
    case kH: return "h";
    case kC: return "c";
    case kTau: return "tau";
    default: return "?";
  }
}

/// Which coefficient to declare undetermined first when several share a null direction.
inline int drop_priority(int id) {
  if (id >= kS1 && id < kS1 + kMaxOrder) return 50 + (id - kS1);
  if (id > kB0 && id <= kB0 + kMaxOrder) return 30 + id;
  switch (id) {
    case kC: return 100;
    case kH: return 90;
    case kTau: return 80;
    case kDeltaP: return 70;
    case kDeltaO: return 69;
    case kK2: return 60;
    case kK1: return 10;
    default: return 0;  // b0
  }
}

using ParamVector = std::array<double, kNumParams>;

}  // namespace ats::fit::detail
