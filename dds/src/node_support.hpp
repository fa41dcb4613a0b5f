// Small pieces both nodes use: clocks and stamps.
#pragma once

#include <chrono>

#include "builtin_interfaces.h"

namespace apnav::dds {

using Clock = std::chrono::steady_clock;
using Stamp = builtin_interfaces_msg_dds__Time_;

inline bool same(const Stamp& a, const Stamp& b) { return a.sec_ == b.sec_ && a.nanosec_ == b.nanosec_; }
/// Seconds from `t` to `now`.
inline double since(Clock::time_point t, Clock::time_point now) { return std::chrono::duration<double>(now - t).count(); }
/// Wall-clock time (for stamps of real-time messages).
inline double wall_seconds() {
  return std::chrono::duration<double>(std::chrono::system_clock::now().time_since_epoch()).count();
}

}  // namespace apnav::dds
