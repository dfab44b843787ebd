#include "io/yaml_writer.h"

#include <cctype>
#include <cmath>

#include <yaml-cpp/yaml.h>

#include "core/status.h"
#include "io/text_io.h"

namespace sdslam {

namespace {

// YAML's own spellings of the non-finite numbers (printf's "inf" would read as a string).
std::string YamlNumber(double v, int digits) {
  if (std::isnan(v)) return ".nan";
  if (std::isinf(v)) return v > 0 ? ".inf" : "-.inf";
  return FormatDouble(v, digits);
}

// Whether a string written plain would read back as something else (a number, a boolean,
// null) or not parse: then it is double-quoted.
bool NeedsQuotes(const std::string& s) {
  if (s.empty()) return true;
  for (char c : s)
    if (!(std::isalnum(static_cast<unsigned char>(c)) || c == '_' || c == '.' || c == '/' ||
          c == '-' || c == '+'))
      return true;
  static const char* kReserved[] = {"true", "false", "yes",  "no",    "on",   "off",
                                    "null", "~",     "True", "False", "Null", "NULL"};
  for (const char* r : kReserved)
    if (s == r) return true;
  double d;
  return ParseDouble(s, &d) || s[0] == '-' || s[0] == '.';
}

}  // namespace

YamlWriter::YamlWriter() : e_(std::make_unique<YAML::Emitter>()) {
  e_->SetIndent(2);
  e_->SetMapFormat(YAML::Block);
  e_->SetSeqFormat(YAML::Block);
}

YamlWriter::~YamlWriter() = default;

void YamlWriter::Key(const std::string& key) {
  SDSLAM_CHECK_MSG(!closed_, "YamlWriter: a value after str()");
  if (!open_) {
    *e_ << YAML::BeginMap;
    open_ = true;
  }
  *e_ << YAML::Key << key << YAML::Value;
}

void YamlWriter::Comment(const std::string& text) {
  if (!open_)
    header_ += "# " + text + "\n";
  else
    *e_ << YAML::Comment(text);
}

void YamlWriter::Value(const std::string& key, const std::string& v) {
  Key(key);
  if (NeedsQuotes(v)) *e_ << YAML::DoubleQuoted;
  *e_ << v;
}

void YamlWriter::Value(const std::string& key, double v) {
  Key(key);
  *e_ << YamlNumber(v, 10);
}

void YamlWriter::Value(const std::string& key, float v) {
  Key(key);
  *e_ << YamlNumber(v, 7);
}

void YamlWriter::Value(const std::string& key, int v) {
  Key(key);
  *e_ << v;
}

void YamlWriter::Value(const std::string& key, long v) {
  Key(key);
  *e_ << v;
}

void YamlWriter::Value(const std::string& key, bool v) {
  Key(key);
  *e_ << (v ? "true" : "false");
}

void YamlWriter::Ints(const std::string& key, const std::vector<int>& v) {
  Key(key);
  *e_ << YAML::Flow << YAML::BeginSeq;
  for (int x : v) *e_ << x;
  *e_ << YAML::EndSeq;
}

void YamlWriter::Numbers(const std::string& key, const std::vector<double>& v) {
  Key(key);
  *e_ << YAML::Flow << YAML::BeginSeq;
  for (double x : v) *e_ << YamlNumber(x, 10);
  *e_ << YAML::EndSeq;
}

void YamlWriter::Node(const std::string& key, const YAML::Node& node) {
  Key(key);
  *e_ << node;
}

void YamlWriter::BeginMap(const std::string& key) {
  Key(key);
  *e_ << YAML::BeginMap;
  ++depth_;
}

void YamlWriter::EndMap() {
  *e_ << YAML::EndMap;
  --depth_;
}

void YamlWriter::BeginList(const std::string& key) {
  Key(key);
  *e_ << YAML::BeginSeq;
  ++depth_;
}

void YamlWriter::BeginItem() {
  *e_ << YAML::BeginMap;
  ++depth_;
}

void YamlWriter::EndItem() {
  *e_ << YAML::EndMap;
  --depth_;
}

void YamlWriter::EndList() {
  *e_ << YAML::EndSeq;
  --depth_;
}

std::string YamlWriter::str() const {
  SDSLAM_CHECK_MSG(depth_ == 0, "YamlWriter: a map or list left open");
  if (!open_) return header_;
  if (!closed_) {
    *e_ << YAML::EndMap;
    closed_ = true;
  }
  SDSLAM_CHECK_MSG(e_->good(), "YamlWriter: " + e_->GetLastError());
  return header_ + e_->c_str() + "\n";
}

}  // namespace sdslam
