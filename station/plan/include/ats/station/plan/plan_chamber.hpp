// plan_chamber.hpp — the plan's chamber link in the thermal driver's terms.
//
// The Modbus driver (thermal/modbus_chamber.hpp) takes a ModbusEndpoint and a
// LinkConfig; these copy the validated [chamber] section into them. Pure
// conversions: they cannot fail (load_plan has checked every range).
#pragma once

#include "ats/station/plan/plan.hpp"
#include "ats/thermal/link_config.hpp"

namespace ats::station {

/// Transport (tcp host/port or rtu device/baud/parity/data/stop bits) and unit id.
thermal::ModbusEndpoint modbus_endpoint(const ChamberLink& link);

/// response_timeout_ms, byte_timeout_ms, retries, backoff_ms.
thermal::LinkConfig link_config(const ChamberLink& link);

}  // namespace ats::station
