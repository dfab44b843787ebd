#include "core/tracking_state.h"

#include "core/enum_names.h"

namespace sdslam {

const char* TrackingStateName(TrackingState s) {
  switch (s) {
    case TrackingState::kOk:
      return "OK";
    case TrackingState::kLost:
      return "LOST";
    case TrackingState::kRelocalized:
      return "RELOCALIZED";
    case TrackingState::kNotInitialized:
      return "NOT_INITIALIZED";
  }
  return "?";
}

bool ParseTrackingState(const std::string& s, TrackingState* state) {
  return ParseByName(s,
                     {TrackingState::kOk, TrackingState::kLost, TrackingState::kRelocalized,
                      TrackingState::kNotInitialized},
                     TrackingStateName, state);
}

}  // namespace sdslam
