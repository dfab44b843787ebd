// JsonWriter: a small ordered JSON object writer (metrics.json and friends).
#pragma once

#include <optional>
#include <string>

namespace sdslam {

class JsonWriter {
 public:
  JsonWriter() { out_ = "{"; }
  void Value(const std::string& key, double v);  // non-finite numbers become null
  void Value(const std::string& key, std::optional<double> v);
  void Value(const std::string& key, int v);
  void Value(const std::string& key, long v);
  void Value(const std::string& key, bool v);
  void Value(const std::string& key, const std::string& v);
  void Value(const std::string& key, const char* v) { Value(key, std::string(v)); }
  void BeginObject(const std::string& key);
  void EndObject();
  std::string str() const { return out_ + "\n}\n"; }
  static std::string Escape(const std::string& s);

 private:
  void Key(const std::string& key);
  std::string out_;
  int depth_ = 1;
  bool first_ = true;
};

}  // namespace sdslam
