// JsonWriter: an ordered JSON object (metrics.json and friends) through nlohmann-json. Doubles
// keep 10 significant digits (what the figures carry; more would only show noise), non-finite
// numbers become null.
#pragma once

#include <memory>
#include <optional>
#include <string>
#include <vector>

namespace sdslam {

class JsonWriter {
 public:
  JsonWriter();
  ~JsonWriter();
  JsonWriter(const JsonWriter&) = delete;
  JsonWriter& operator=(const JsonWriter&) = delete;

  void Value(const std::string& key, double v);
  void Value(const std::string& key, std::optional<double> v);  // null when empty
  void Value(const std::string& key, int v);
  void Value(const std::string& key, long v);
  void Value(const std::string& key, bool v);
  void Value(const std::string& key, const std::string& v);
  void Value(const std::string& key, const char* v) { Value(key, std::string(v)); }
  void BeginObject(const std::string& key);
  void EndObject();
  // The document, indented by 2, with a final newline.
  std::string str() const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace sdslam
