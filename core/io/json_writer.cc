#include "core/io/json_writer.h"

#include <cmath>
#include <cstdio>

#include "core/io/text_io.h"

namespace sdslam {

std::string JsonWriter::Escape(const std::string& s) {
  std::string o = "\"";
  for (char c : s) {
    switch (c) {
      case '"': o += "\\\""; break;
      case '\\': o += "\\\\"; break;
      case '\n': o += "\\n"; break;
      case '\t': o += "\\t"; break;
      default:
        if (static_cast<unsigned char>(c) < 0x20) {
          char buf[8];
          std::snprintf(buf, sizeof(buf), "\\u%04x", c);
          o += buf;
        } else {
          o += c;
        }
    }
  }
  return o + "\"";
}

void JsonWriter::Key(const std::string& key) {
  if (!first_) out_ += ",";
  out_ += "\n" + std::string(2 * depth_, ' ') + Escape(key) + ": ";
  first_ = false;
}

void JsonWriter::Value(const std::string& key, double v) {
  Key(key);
  if (!std::isfinite(v)) {
    out_ += "null";
    return;
  }
  char buf[64];
  std::snprintf(buf, sizeof(buf), "%.10g", v);
  out_ += buf;
}
void JsonWriter::Value(const std::string& key, std::optional<double> v) {
  if (v) Value(key, *v);
  else {
    Key(key);
    out_ += "null";
  }
}
void JsonWriter::Value(const std::string& key, int v) { Key(key); out_ += std::to_string(v); }
void JsonWriter::Value(const std::string& key, long v) { Key(key); out_ += std::to_string(v); }
void JsonWriter::Value(const std::string& key, bool v) { Key(key); out_ += v ? "true" : "false"; }
void JsonWriter::Value(const std::string& key, const std::string& v) { Key(key); out_ += Escape(v); }
void JsonWriter::BeginObject(const std::string& key) {
  Key(key);
  out_ += "{";
  ++depth_;
  first_ = true;
}
void JsonWriter::EndObject() {
  --depth_;
  out_ += "\n" + std::string(2 * depth_, ' ') + "}";
  first_ = false;
}

}  // namespace sdslam
