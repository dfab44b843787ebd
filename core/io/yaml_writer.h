// YamlWriter: emits plain block-style YAML (sequence.yaml, run.yaml) that any YAML parser
// reads. Maps nest with BeginMap/EndMap; lists of maps with BeginList/BeginItem/EndItem/EndList.
#pragma once

#include <string>
#include <vector>

namespace sdslam {

class YamlWriter {
 public:
  void Comment(const std::string& text);
  void Value(const std::string& key, const std::string& v);
  void Value(const std::string& key, const char* v) { Value(key, std::string(v)); }
  void Value(const std::string& key, double v);
  void Value(const std::string& key, float v);  // 7 significant digits
  void Ints(const std::string& key, const std::vector<int>& v);  // flow list [1, 2]
  void Value(const std::string& key, int v);
  void Value(const std::string& key, long v);
  void Value(const std::string& key, bool v);
  void Numbers(const std::string& key, const std::vector<double>& v);  // flow list [a, b]
  void BeginMap(const std::string& key);
  void EndMap();
  void BeginList(const std::string& key);
  void BeginItem();  // a map inside the current list
  void EndItem();
  void EndList();
  const std::string& str() const { return out_; }

  static std::string Quote(const std::string& s);  // quotes when a plain scalar would be ambiguous

 private:
  void Line(const std::string& key, const std::string& value);
  std::string out_;
  int indent_ = 0;
  bool item_start_ = false;  // the next key opens a "- " item
};

}  // namespace sdslam
