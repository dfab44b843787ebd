#include "io/text_io.h"

#include <algorithm>
#include <charconv>
#include <cmath>
#include <cstdio>
#include <cstring>

#include "io/atomic_file.h"

namespace sdslam {

std::string FormatDouble(double v, int digits) {
  char buf[64];
  std::snprintf(buf, sizeof(buf), "%.*g", digits, v);
  std::string s(buf);
  if (std::isfinite(v) && s.find_first_of(".eE") == std::string::npos) s += ".0";
  return s;
}

std::string FormatFixed(double v, int decimals) {
  std::string s;
  AppendFixed(&s, v, decimals);
  return s;
}

void AppendFixed(std::string* out, double v, int decimals) {
  // Large enough for any finite double in fixed notation (DBL_MAX has 309 integer digits) with
  // up to 40 decimals; whatever does not fit is written in exponent form, never left unformatted.
  char buf[360];
  if (v == 0) v = 0;  // no "-0.000"
  const auto r = std::to_chars(buf, buf + sizeof(buf), v, std::chars_format::fixed,
                               std::clamp(decimals, 0, 40));
  if (r.ec != std::errc()) {
    out->append(FormatDouble(v, 17));
    return;
  }
  std::string_view sv(buf, r.ptr - buf);
  if (sv.size() > 1 && sv[0] == '-' && sv.find_first_not_of("-0.") == std::string_view::npos)
    sv.remove_prefix(1);  // "-0.000000" after rounding
  out->append(sv);
}

std::vector<std::string_view> SplitLines(std::string_view text) {
  std::vector<std::string_view> lines;
  size_t start = 0;
  while (start < text.size()) {
    size_t end = text.find('\n', start);
    if (end == std::string_view::npos) end = text.size();
    std::string_view line = text.substr(start, end - start);
    if (!line.empty() && line.back() == '\r') line.remove_suffix(1);
    lines.push_back(line);
    start = end + 1;
  }
  return lines;
}

std::vector<std::string_view> SplitFields(std::string_view line, char sep) {
  std::vector<std::string_view> out;
  if (sep == ' ') {
    size_t i = 0;
    while (i < line.size()) {
      while (i < line.size() && (line[i] == ' ' || line[i] == '\t')) ++i;
      if (i >= line.size()) break;
      size_t j = i;
      while (j < line.size() && line[j] != ' ' && line[j] != '\t') ++j;
      out.push_back(line.substr(i, j - i));
      i = j;
    }
    return out;
  }
  size_t start = 0;
  while (true) {
    const size_t end = line.find(sep, start);
    out.push_back(Trim(
        line.substr(start, end == std::string_view::npos ? std::string_view::npos : end - start)));
    if (end == std::string_view::npos) break;
    start = end + 1;
  }
  return out;
}

std::string_view Trim(std::string_view s) {
  while (!s.empty() && (s.front() == ' ' || s.front() == '\t')) s.remove_prefix(1);
  while (!s.empty() && (s.back() == ' ' || s.back() == '\t' || s.back() == '\r'))
    s.remove_suffix(1);
  return s;
}

bool ParseDouble(std::string_view s, double* v) {
  s = Trim(s);
  if (s.empty()) return false;
  if (s.front() == '+') s.remove_prefix(1);
  auto r = std::from_chars(s.data(), s.data() + s.size(), *v);
  return r.ec == std::errc() && r.ptr == s.data() + s.size() && std::isfinite(*v);
}

bool ParseInt(std::string_view s, long* v) {
  s = Trim(s);
  if (s.empty()) return false;
  auto r = std::from_chars(s.data(), s.data() + s.size(), *v);
  return r.ec == std::errc() && r.ptr == s.data() + s.size();
}

Status CheckTimestamp(const std::string& where, double t, const double* previous) {
  // (Appended, not concatenated: GCC 12 warns spuriously on the long + chain here.)
  std::string m = where;
  m.append(": timestamp ");
  if (std::abs(t) > kMaxTimestamp) {
    m.append(FormatDouble(t, 6)).append(" is out of range (seconds, at most 1e12 in magnitude)");
    return Status::Error(m);
  }
  if (previous && !(t > *previous)) {
    m.append(FormatDouble(t, 12)).append(" does not increase (previous ");
    m.append(FormatDouble(*previous, 12)).append(")");
    return Status::Error(m);
  }
  return Status::Ok();
}

Status ReadTimes(const std::string& path, std::vector<double>* times) {
  std::string text;
  SDSLAM_RETURN_IF_ERROR(ReadFileToString(path, &text));
  times->clear();
  const auto lines = SplitLines(text);
  for (size_t i = 0; i < lines.size(); ++i) {
    const std::string_view line = Trim(lines[i]);
    if (line.empty() || line.front() == '#') continue;
    double t;
    const std::string where = path + ":" + std::to_string(i + 1);
    if (!ParseDouble(SplitFields(line, ' ').front(), &t))
      return Status::Error(where + ": not a timestamp: '" + std::string(line) + "'");
    SDSLAM_RETURN_IF_ERROR(CheckTimestamp(where, t, times->empty() ? nullptr : &times->back()));
    times->push_back(t);
  }
  return Status::Ok();
}

std::string FormatTimes(const std::vector<double>& times) {
  std::string s;
  for (double t : times) {
    AppendFixed(&s, t, 6);
    s += '\n';
  }
  return s;
}

}  // namespace sdslam
