// YamlWriter: block-style YAML (sequence.yaml, run.yaml) through yaml-cpp's emitter. Maps nest
// with BeginMap/EndMap; lists of maps with BeginList/BeginItem/EndItem/EndList; `Node` puts a
// whole yaml-cpp node (the options tree of run.yaml) under a key. Doubles are written with 10
// significant digits, floats with 7, non-finite numbers as YAML's .inf / .nan; strings that a
// parser would read as something else ("true", "12", "") are quoted. Comments before the first
// key open the file (sdslam's marker line).
#pragma once

#include <memory>
#include <string>
#include <vector>

namespace YAML {
class Emitter;
class Node;
}  // namespace YAML

namespace sdslam {

class YamlWriter {
 public:
  YamlWriter();
  ~YamlWriter();
  YamlWriter(const YamlWriter&) = delete;
  YamlWriter& operator=(const YamlWriter&) = delete;

  void Comment(const std::string& text);  // only before the first key, or between keys
  void Value(const std::string& key, const std::string& v);
  void Value(const std::string& key, const char* v) { Value(key, std::string(v)); }
  void Value(const std::string& key, double v);
  void Value(const std::string& key, float v);
  void Ints(const std::string& key, const std::vector<int>& v);  // flow list [1, 2]
  void Value(const std::string& key, int v);
  void Value(const std::string& key, long v);
  void Value(const std::string& key, bool v);
  void Numbers(const std::string& key, const std::vector<double>& v);  // flow list [a, b]
  void Node(const std::string& key, const YAML::Node& node);
  void BeginMap(const std::string& key);
  void EndMap();
  void BeginList(const std::string& key);
  void BeginItem();  // a map inside the current list
  void EndItem();
  void EndList();
  // The document; closes it (no Value after the first call). Every BeginMap / BeginList must
  // have been closed.
  std::string str() const;

 private:
  void Key(const std::string& key);
  std::unique_ptr<YAML::Emitter> e_;
  std::string header_;  // comments before the first key
  bool open_ = false;
  mutable bool closed_ = false;
  int depth_ = 0;
};

}  // namespace sdslam
