// scpi.hpp — the small part of SCPI that ATS speaks and serves.
//
// Pure text functions shared by the drivers (Scanner, Positioner) and the
// simulators: command headers with short/long mnemonics, channel lists
// "(@101:108,110)", reading lists "+1.234567E+00,-2.500000E-03", and the
// error queue reply "-113,\"Undefined header\"". No I/O here.
#pragma once

#include "ats/thermal/error.hpp"

#include <optional>
#include <string>
#include <string_view>
#include <vector>

namespace ats::station::scpi {

/// What an instrument returns for an overload / out-of-range reading (SCPI convention).
inline constexpr double kOverloadValue = 9.9e37;

/// One program message: `header` as sent (e.g. "SENS:VOLT:DC:NPLC"), whether it
/// ended in '?', and the argument text after the first blank (trimmed).
struct Command {
  std::string header;
  bool query = false;
  std::string args;
};

/// Split a received line into header, query flag and arguments.
Command parse_command(std::string_view line);

/// True when `header` (without '?') names `pattern`, SCPI style: each node may
/// be given in its short form (the upper-case letters of the pattern) or long
/// form, in any case; nodes in [brackets] may be omitted; a leading ':' is
/// allowed. Example: pattern "[SENSe:]VOLTage[:DC]:NPLCycles" matches
/// "VOLT:NPLC", "sens:volt:dc:nplc" and "SENSE:VOLTAGE:DC:NPLCYCLES".
bool header_matches(std::string_view header, std::string_view pattern);

/// "(@101:103,105)" for channels {101,102,103,105}: sorted, duplicates removed,
/// consecutive runs as ranges. Empty input gives "(@)".
std::string format_channel_list(std::vector<int> channels);

/// Parse "(@101:103,105)" (blanks allowed) into {101,102,103,105}, in the order
/// written. Fails fatal with the text when it is not a channel list, a range
/// runs backwards, or it names more than kMaxChannels channels.
[[nodiscard]] thermal::Result<std::vector<int>> parse_channel_list(std::string_view text);
inline constexpr std::size_t kMaxChannels = 1000;

/// Split off a trailing channel list: "10,(@101:108)" → {"10", "(@101:108)"}.
/// When there is no '(@' the whole text is the first part and the second is empty.
std::pair<std::string, std::string> split_channel_list(std::string_view args);

/// Strictly parse one number (SCPI NR1/NR2/NR3, e.g. "+1.234567E+00", "10",
/// "-.5"): surrounding blanks allowed, nothing else. nullopt when not a number.
std::optional<double> parse_number(std::string_view text);

/// One reading as the simulated 6½-digit meter prints it: 7 significant digits,
/// "%+.6E" (e.g. "+1.234567E+00"). The relative rounding error is at most
/// kReadingRelativeResolution.
std::string format_reading(double value);
inline constexpr double kReadingRelativeResolution = 5e-7;  ///< half a unit in the 7th digit

/// Parse a comma-separated reading list with exactly `expected` numbers.
/// Fails retryable (the line may have been corrupted in transit) quoting the
/// raw reply when a field is not a number or the count differs.
[[nodiscard]] thermal::Result<std::vector<double>> parse_readings(std::string_view reply, std::size_t expected);

/// One entry of the error queue.
struct QueueError {
  int code = 0;  ///< 0 = "No error"
  std::string text;
};

/// SCPI error/event numbers are integers in -32768..32767 (SCPI-99, SYSTem:ERRor).
inline constexpr int kMinQueueErrorCode = -32768;
inline constexpr int kMaxQueueErrorCode = 32767;

/// Parse a SYST:ERR? reply such as `+0,"No error"` or `-222,"Data out of range"`.
/// nullopt when the reply has not that shape (the code an integer in
/// kMinQueueErrorCode..kMaxQueueErrorCode, then a quoted text).
std::optional<QueueError> parse_queue_error(std::string_view reply);

/// `-113,"Undefined header"` form, as the simulators send it.
std::string format_queue_error(const QueueError& e);

/// Printable form of raw received text for error messages (control bytes escaped).
std::string printable(std::string_view raw);

/// A reply that is not what `query` answers, from the instrument `role` ("scanner",
/// "positioner") at `endpoint`: retryable (a garbled line, not a refusal), with the
/// message "ROLE ENDPOINT: QUERY reply "REPLY" WHAT" (the reply printable()).
std::unexpected<thermal::Error> unexpected_reply(std::string_view role, const std::string& endpoint,
                                                 std::string_view query, std::string_view reply,
                                                 std::string_view what);

/// A *IDN? reply must be "maker,model,serial,firmware" (exactly three commas); fatal
/// otherwise (the wrong instrument, or none, on that line): "ROLE ENDPOINT: *IDN? reply
/// "REPLY" is not "maker,model,serial,firmware"".
[[nodiscard]] thermal::Status check_identity(std::string_view role, const std::string& endpoint,
                                             std::string_view reply);

}  // namespace ats::station::scpi
