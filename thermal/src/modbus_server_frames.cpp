// modbus_server_frames.cpp — hand-built reply frames for the corrupt-reply fault.
//
// Normal replies go through libmodbus (modbus_reply); a corrupted reply must
// differ from what libmodbus would send in one controlled way, so it is built
// here: RTU  [unit][PDU][CRC lo][CRC hi] with the CRC inverted,
//       TCP  [tid][protocol 0][length][unit][PDU] with the transaction id inverted.
#include "modbus_server_impl.hpp"

namespace ats::thermal {

// CRC-16/MODBUS: reflected polynomial 0xA001, initial value 0xFFFF, sent low byte first.
std::uint16_t modbus_crc16(const std::uint8_t* data, size_t len) {
  std::uint16_t crc = 0xFFFF;
  for (size_t i = 0; i < len; ++i) {
    crc ^= data[i];
    for (int b = 0; b < 8; ++b) crc = (crc & 1u) ? static_cast<std::uint16_t>((crc >> 1) ^ 0xA001u) : static_cast<std::uint16_t>(crc >> 1);
  }
  return crc;
}

std::vector<std::uint8_t> corrupt_reply_frame(bool rtu, const std::uint8_t* req, int h, const Verdict& v,
                                              const modbus_mapping_t* mapping) {
  const std::uint8_t fc = req[h];
  std::vector<std::uint8_t> pdu;
  if (v.exception_code != 0) {
    pdu = {static_cast<std::uint8_t>(fc | 0x80), static_cast<std::uint8_t>(v.exception_code)};
  } else if (v.is_read) {
    const int address = (req[h + 1] << 8) | req[h + 2];
    const int count = (req[h + 3] << 8) | req[h + 4];
    const std::uint16_t* tab = fc == MODBUS_FC_READ_HOLDING_REGISTERS ? mapping->tab_registers
                                                                      : mapping->tab_input_registers;
    pdu = {fc, static_cast<std::uint8_t>(2 * count)};
    for (int k = 0; k < count; ++k) {
      pdu.push_back(static_cast<std::uint8_t>(tab[address + k] >> 8));
      pdu.push_back(static_cast<std::uint8_t>(tab[address + k] & 0xFF));
    }
  } else {  // FC06 echoes address + value, FC16 echoes address + count: both are req[h .. h+4]
    pdu.assign(req + h, req + h + 5);
  }
  std::vector<std::uint8_t> frame;
  frame.reserve(pdu.size() + 8);
  if (rtu) {
    frame.push_back(req[0]);  // unit id
    for (std::uint8_t b : pdu) frame.push_back(b);
    const std::uint16_t crc = static_cast<std::uint16_t>(~modbus_crc16(frame.data(), frame.size()));
    frame.push_back(static_cast<std::uint8_t>(crc & 0xFF));
    frame.push_back(static_cast<std::uint8_t>(crc >> 8));
  } else {
    const auto length = static_cast<std::uint16_t>(pdu.size() + 1);
    for (std::uint8_t b : {static_cast<std::uint8_t>(~req[0]), static_cast<std::uint8_t>(~req[1]),
                           std::uint8_t{0}, std::uint8_t{0}, static_cast<std::uint8_t>(length >> 8),
                           static_cast<std::uint8_t>(length & 0xFF), req[6]})
      frame.push_back(b);
    for (std::uint8_t b : pdu) frame.push_back(b);
  }
  return frame;
}

}  // namespace ats::thermal
