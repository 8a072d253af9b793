// term_plan.cpp — the fit's term plan before solving (term_plan.hpp).
#include "term_plan.hpp"

namespace ats::fit::detail {

TermPlan initial_term_plan(const DataChecks& chk, const FitOptions& opt, bool device_sensor) {
  TermPlan st;
  for (int k = 0; k <= kMaxOrder; ++k) st.set(b_id(k), TermStatus::estimated);
  st.set(kK1, chk.sf ? TermStatus::estimated : TermStatus::undetermined, chk.sf_why);
  for (int k = 1; k <= kMaxOrder; ++k)
    st.set(s_id(k), chk.sf ? TermStatus::estimated : TermStatus::undetermined, chk.sf_why);
  if (!chk.temp_span)
    for (int k = 1; k <= kMaxOrder; ++k) {
      st.set(b_id(k), TermStatus::undetermined, chk.span_why);
      if (chk.sf) st.set(s_id(k), TermStatus::undetermined, chk.span_why);
    }
  auto extra = [&](int id, bool enabled, bool ok, const std::string& why) {
    if (!enabled) st.set(id, TermStatus::not_modelled, "switched off in the options");
    else st.set(id, ok ? TermStatus::estimated : TermStatus::undetermined, ok ? "" : why);
  };
  extra(kK2, opt.k2_and_misalignment, chk.k2, chk.k2_why);
  extra(kDeltaO, opt.k2_and_misalignment, chk.delta_o, chk.delta_o_why);
  extra(kDeltaP, opt.k2_and_misalignment, chk.delta_p, chk.delta_p_why);
  extra(kH, opt.hysteresis, chk.hyst, chk.hyst_why);
  extra(kC, opt.hysteresis_rate_term, chk.hyst, chk.hyst_why);
  if (device_sensor) st.set(kTau, TermStatus::not_modelled, "device sensor read: its temperature is used");
  else if (opt.lag == LagMode::off) st.set(kTau, TermStatus::not_modelled, "lag switched off: case temperature used");
  else if (opt.lag == LagMode::fixed) st.set(kTau, TermStatus::not_modelled, "fixed by the options");
  else st.set(kTau, chk.tau ? TermStatus::estimated : TermStatus::undetermined, chk.tau_why);
  return st;
}

}  // namespace ats::fit::detail
