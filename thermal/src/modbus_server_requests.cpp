// modbus_server_requests.cpp — one Modbus request → checks, model reads/writes, verdict.
#include "modbus_server_impl.hpp"

#include "ats/thermal/register_map_codec.hpp"
#include "ats/thermal/sim_control.hpp"

#include <algorithm>
#include <cmath>

namespace ats::thermal {

namespace {
constexpr int kAddressSpace = 65536;
constexpr int kMaxWriteCount = 123;
constexpr int kMaxSilentS = 3600;

bool control_writable(int a) {
  namespace sc = sim_control;
  return a == sc::kAdvanceMs || a == sc::kAdvanceMs + 1 || a == sc::kMode || a == sc::kTimeScale ||
         a == sc::kDropPercent || a == sc::kCorruptPercent || a == sc::kSilentForS ||
         a == sc::kAlarmBits || a == sc::kSilentUntilSimMs || a == sc::kSilentUntilSimMs + 1 ||
         a == sc::kWordOrderSwapped || a == sc::kPanel;
}

/// The two-register (uint32) values of the block: written only whole.
bool control_u32_word(int a) {
  namespace sc = sim_control;
  return a == sc::kAdvanceMs || a == sc::kAdvanceMs + 1 || a == sc::kSilentUntilSimMs ||
         a == sc::kSilentUntilSimMs + 1;
}
bool control_u32_start(int a) { return a == sim_control::kAdvanceMs || a == sim_control::kSilentUntilSimMs; }
}  // namespace

ChamberModbusServer::Impl::Impl(SimulatedController& m, RegisterMap rm, ModbusServerConfig c)
    : model(m), map(std::move(rm)), config(std::move(c)), actual(config.endpoint),
      holding_owner(kAddressSpace, -1), input_owner(kAddressSpace, -1), mode(config.time_mode),
      time_scale(config.time_scale), rng(config.fault_seed) {
  vars = map.registers();
  for (size_t i = 0; i < vars.size(); ++i) {
    auto& owner = vars[i]->type == RegisterType::holding ? holding_owner : input_owner;
    for (int k = 0; k < vars[i]->word_count(); ++k) owner[vars[i]->address + k] = static_cast<int>(i);
  }
  mapping = modbus_mapping_new(0, 0, kAddressSpace, kAddressSpace);
}

ChamberModbusServer::Impl::~Impl() {
  if (mapping) modbus_mapping_free(mapping);
}

// Sub-stepped advance: the model sees steps of at most max_step_s.
void ChamberModbusServer::Impl::advance(double dt_s) {
  while (dt_s > 0.0) {
    const double step = std::min(dt_s, config.max_step_s);
    model.advance_s(step);
    dt_s -= step;
  }
}

RegisterSpec ChamberModbusServer::Impl::as_served(const RegisterSpec& spec) const {
  RegisterSpec s = spec;
  if (word_order_swapped && s.word_count() == 2)
    s.word_order = s.word_order == WordOrder::big ? WordOrder::little : WordOrder::big;
  return s;
}

void ChamberModbusServer::Impl::set_panel(int p) {
  panel = p;
  if (p != sim_control::kPanelNormal) model.set_running(false);  // switched Off at the panel
}

void ChamberModbusServer::Impl::refresh() {
  auto put = [&](const RegisterSpec& spec, const Result<std::vector<std::uint16_t>>& w) {
    if (!w) return;  // value the encoding cannot show: keep the last words
    auto* tab = spec.type == RegisterType::holding ? mapping->tab_registers : mapping->tab_input_registers;
    for (size_t k = 0; k < w.value().size(); ++k) tab[spec.address + k] = w.value()[k];
  };
  put(map.pv, encode_value(as_served(map.pv), model.air_temp_c()));
  put(map.setpoint, encode_value(as_served(map.setpoint), model.setpoint_c()));
  if (map.product_temp) put(*map.product_temp, encode_value(as_served(*map.product_temp), model.product_temp_c()));
  if (map.ramp_rate) put(*map.ramp_rate, encode_value(as_served(*map.ramp_rate), model.ramp_rate_c_per_min()));
  put(map.run.reg, encode_raw(as_served(map.run.reg), model.running() ? map.run.run_value : map.run.stop_value));
  if (map.alarm) {
    std::int64_t bits = model.alarm_bits();
    if (map.alarm->word_count() == 1) bits &= 0xFFFF;
    if (map.alarm->encoding == Encoding::int16) bits = static_cast<std::int16_t>(bits);
    if (map.alarm->encoding == Encoding::int32) bits = static_cast<std::int32_t>(bits);
    put(*map.alarm, encode_raw(as_served(*map.alarm), bits));
  }
  namespace sc = sim_control;
  std::uint16_t* hr = mapping->tab_registers;
  hr[sc::kAdvanceMs] = 0;
  hr[sc::kAdvanceMs + 1] = 0;
  const auto ms = static_cast<std::uint64_t>(std::llround(std::max(0.0, model.sim_time_s()) * 1000.0));
  split_u32(static_cast<std::uint32_t>(ms & 0xFFFFFFFFu), WordOrder::big, hr + sc::kSimTimeMs);
  hr[sc::kMode] = mode == SimTimeMode::scaled ? sc::kModeScaled : sc::kModeStepped;
  hr[sc::kTimeScale] = static_cast<std::uint16_t>(std::clamp(std::lround(time_scale), 1L, 65535L));
  hr[sc::kDropPercent] = static_cast<std::uint16_t>(std::lround(drop_percent));
  hr[sc::kCorruptPercent] = static_cast<std::uint16_t>(std::lround(corrupt_percent));
  const auto left = std::chrono::duration<double>(silent_until - WallClock::now()).count();
  hr[sc::kSilentForS] = static_cast<std::uint16_t>(left > 0 ? std::ceil(left) : 0);
  hr[sc::kAlarmBits] = static_cast<std::uint16_t>(model.alarm_bits() & 0xFFFFu);
  hr[sc::kBlockVersion] = sc::kVersion;
  const double until_s = sim_silent() ? silent_until_sim_s : 0.0;
  split_u32(static_cast<std::uint32_t>(std::llround(until_s * 1000.0) & 0xFFFFFFFF), WordOrder::big,
            hr + sc::kSilentUntilSimMs);
  hr[sc::kWordOrderSwapped] = word_order_swapped ? 1 : 0;
  hr[sc::kPanel] = static_cast<std::uint16_t>(panel);
}

int ChamberModbusServer::Impl::check_read(RegisterType type, int address, int count) const {
  if (count < 1 || count > kModbusMaxReadCount) return MODBUS_EXCEPTION_ILLEGAL_DATA_VALUE;
  if (address + count > kAddressSpace) return MODBUS_EXCEPTION_ILLEGAL_DATA_ADDRESS;
  const auto& owner = type == RegisterType::holding ? holding_owner : input_owner;
  for (int a = address; a < address + count; ++a) {
    const bool control = type == RegisterType::holding && sim_control::contains(a);
    if (owner[a] < 0 && !control) return MODBUS_EXCEPTION_ILLEGAL_DATA_ADDRESS;
  }
  return 0;
}

int ChamberModbusServer::Impl::apply_var(const RegisterSpec& spec, const std::uint16_t* w) {
  const RegisterSpec served = as_served(spec);
  if (&spec == &map.run.reg) {
    const auto raw = decode_raw(served, w);
    if (raw != map.run.run_value && raw != map.run.stop_value) return MODBUS_EXCEPTION_ILLEGAL_DATA_VALUE;
    if (panel == sim_control::kPanelOffLocked) return 0;  // panel lock: acknowledged, ignored
    model.set_running(raw == map.run.run_value);
    return 0;
  }
  if (map.alarm && &spec == &*map.alarm) {
    model.set_alarm_bits(static_cast<std::uint32_t>(decode_raw(served, w)));
    return 0;
  }
  const double v = decode_value(served, w);
  if (!std::isfinite(v)) return MODBUS_EXCEPTION_ILLEGAL_DATA_VALUE;
  if (&spec == &map.setpoint) {
    model.set_setpoint_c(v);
  } else if (map.ramp_rate && &spec == &*map.ramp_rate) {
    if (v < 0.0) return MODBUS_EXCEPTION_ILLEGAL_DATA_VALUE;
    model.set_ramp_rate_c_per_min(v);
  } else {
    return MODBUS_EXCEPTION_ILLEGAL_DATA_ADDRESS;  // read-only variable (checked before; defensive)
  }
  return 0;
}

int ChamberModbusServer::Impl::apply_control(int a, const std::uint16_t* w) {
  namespace sc = sim_control;
  const int v = w[0];
  switch (a) {
    case sc::kAdvanceMs: advance(join_u32(w, WordOrder::big) / 1000.0); return 0;
    case sc::kMode:
      if (v != sc::kModeStepped && v != sc::kModeScaled) return MODBUS_EXCEPTION_ILLEGAL_DATA_VALUE;
      mode = v == sc::kModeScaled ? SimTimeMode::scaled : SimTimeMode::stepped;
      last_tick = WallClock::now();
      return 0;
    case sc::kTimeScale:
      if (v < 1) return MODBUS_EXCEPTION_ILLEGAL_DATA_VALUE;
      time_scale = v;
      return 0;
    case sc::kDropPercent:
    case sc::kCorruptPercent:
      if (v > 100) return MODBUS_EXCEPTION_ILLEGAL_DATA_VALUE;
      (a == sc::kDropPercent ? drop_percent : corrupt_percent) = v;
      return 0;
    case sc::kSilentForS:
      if (v > kMaxSilentS) return MODBUS_EXCEPTION_ILLEGAL_DATA_VALUE;
      silent_until = WallClock::now() + std::chrono::seconds(v);
      return 0;
    case sc::kSilentUntilSimMs: {
      const double until_s = join_u32(w, WordOrder::big) / 1000.0;
      silent_until_sim_s = until_s > model.sim_time_s() ? until_s : 0.0;
      return 0;
    }
    case sc::kAlarmBits: model.set_alarm_bits((model.alarm_bits() & 0xFFFF0000u) | static_cast<std::uint32_t>(v)); return 0;
    case sc::kWordOrderSwapped:
      if (v > 1) return MODBUS_EXCEPTION_ILLEGAL_DATA_VALUE;
      word_order_swapped = v == 1;
      return 0;
    case sc::kPanel:
      if (v > sc::kPanelOffLocked) return MODBUS_EXCEPTION_ILLEGAL_DATA_VALUE;
      set_panel(v);
      return 0;
    default: return MODBUS_EXCEPTION_ILLEGAL_DATA_ADDRESS;
  }
}

// First pass: every register must be writable and every 32-bit variable
// touched fully covered, else nothing is applied. Second pass: variables are
// applied in address order; a refused value (ILLEGAL DATA VALUE) stops the
// write there (Modbus has no partial-success reply).
int ChamberModbusServer::Impl::write_holding(int address, const std::vector<std::uint16_t>& values) {
  const int count = static_cast<int>(values.size());
  if (address + count > kAddressSpace) return MODBUS_EXCEPTION_ILLEGAL_DATA_ADDRESS;
  for (int a = address; a < address + count; ++a) {
    if (sim_control::contains(a)) {
      if (!control_writable(a)) return MODBUS_EXCEPTION_ILLEGAL_DATA_ADDRESS;
      if (control_u32_word(a)) {
        const int first = control_u32_start(a) ? a : a - 1;
        if (address > first || address + count < first + 2)
          return MODBUS_EXCEPTION_ILLEGAL_DATA_ADDRESS;  // half of a 32-bit value
      }
      continue;
    }
    const int o = holding_owner[a];
    if (o < 0 || vars[o]->access != Access::read_write) return MODBUS_EXCEPTION_ILLEGAL_DATA_ADDRESS;
    const auto& s = *vars[o];
    if (s.address < address || s.address + s.word_count() > address + count)
      return MODBUS_EXCEPTION_ILLEGAL_DATA_ADDRESS;  // half of a 32-bit value
  }
  for (int a = address; a < address + count;) {
    const std::uint16_t* w = values.data() + (a - address);
    int rc = 0;
    int step = 1;
    if (sim_control::contains(a)) {
      rc = apply_control(a, w);
      step = control_u32_start(a) ? 2 : 1;
    } else {
      const auto& s = *vars[holding_owner[a]];
      rc = apply_var(s, w);
      step = s.word_count();
    }
    if (rc != 0) return rc;
    a += step;
  }
  return 0;
}

bool ChamberModbusServer::Impl::addresses_control_block(const std::uint8_t* req, int len) const {
  if (len < header_length + 3) return false;  // too short to carry an address: not the control block
  return sim_control::contains((req[header_length + 1] << 8) | req[header_length + 2]);
}

Verdict ChamberModbusServer::Impl::process(const std::uint8_t* req, int len) {
  Verdict v;
  const int h = header_length;
  auto u16 = [&](int off) { return (req[h + off] << 8) | req[h + off + 1]; };
  const int fc = req[h];
  const bool known = fc == MODBUS_FC_READ_HOLDING_REGISTERS || fc == MODBUS_FC_READ_INPUT_REGISTERS ||
                     fc == MODBUS_FC_WRITE_SINGLE_REGISTER || fc == MODBUS_FC_WRITE_MULTIPLE_REGISTERS;
  if (!known) {
    v.exception_code = MODBUS_EXCEPTION_ILLEGAL_FUNCTION;
    return v;
  }
  if (len < h + 5) {
    v.exception_code = MODBUS_EXCEPTION_ILLEGAL_DATA_VALUE;
    return v;
  }
  const int address = u16(1);
  v.control_block = sim_control::contains(address);
  switch (fc) {
    case MODBUS_FC_READ_HOLDING_REGISTERS:
    case MODBUS_FC_READ_INPUT_REGISTERS: {
      const auto type = fc == MODBUS_FC_READ_HOLDING_REGISTERS ? RegisterType::holding : RegisterType::input;
      v.is_read = true;
      v.exception_code = check_read(type, address, u16(3));
      if (v.exception_code == 0) refresh();
      return v;
    }
    case MODBUS_FC_WRITE_SINGLE_REGISTER:
      v.exception_code = write_holding(address, {static_cast<std::uint16_t>(u16(3))});
      return v;
    case MODBUS_FC_WRITE_MULTIPLE_REGISTERS: {
      const int count = u16(3);
      const int bytes = len >= h + 6 ? req[h + 5] : -1;
      if (count < 1 || count > kMaxWriteCount || bytes != 2 * count || len < h + 6 + bytes) {
        v.exception_code = MODBUS_EXCEPTION_ILLEGAL_DATA_VALUE;
        return v;
      }
      std::vector<std::uint16_t> values(static_cast<size_t>(count));
      for (int k = 0; k < count; ++k) values[k] = static_cast<std::uint16_t>(u16(6 + 2 * k));
      v.exception_code = write_holding(address, values);
      return v;
    }
    default:
      v.exception_code = MODBUS_EXCEPTION_ILLEGAL_FUNCTION;
      return v;
  }
}

}  // namespace ats::thermal
