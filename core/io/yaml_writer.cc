#include "core/io/yaml_writer.h"

#include <cctype>
#include <cmath>

#include "core/io/text_io.h"

namespace sdslam {

std::string YamlWriter::Quote(const std::string& s) {
  bool plain = !s.empty();
  for (char c : s)
    if (!(std::isalnum(static_cast<unsigned char>(c)) || c == '_' || c == '.' || c == '/' || c == '-' || c == '+'))
      plain = false;
  static const char* kReserved[] = {"true", "false", "yes", "no", "on", "off", "null", "~", "True", "False", "Null", "NULL"};
  for (const char* r : kReserved)
    if (s == r) plain = false;
  double d;
  if (plain && (ParseDouble(s, &d) || s[0] == '-' || s[0] == '.')) plain = false;
  if (plain) return s;
  std::string q = "\"";
  for (char c : s) {
    if (c == '"' || c == '\\') q += '\\';
    if (c == '\n') { q += "\\n"; continue; }
    q += c;
  }
  return q + "\"";
}

void YamlWriter::Line(const std::string& key, const std::string& value) {
  if (item_start_) {
    out_ += std::string(indent_ - 2, ' ') + "- ";
    item_start_ = false;
  } else {
    out_ += std::string(indent_, ' ');
  }
  out_ += key + ":";
  if (!value.empty()) out_ += " " + value;
  out_ += "\n";
}

void YamlWriter::Comment(const std::string& text) { out_ += std::string(indent_, ' ') + "# " + text + "\n"; }
void YamlWriter::Value(const std::string& key, const std::string& v) { Line(key, Quote(v)); }
namespace {
// YAML's own spellings of the non-finite numbers (printf's "inf" would read as a string).
std::string YamlNumber(double v, int digits) {
  if (std::isnan(v)) return ".nan";
  if (std::isinf(v)) return v > 0 ? ".inf" : "-.inf";
  return FormatDouble(v, digits);
}
}  // namespace

void YamlWriter::Value(const std::string& key, double v) { Line(key, YamlNumber(v, 10)); }
void YamlWriter::Value(const std::string& key, float v) { Line(key, YamlNumber(v, 7)); }
void YamlWriter::Ints(const std::string& key, const std::vector<int>& v) {
  std::string s = "[";
  for (size_t i = 0; i < v.size(); ++i) s += (i ? ", " : "") + std::to_string(v[i]);
  Line(key, s + "]");
}
void YamlWriter::Value(const std::string& key, int v) { Line(key, std::to_string(v)); }
void YamlWriter::Value(const std::string& key, long v) { Line(key, std::to_string(v)); }
void YamlWriter::Value(const std::string& key, bool v) { Line(key, v ? "true" : "false"); }
void YamlWriter::Numbers(const std::string& key, const std::vector<double>& v) {
  std::string s = "[";
  for (size_t i = 0; i < v.size(); ++i) s += (i ? ", " : "") + YamlNumber(v[i], 10);
  Line(key, s + "]");
}
void YamlWriter::BeginMap(const std::string& key) {
  Line(key, "");
  indent_ += 2;
}
void YamlWriter::EndMap() { indent_ -= 2; }
void YamlWriter::BeginList(const std::string& key) { Line(key, ""); }
void YamlWriter::BeginItem() {
  indent_ += 4;
  item_start_ = true;
}
void YamlWriter::EndItem() {
  indent_ -= 4;
  item_start_ = false;
}
void YamlWriter::EndList() {}

}  // namespace sdslam
