// modbus_link.hpp — one libmodbus client context (RTU or TCP) with the
// explicit retry policy of LinkConfig, translating every libmodbus failure
// into an ats::thermal::Error at the line that called libmodbus.
//
// A ModbusLink owns a modbus_t: it is not copyable (one context = one
// connection) and must not be used from two threads at once (libmodbus
// contexts are not thread-safe). Use one link per thread.
#pragma once

#include "ats/thermal/link_config.hpp"
#include "ats/thermal/error.hpp"
#include "ats/thermal/register_map.hpp"

#include <cstdint>
#include <string>
#include <string_view>

typedef struct _modbus modbus_t;  // NOLINT: libmodbus's own opaque type

namespace ats::thermal {

/// retryable or fatal, for an errno left by a failed libmodbus call:
///   retryable: ETIMEDOUT, EMBBADCRC, EMBBADDATA, EMBBADEXC, EMBUNKEXC, EMBBADSLAVE,
///              EMBXSBUSY, EMBXACK, EMBXGPATH, EMBXGTAR, ECONNRESET, ECONNREFUSED,
///              EPIPE, ENOTCONN, EBADF, EIO, EINTR, EAGAIN
///   fatal:     everything else, in particular EMBXILFUN, EMBXILADD, EMBXILVAL,
///              EMBXSFAIL, EMBXNACK, EMBXMEMPAR, EMBMDATA, EINVAL, ENOENT (no such device)
OutcomeKind classify_modbus_errno(int errnum);

/// True for errnos after which the connection is closed and reopened before a retry.
bool is_connection_errno(int errnum);

/// Counters of a link since construction.
struct LinkStats {
  long transactions = 0;  ///< transactions asked for
  long attempts = 0;      ///< libmodbus calls made (>= transactions that reached the wire)
  long failures = 0;      ///< transactions that finally failed
  long reconnects = 0;    ///< connection re-opened after a connection error
};

class ModbusLink {
 public:
  /// Stores the configuration; no I/O. Call connect() before transactions
  /// (or let the first transaction connect).
  ModbusLink(ModbusEndpoint endpoint, LinkConfig config);
  ~ModbusLink();
  ModbusLink(const ModbusLink&) = delete;             // owns a libmodbus context
  ModbusLink& operator=(const ModbusLink&) = delete;  // owns a libmodbus context

  /// Create the libmodbus context, apply timeouts and unit id, open the
  /// connection (TCP connect / open + configure the serial device).
  /// Fatal on invalid configuration or a missing device; retryable when the
  /// TCP peer refuses or does not answer. Calling it when connected is a no-op.
  [[nodiscard]] Status connect();
  /// Close the connection and free the context (idempotent).
  void close();
  bool connected() const { return ctx_ != nullptr; }

  /// Read `count` (1..125) registers starting at `address` into `dest`.
  /// `what` names the variable(s) for messages (e.g. "pv"). Performs up to
  /// retries + 1 attempts (see LinkConfig). The error message reads
  /// "<op> <type> <first>..<last> (<what>) at <endpoint>: <modbus_strerror> [<n> attempts]".
  [[nodiscard]] Status read_registers(RegisterType type, int address, int count, std::uint16_t* dest,
                                      std::string_view what);
  /// Write `count` (1..123) holding registers: FC06 when count == 1, FC16 otherwise.
  [[nodiscard]] Status write_registers(int address, int count, const std::uint16_t* src, std::string_view what);

  const ModbusEndpoint& endpoint() const { return endpoint_; }
  const LinkConfig& config() const { return config_; }
  const LinkStats& stats() const { return stats_; }

 private:
  template <class Op>
  [[nodiscard]] Status transact(std::string_view op, RegisterType type, int address, int count,
                                std::string_view what, Op&& attempt);

  ModbusEndpoint endpoint_;
  LinkConfig config_;
  modbus_t* ctx_ = nullptr;
  LinkStats stats_;
};

}  // namespace ats::thermal
