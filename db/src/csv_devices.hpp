// csv_devices.hpp — internal: serial number -> index of the device in the file.
#pragma once

#include <cstddef>
#include <functional>
#include <string>
#include <string_view>
#include <unordered_map>

namespace ats::db::detail {

/// Devices numbered 0, 1, … in order of first appearance. Lookup by
/// string_view without building a std::string (one per data row).
class CsvDeviceIndex {
 public:
  /// The index of `serial`; a new one (== size() before the call) if unseen.
  std::size_t find_or_add(std::string_view serial) {
    if (serial == last_serial_) return last_index_;
    auto it = map_.find(serial);
    if (it == map_.end()) it = map_.emplace(std::string(serial), map_.size()).first;
    last_serial_ = it->first;  // stable: node-based map
    last_index_ = it->second;
    return last_index_;
  }
  std::size_t size() const { return map_.size(); }

 private:
  struct Hash {
    using is_transparent = void;
    std::size_t operator()(std::string_view s) const noexcept { return std::hash<std::string_view>()(s); }
  };
  std::unordered_map<std::string, std::size_t, Hash, std::equal_to<>> map_;
  std::string_view last_serial_;
  std::size_t last_index_ = 0;
};

}  // namespace ats::db::detail
