// Shared helpers of the options structs' `bool Check(std::string* why) const`: each returns
// whether the condition holds and, when it does not, puts the message in *why. Messages name
// the option's field (`sft.stretch_weight must be >= 0`), never a command-line flag: the
// command line maps its flags onto these fields and says which flag set one.
#pragma once

#include <charconv>
#include <cmath>
#include <string>

namespace sdslam {

inline bool CheckOption(bool ok, const char* message, std::string* why) {
  if (!ok && why) *why = message;
  return ok;
}

inline bool CheckOption(bool ok, const std::string& message, std::string* why) {
  if (!ok && why) *why = message;
  return ok;
}

// `o.Check` with its message prefixed by the field `o` is in the enclosing options struct
// ("grid must be in [1, 64]" -> "warp.grid must be in [1, 64]"), so that a nested options
// struct's message names the field from the top.
template <typename Options>
bool CheckNested(const Options& o, const char* field, std::string* why) {
  std::string inner;
  if (o.Check(&inner)) return true;
  if (why) *why = std::string(field) + "." + inner;
  return false;
}

// The shortest text that reads back as `v` ("100000", "0.85", "inf").
inline std::string ShortNumber(double v) {
  if (std::isfinite(v) && v == std::floor(v) && std::abs(v) < 1e15)
    return std::to_string(static_cast<long long>(v));
  char buf[32];
  const auto r = std::to_chars(buf, buf + sizeof buf, v);
  return std::string(buf, r.ptr);
}

// A finite value in [lo, hi]; `field` names it in the message.
inline bool CheckInRange(double value, double lo, double hi, const char* field, std::string* why) {
  if (std::isfinite(value) && value >= lo && value <= hi) return true;
  if (why)
    *why = std::string(field) + " must be in [" + ShortNumber(lo) + ", " + ShortNumber(hi) +
           "], not " + ShortNumber(value);
  return false;
}

}  // namespace sdslam
