// modbus_chamber.hpp — the Chamber driver for Modbus controllers (RTU or TCP,
// one implementation on libmodbus), driven by a RegisterMap data file.
//
// The driver is non-copyable (it owns a libmodbus context) and not
// thread-safe: use it from one thread. It never changes its own lifecycle:
// start()/stop() only happen when the caller asks.
#pragma once

#include "ats/thermal/chamber.hpp"
#include "ats/thermal/link_config.hpp"
#include "ats/thermal/modbus_link.hpp"
#include "ats/thermal/error.hpp"
#include "ats/thermal/register_map.hpp"

#include <cstdint>
#include <memory>
#include <utility>

namespace ats::thermal {

/// A contiguous run of registers of one type read in one transaction.
struct ReadBlock {
  RegisterType type = RegisterType::holding;
  int address = 0;
  int count = 0;
  std::vector<const RegisterSpec*> vars;  ///< variables inside, pointing into the map
  std::string names;                      ///< "pv,setpoint" — for error messages
};

/// Group a map's variables into as few read transactions as possible:
/// variables of the same register type whose registers are adjacent (no gap:
/// a gap could be an address the controller refuses) join one block of at
/// most 125 registers.
std::vector<ReadBlock> plan_reads(const RegisterMap& map);

/// Decode the reply to one read: `words` are the block.count registers libmodbus
/// returned for `block` (one of plan_reads(map)), in address order. Fills the
/// ChamberReading fields of the variables in the block (register_map_codec.hpp:
/// value = raw · scale, then to °C): pv → air_temp_c, setpoint → setpoint_c,
/// product_temp → product_temp_c (and has_product_temp), run → running (raw ==
/// run_value) and mode (the raw value, named), alarm → alarm_bits; ramp_rate is read along but not reported.
/// Pure: any 16-bit words are accepted (what a device says is checked by the caller).
void decode_block(const RegisterMap& map, const ReadBlock& block, const std::uint16_t* words, ChamberReading& out);

class ModbusChamber final : public Chamber {
 public:
  /// Stores map and link settings; no I/O (see make_modbus_chamber).
  ModbusChamber(const ModbusEndpoint& endpoint, RegisterMap map, const LinkConfig& link);

  /// Open the link (see ModbusLink::connect).
  [[nodiscard]] Status connect() { return link_.connect(); }

  [[nodiscard]] Result<ChamberReading> read() override;
  [[nodiscard]] Status write_setpoint_c(double setpoint_c) override;
  /// Reads only the setpoint register (one transaction).
  [[nodiscard]] Result<double> read_setpoint_c() override;
  /// One raw step of the setpoint encoding (scale, in °C), or two float32 ulps at that magnitude.
  double setpoint_resolution_c(double setpoint_c) const override;
  bool has_ramp_rate() const override;
  [[nodiscard]] Status write_ramp_rate_c_per_min(double rate_c_per_min) override;
  [[nodiscard]] Status start() override;
  [[nodiscard]] Status stop() override;
  /// The map's run.remote_restore.
  bool may_restore_mode() const override { return map_.run.remote_restore; }
  /// From the raw words of the last PV / SP read: a 32-bit value that decodes
  /// to a plausible temperature with the other word order while the map's
  /// order gives an implausible or near-zero one names the word order (and
  /// the setting to change); else "".
  std::string explain_implausible_reading() const override;
  std::string endpoint() const override { return link_.endpoint().to_string(); }

  const RegisterMap& map() const { return map_; }
  const LinkStats& link_stats() const { return link_.stats(); }

 private:
  [[nodiscard]] Status write_value(const RegisterSpec& spec, double canonical_value);
  [[nodiscard]] Status write_run(std::int64_t raw);

  RegisterMap map_;
  ModbusLink link_;
  std::vector<ReadBlock> blocks_;
  std::uint16_t pv_words_[2] = {0, 0};  ///< raw words of the last PV read (for explain_implausible_reading)
  std::uint16_t sp_words_[2] = {0, 0};  ///< raw words of the last SP read
  bool have_words_ = false;
};

/// Validate endpoint, map and link configuration, create the driver, connect
/// it and check the map against the controller (check_chamber_at_connect:
/// plausible PV/SP, then a test write of the setpoint it already holds).
/// Fatal on configuration errors (bad unit id, LinkConfig field, missing
/// serial device, a map that does not match the controller — the message
/// names the likely cause, e.g. the word order); retryable when the TCP peer
/// is not reachable yet. On success the chamber is connected and holds the
/// setpoint it held before; nothing else has been written to it.
[[nodiscard]] Result<std::unique_ptr<Chamber>> make_modbus_chamber(const ModbusEndpoint& endpoint, const RegisterMap& map,
                                                                   const LinkConfig& link);

}  // namespace ats::thermal
