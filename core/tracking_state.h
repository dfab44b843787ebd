// The state of one frame of a run (docs/formats.md `frames.csv`: OK, LOST, RELOCALIZED,
// NOT_INITIALIZED).
#pragma once

#include <string>

namespace sdslam {

enum class TrackingState { kOk, kLost, kRelocalized, kNotInitialized };
const char* TrackingStateName(TrackingState s);
bool ParseTrackingState(const std::string& s, TrackingState* state);

}  // namespace sdslam
