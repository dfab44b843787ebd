// Small helpers for the text formats: number formatting that round-trips and is the same on
// every run, line splitting, strict number parsing with file:line errors.
#pragma once

#include <string>
#include <string_view>
#include <vector>

#include "core/status.h"

namespace sdslam {

// Shortest "%.{digits}g" form, always with a decimal point or exponent ("512.0", "1e-05").
std::string FormatDouble(double v, int significant_digits);
// Fixed-point with `decimals` decimals ("0.123400").
std::string FormatFixed(double v, int decimals);
// Appends `v` in fixed-point to `out` (fast path for large CSV files).
void AppendFixed(std::string* out, double v, int decimals);

std::vector<std::string_view> SplitLines(std::string_view text);
std::vector<std::string_view> SplitFields(std::string_view line,
                                          char sep);  // sep ' ' splits on runs of whitespace
std::string_view Trim(std::string_view s);
bool ParseDouble(std::string_view s, double* v);
bool ParseInt(std::string_view s, long* v);

// times.txt: one timestamp per line ('#' comments allowed), in seconds, strictly increasing and
// at most kMaxTimestamp in magnitude.
inline constexpr double kMaxTimestamp = 1e12;
// The check of one timestamp `t` after `previous` (none for the first): bounded and increasing;
// the error starts with `where` (file:line).
Status CheckTimestamp(const std::string& where, double t, const double* previous);
Status ReadTimes(const std::string& path, std::vector<double>* times);
std::string FormatTimes(const std::vector<double>& times);

}  // namespace sdslam
