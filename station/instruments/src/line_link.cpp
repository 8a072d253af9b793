// line_link.cpp — the serial LineLink and the endpoint dispatch.
#include "ats/station/instruments/line_link.hpp"

#include <utility>

namespace ats::station {

namespace {

class SerialLineLink final : public LineLink {
 public:
  SerialLineLink(std::string device, SerialSettings settings, LineEnding ending)
      : device_(std::move(device)), settings_(settings), ending_(ending) {}

  thermal::Status open() override { return port_.open(device_, settings_); }
  void close() override { port_.close(); }
  bool is_open() const override { return port_.is_open(); }

  thermal::Status write_line(std::string_view line, int timeout_ms) override {
    if (ending_ == LineEnding::lf) return port_.write_line(line, timeout_ms);
    std::string with_cr(line);
    with_cr += '\r';  // SerialPort adds the '\n'
    return port_.write_line(with_cr, timeout_ms);
  }

  thermal::Result<std::string> read_line(int timeout_ms) override { return port_.read_line(timeout_ms); }
  void discard_input() override { port_.discard_input(); }
  std::string endpoint() const override { return "serial:" + device_ + "@" + describe(settings_); }

 private:
  std::string device_;
  SerialSettings settings_;
  LineEnding ending_;
  SerialPort port_;
};

}  // namespace

std::unique_ptr<LineLink> make_serial_link(std::string device, SerialSettings settings, LineEnding ending) {
  return std::make_unique<SerialLineLink>(std::move(device), settings, ending);
}

bool is_tcp_endpoint(std::string_view endpoint) { return endpoint.starts_with("tcp://"); }

thermal::Result<std::unique_ptr<LineLink>> make_line_link(const std::string& endpoint, const SerialSettings& serial,
                                                           LineEnding ending) {
  if (is_tcp_endpoint(endpoint)) {
    auto address = parse_tcp_endpoint(endpoint);
    if (!address) return std::unexpected(address.error());
    return make_tcp_link(std::move(address).value(), ending);
  }
  return make_serial_link(endpoint, serial, ending);
}

std::string describe_endpoint(const std::string& endpoint, const SerialSettings& serial) {
  return is_tcp_endpoint(endpoint) ? endpoint : endpoint + "@" + describe(serial);
}

thermal::Status open_line_link(std::unique_ptr<LineLink>& link, const std::string& endpoint,
                               const SerialSettings& serial, const std::string& who) {
  if (!link) {
    auto made = make_line_link(endpoint, serial);
    if (!made) return std::unexpected(thermal::Error{made.error().kind, who + ": " + made.error().message});
    link = std::move(made).value();
  }
  return link->open();
}

}  // namespace ats::station
