// modbus_chamber.cpp — Chamber over Modbus, driven by a RegisterMap.
#include "ats/thermal/modbus_chamber.hpp"

#include "ats/thermal/chamber_check.hpp"
#include "ats/thermal/register_map_codec.hpp"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstring>
#include <vector>

namespace ats::thermal {

namespace {

std::string mode_text(const RunControl& run, std::int64_t raw) {
  if (raw == run.run_value) return std::to_string(raw) + " (run value)";
  if (raw == run.stop_value) return std::to_string(raw) + " (stop value)";
  return std::to_string(raw) + " (neither run value " + std::to_string(run.run_value) + " nor stop value " +
         std::to_string(run.stop_value) + ")";
}

const char* order_name(WordOrder o) { return o == WordOrder::big ? "\"big\" (ABCD, high word first)" : "\"little\" (CDAB, low word first)"; }

/// For a 32-bit variable: the other word order's decoding when it is a plausible
/// temperature while the map's is implausible or near zero; else "".
std::string other_order_explanation(const RegisterSpec& spec, const std::uint16_t* w) {
  if (spec.word_count() != 2) return {};
  const double as_map = decode_value(spec, w);
  RegisterSpec other = spec;
  other.word_order = spec.word_order == WordOrder::big ? WordOrder::little : WordOrder::big;
  const double as_other = decode_value(other, w);
  const bool map_bad = !plausible_temp_c(as_map) || (as_map != 0.0 && std::abs(as_map) < 1e-3);
  if (!map_bad || !plausible_temp_c(as_other) || (as_other != 0.0 && std::abs(as_other) < 1e-3)) return {};
  char b[320];
  std::snprintf(b, sizeof b,
                "word order: %s words %04X %04X decode to %+.6g °C with the map's word_order %s but to %+.2f °C "
                "with word_order %s; set word_order in the map to what the controller sends (on a Watlow F4T: its "
                "Modbus Word Order setting, Low-High = \"little\", High-Low = \"big\")",
                spec.name.c_str(), w[0], w[1], as_map, order_name(spec.word_order), as_other,
                order_name(other.word_order));
  return b;
}
}  // namespace

std::vector<ReadBlock> plan_reads(const RegisterMap& map) {
  auto regs = map.registers();
  std::sort(regs.begin(), regs.end(), [](const RegisterSpec* a, const RegisterSpec* b) {
    if (a->type != b->type) return a->type < b->type;
    return a->address < b->address;
  });
  std::vector<ReadBlock> blocks;
  for (const RegisterSpec* r : regs) {
    if (!blocks.empty()) {
      ReadBlock& b = blocks.back();
      if (b.type == r->type && b.address + b.count == r->address &&
          b.count + r->word_count() <= kModbusMaxReadCount) {
        b.count += r->word_count();
        b.vars.push_back(r);
        b.names += "," + r->name;
        continue;
      }
    }
    blocks.push_back(ReadBlock{r->type, r->address, r->word_count(), {r}, r->name});
  }
  return blocks;
}

ModbusChamber::ModbusChamber(const ModbusEndpoint& endpoint, RegisterMap map, const LinkConfig& link)
    : map_(std::move(map)), link_(endpoint, link) {
  blocks_ = plan_reads(map_);
}

void decode_block(const RegisterMap& map, const ReadBlock& block, const std::uint16_t* words, ChamberReading& out) {
  for (const RegisterSpec* v : block.vars) {
    const std::uint16_t* w = words + (v->address - block.address);
    if (v == &map.pv) {
      out.air_temp_c = decode_value(*v, w);
    } else if (v == &map.setpoint) {
      out.setpoint_c = decode_value(*v, w);
    } else if (map.product_temp && v == &*map.product_temp) {
      out.product_temp_c = decode_value(*v, w);
      out.has_product_temp = true;
    } else if (v == &map.run.reg) {
      const std::int64_t raw = decode_raw(*v, w);
      out.running = raw == map.run.run_value;
      out.mode = mode_text(map.run, raw);
    } else if (map.alarm && v == &*map.alarm) {
      out.alarm_bits = static_cast<std::uint32_t>(decode_raw(*v, w));
    }
    // ramp_rate is read along when adjacent, but not part of ChamberReading.
  }
}

Result<ChamberReading> ModbusChamber::read() {
  ChamberReading out;
  std::uint16_t words[kModbusMaxReadCount];
  for (const ReadBlock& b : blocks_) {
    if (auto st = link_.read_registers(b.type, b.address, b.count, words, b.names); !st)
      return std::unexpected(st.error());
    decode_block(map_, b, words, out);
    for (const RegisterSpec* v : b.vars) {  // the raw words, for the word-order explanation
      const std::uint16_t* w = words + (v->address - b.address);
      const auto bytes = sizeof(std::uint16_t) * static_cast<std::size_t>(v->word_count());
      if (v == &map_.pv) std::memcpy(pv_words_, w, bytes);
      if (v == &map_.setpoint) std::memcpy(sp_words_, w, bytes);
    }
  }
  have_words_ = true;
  return out;
}

Result<double> ModbusChamber::read_setpoint_c() {
  const RegisterSpec& sp = map_.setpoint;
  std::uint16_t w[2] = {0, 0};
  if (auto st = link_.read_registers(sp.type, sp.address, sp.word_count(), w, "setpoint read-back"); !st)
    return std::unexpected(st.error());
  std::memcpy(sp_words_, w, sizeof w);
  return decode_value(sp, w);
}

// One raw step: scale in register units → °C (degF: × 5/9). float32: 2 ulps of
// the raw value at this magnitude (what the float can hold), times the scale.
double ModbusChamber::setpoint_resolution_c(double setpoint_c) const {
  const RegisterSpec& sp = map_.setpoint;
  double step_units = sp.scale;
  if (sp.encoding == Encoding::float32) {
    const auto raw = static_cast<float>(from_canonical(sp.units, setpoint_c) / sp.scale);
    const float up = std::nextafter(std::fabs(raw), INFINITY);
    step_units = 2.0 * static_cast<double>(up - std::fabs(raw)) * sp.scale;
  }
  return sp.units == Units::deg_f ? step_units * 5.0 / 9.0 : step_units;
}

std::string ModbusChamber::explain_implausible_reading() const {
  if (!have_words_) return {};
  std::string e = other_order_explanation(map_.pv, pv_words_);
  if (e.empty()) e = other_order_explanation(map_.setpoint, sp_words_);
  return e;
}

Status ModbusChamber::write_value(const RegisterSpec& spec, double canonical_value) {
  auto words = encode_value(spec, canonical_value);
  if (!words) return fatal(words.error().message + " at " + endpoint());
  const auto& w = words.value();
  return link_.write_registers(spec.address, static_cast<int>(w.size()), w.data(), spec.name);
}

Status ModbusChamber::write_setpoint_c(double setpoint_c) { return write_value(map_.setpoint, setpoint_c); }

bool ModbusChamber::has_ramp_rate() const { return map_.ramp_rate.has_value(); }

Status ModbusChamber::write_ramp_rate_c_per_min(double rate_c_per_min) {
  if (!map_.ramp_rate)
    return fatal("register map " + map_.name + " (" + map_.model +
                     ") has no ramp_rate register at " + endpoint());
  return write_value(*map_.ramp_rate, rate_c_per_min);
}

Status ModbusChamber::write_run(std::int64_t raw) {
  auto words = encode_raw(map_.run.reg, raw);
  if (!words) return fatal(words.error().message + " at " + endpoint());
  const auto& w = words.value();
  return link_.write_registers(map_.run.reg.address, static_cast<int>(w.size()), w.data(), "run");
}

Status ModbusChamber::start() { return write_run(map_.run.run_value); }
Status ModbusChamber::stop() { return write_run(map_.run.stop_value); }

Result<std::unique_ptr<Chamber>> make_modbus_chamber(const ModbusEndpoint& endpoint, const RegisterMap& map,
                                                     const LinkConfig& link) {
  if (auto st = validate(link); !st)
    return fatal(endpoint.to_string() + ": " + st.error().message);
  auto chamber = std::make_unique<ModbusChamber>(endpoint, map, link);
  if (auto st = chamber->connect(); !st) return std::unexpected(st.error());
  if (auto st = check_chamber_at_connect(*chamber); !st) {
    const Error& e = st.error();
    if (e.kind == OutcomeKind::retryable) return std::unexpected(e);
    return fatal(e.message + " (register map " + (map.file.empty() ? map.name : map.file) + ")");
  }
  return std::unique_ptr<Chamber>(std::move(chamber));
}

}  // namespace ats::thermal
