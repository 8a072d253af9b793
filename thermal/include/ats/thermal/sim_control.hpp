// sim_control.hpp — the chamber simulator's control register block.
//
// Holding registers at 9000..9014, outside every controller map (the map
// loader refuses maps that overlap them), served by ChamberModbusServer next
// to the controller's registers, on the same unit id. A real controller does
// not have them: only the virtual rig answers here. 32-bit values are two
// registers, high word first (big, ABCD). Documented for users in
// docs/register-maps.md ("Simulator control block").
//
// Faults never apply to this block: replies to it are not dropped or
// corrupted (an advance-time write whose reply was lost would be repeated by
// the client and advance time twice). While the server is silent for wall
// time (kSilentForS) it ignores this block too; while it is silent until a
// simulated time (kSilentUntilSimMs) it keeps answering this block — time
// must be advanced through it for the silence to end.
#pragma once

namespace ats::thermal::sim_control {

constexpr int kBase = 9000;
/// W: advance simulated time by this many ms (uint32, 2 registers, FC16). Reads 0.
constexpr int kAdvanceMs = 9000;
/// R: simulated time since start, ms (uint32, 2 registers; wraps after 49.7 days).
constexpr int kSimTimeMs = 9002;
/// R/W: time mode, 0 = stepped (time moves only on advance), 1 = scaled (wall dt · scale).
constexpr int kMode = 9004;
/// R/W: time scale in scaled mode, simulated s per wall s (1..65535).
constexpr int kTimeScale = 9005;
/// R/W: percent (0..100) of controller-map replies dropped (never sent).
constexpr int kDropPercent = 9006;
/// R/W: percent (0..100) of controller-map replies corrupted (RTU: CRC flipped; TCP: transaction id flipped).
constexpr int kCorruptPercent = 9007;
/// W: go silent for N wall seconds (0..3600) after replying to this write. R: whole seconds left (rounded up).
constexpr int kSilentForS = 9008;
/// R/W: the controller's alarm word, low 16 bits (write sets it: fault injection).
constexpr int kAlarmBits = 9009;
/// R: version of this block's layout (3; version 1 had no kSilentUntilSimMs,
/// version 2 no kWordOrderSwapped / kPanel).
constexpr int kBlockVersion = 9010;
/// R/W: ignore every controller-map request while simulated time < this, ms
/// (uint32, 2 registers, FC16; 0 or a past time = not silent). The control
/// block keeps answering, so a stepped-time client advances through the
/// outage. Reads back the value last set (0 once simulated time reaches it).
constexpr int kSilentUntilSimMs = 9011;
/// R/W: 1 = the controller is set to the other word order than its map says
/// (every 32-bit value of the map served and decoded with the other order:
/// a Watlow F4T set to High-Low under a Low-High map); 0 = as the map says.
constexpr int kWordOrderSwapped = 9013;
/// R/W: the front panel: 0 = normal; 1 = loop switched Off at the panel (the
/// loop stops; a remote run write starts it again); 2 = Off and remote mode
/// writes locked out (acknowledged but ignored, as a panel lock does).
constexpr int kPanel = 9014;
constexpr int kCount = 15;  ///< registers in the block: kBase .. kBase + kCount − 1
constexpr int kVersion = 3;

constexpr int kPanelNormal = 0;
constexpr int kPanelOff = 1;
constexpr int kPanelOffLocked = 2;

constexpr int kModeStepped = 0;
constexpr int kModeScaled = 1;

/// True when a register address lies inside the block.
constexpr bool contains(int address) { return address >= kBase && address < kBase + kCount; }

}  // namespace ats::thermal::sim_control
