// modbus_link.cpp — libmodbus client context with the explicit retry policy of LinkConfig.
#include "ats/thermal/modbus_link.hpp"

#include <modbus/modbus.h>

#include <cerrno>
#include <chrono>
#include <sstream>
#include <thread>

namespace ats::thermal {

OutcomeKind classify_modbus_errno(int e) {
  switch (e) {
    case ETIMEDOUT:
    case EMBBADCRC:
    case EMBBADDATA:
    case EMBBADEXC:
    case EMBUNKEXC:
    case EMBBADSLAVE:
    case EMBXSBUSY:
    case EMBXACK:
    case EMBXGPATH:
    case EMBXGTAR:
    case ECONNRESET:
    case ECONNREFUSED:
    case EPIPE:
    case ENOTCONN:
    case EBADF:
    case EIO:
    case EINTR:
    case EAGAIN:
      return OutcomeKind::retryable;
    default:
      return OutcomeKind::fatal;
  }
}

bool is_connection_errno(int e) {
  return e == ECONNRESET || e == ECONNREFUSED || e == EPIPE || e == ENOTCONN || e == EBADF ||
         e == EIO;
}

ModbusLink::ModbusLink(ModbusEndpoint endpoint, LinkConfig config)
    : endpoint_(std::move(endpoint)), config_(config) {}

ModbusLink::~ModbusLink() { close(); }

void ModbusLink::close() {
  if (!ctx_) return;
  modbus_close(ctx_);
  modbus_free(ctx_);
  ctx_ = nullptr;
}

namespace {

void set_timeout_ms(modbus_t* ctx, int ms, bool response) {
  const auto sec = static_cast<uint32_t>(ms / 1000);
  const auto usec = static_cast<uint32_t>((ms % 1000) * 1000);
  if (response) {
    modbus_set_response_timeout(ctx, sec, usec);
  } else {
    modbus_set_byte_timeout(ctx, sec, usec);
  }
}

}  // namespace

Status ModbusLink::connect() {
  if (ctx_) return {};
  const std::string where = endpoint_.to_string();
  if (auto st = validate(config_); !st) return fatal(where + ": " + st.error().message);
  if (endpoint_.unit_id < 1 || endpoint_.unit_id > 247)
    return fatal(where + ": unit id: expected 1..247");
  modbus_t* ctx = nullptr;
  if (endpoint_.transport == ModbusEndpoint::Transport::tcp) {
    ctx = modbus_new_tcp(endpoint_.host.c_str(), endpoint_.port);
  } else {
    ctx = modbus_new_rtu(endpoint_.device.c_str(), endpoint_.baud, endpoint_.parity,
                         endpoint_.data_bits, endpoint_.stop_bits);
  }
  if (!ctx)
    return fatal("connect " + where + ": " + modbus_strerror(errno) + " (invalid endpoint settings)");
  modbus_set_slave(ctx, endpoint_.unit_id);
  modbus_set_error_recovery(ctx, MODBUS_ERROR_RECOVERY_NONE);  // retries are ours, explicit
  set_timeout_ms(ctx, config_.response_timeout_ms, true);
  set_timeout_ms(ctx, config_.byte_timeout_ms, false);
  if (modbus_connect(ctx) == -1) {
    const int e = errno;
    modbus_free(ctx);
    // A missing serial device will not appear by retrying; a TCP peer may come up.
    const OutcomeKind kind = endpoint_.transport == ModbusEndpoint::Transport::tcp
                                 ? OutcomeKind::retryable
                                 : classify_modbus_errno(e);
    return std::unexpected(Error{kind, "connect " + where + ": " + modbus_strerror(e)});
  }
  ctx_ = ctx;
  return {};
}

template <class Op>
Status ModbusLink::transact(std::string_view op, RegisterType type, int address, int count,
                            std::string_view what, Op&& attempt) {
  ++stats_.transactions;
  const int attempts_allowed = config_.retries + 1;
  int last_errno = 0;
  std::string last_text;
  int attempt_no = 0;
  for (; attempt_no < attempts_allowed; ++attempt_no) {
    if (attempt_no > 0) {
      std::this_thread::sleep_for(std::chrono::milliseconds(config_.backoff_ms));
      if (ctx_ && is_connection_errno(last_errno)) {
        close();
        ++stats_.reconnects;
      } else if (ctx_) {
        modbus_flush(ctx_);  // a late reply must not answer the next request
      }
    }
    if (!ctx_) {
      if (auto st = connect(); !st) {
        if (kind_of(st) == OutcomeKind::fatal) {
          ++stats_.failures;
          return st;
        }
        last_errno = ECONNREFUSED;
        last_text = st.error().message;
        continue;
      }
    }
    ++stats_.attempts;
    if (attempt(ctx_) != -1) return {};
    last_errno = errno;
    last_text = modbus_strerror(last_errno);
    if (classify_modbus_errno(last_errno) == OutcomeKind::fatal) {
      ++attempt_no;
      break;
    }
  }
  ++stats_.failures;
  std::ostringstream s;
  s << op << ' ' << (type == RegisterType::holding ? "holding" : "input") << ' ' << address;
  if (count > 1) s << ".." << address + count - 1;
  s << " (" << what << ") at " << endpoint_.to_string() << ": " << last_text << " ["
    << attempt_no << (attempt_no == 1 ? " attempt" : " attempts") << ']';
  const OutcomeKind kind = last_errno == 0 ? OutcomeKind::fatal : classify_modbus_errno(last_errno);
  return std::unexpected(Error{kind, s.str()});
}

Status ModbusLink::read_registers(RegisterType type, int address, int count, std::uint16_t* dest,
                                  std::string_view what) {
  return transact("read", type, address, count, what, [&](modbus_t* ctx) {
    const int n = type == RegisterType::holding ? modbus_read_registers(ctx, address, count, dest)
                                                : modbus_read_input_registers(ctx, address, count, dest);
    if (n != -1 && n != count) {
      errno = EMBBADDATA;
      return -1;
    }
    return n;
  });
}

Status ModbusLink::write_registers(int address, int count, const std::uint16_t* src,
                                   std::string_view what) {
  return transact("write", RegisterType::holding, address, count, what, [&](modbus_t* ctx) {
    if (count == 1) return modbus_write_register(ctx, address, src[0]);
    return modbus_write_registers(ctx, address, count, src);
  });
}

}  // namespace ats::thermal
