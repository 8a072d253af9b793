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
#include "ats/thermal/outcome.hpp"
#include "ats/thermal/register_map.hpp"

#include <memory>
#include <optional>
#include <utility>

namespace ats::thermal {

/// A move-only value or an Error (Result<T> hands out const references only,
/// which cannot release a unique_ptr).
template <class T>
class [[nodiscard]] OwnedResult {
 public:
  OwnedResult(std::unique_ptr<T> v) : value_(std::move(v)) {}  // NOLINT
  OwnedResult(Error e) : error_(std::move(e)) {}               // NOLINT
  bool is_ok() const { return value_ != nullptr; }
  explicit operator bool() const { return is_ok(); }
  OutcomeKind kind() const { return value_ ? OutcomeKind::ok : error_->kind; }
  const Error& error() const {
    if (!error_) throw std::logic_error("OwnedResult::error() on a value");
    return *error_;
  }
  /// Release the value; a programmer error (throws) on an error or a second call.
  std::unique_ptr<T> take() {
    if (!value_) throw std::logic_error("OwnedResult::take() without a value");
    return std::move(value_);
  }

 private:
  std::unique_ptr<T> value_;
  std::optional<Error> error_;
};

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

class ModbusChamber final : public Chamber {
 public:
  /// Stores map and link settings; no I/O (see make_modbus_chamber).
  ModbusChamber(const ModbusEndpoint& endpoint, RegisterMap map, const LinkConfig& link);

  /// Open the link (see ModbusLink::connect).
  Status connect() { return link_.connect(); }

  Result<ChamberReading> read() override;
  Status write_setpoint_c(double setpoint_c) override;
  bool has_ramp_rate() const override;
  Status write_ramp_rate_c_per_min(double rate_c_per_min) override;
  Status start() override;
  Status stop() override;
  std::string endpoint() const override { return link_.endpoint().to_string(); }

  const RegisterMap& map() const { return map_; }
  const LinkStats& link_stats() const { return link_.stats(); }

 private:
  Status write_value(const RegisterSpec& spec, double canonical_value);
  Status write_run(std::int64_t raw);

  RegisterMap map_;
  ModbusLink link_;
  std::vector<ReadBlock> blocks_;
};

/// Validate endpoint, map and link configuration, create the driver and
/// connect it. Fatal on configuration errors (bad unit id, LinkConfig field,
/// missing serial device); retryable when the TCP peer is not reachable yet.
/// On success the chamber is connected; nothing has been written to it.
OwnedResult<Chamber> make_modbus_chamber(const ModbusEndpoint& endpoint, const RegisterMap& map,
                                         const LinkConfig& link);

}  // namespace ats::thermal
