// modbus_chamber.cpp — Chamber over Modbus, driven by a RegisterMap.
#include "ats/thermal/modbus_chamber.hpp"

#include "ats/thermal/register_map_codec.hpp"

#include <algorithm>
#include <cstdint>
#include <vector>

namespace ats::thermal {

namespace {
constexpr int kMaxReadCount = 125;  // Modbus limit for FC 03/04
}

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
          b.count + r->word_count() <= kMaxReadCount) {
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
      out.running = decode_raw(*v, w) == map.run.run_value;
    } else if (map.alarm && v == &*map.alarm) {
      out.alarm_bits = static_cast<std::uint32_t>(decode_raw(*v, w));
    }
    // ramp_rate is read along when adjacent, but not part of ChamberReading.
  }
}

Result<ChamberReading> ModbusChamber::read() {
  ChamberReading out;
  std::uint16_t words[kMaxReadCount];
  for (const ReadBlock& b : blocks_) {
    if (auto st = link_.read_registers(b.type, b.address, b.count, words, b.names); !st)
      return std::unexpected(st.error());
    decode_block(map_, b, words, out);
  }
  return out;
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
  return std::unique_ptr<Chamber>(std::move(chamber));
}

}  // namespace ats::thermal
