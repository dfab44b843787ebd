// OptionTable: every option field of a command under a dotted path (`system.step1.tracker.ssim
// .threshold`), typed, with its help line. It is the one options path of the command line: the
// flags set fields through it (experiments/command_line.h), `--config FILE` reads them from
// YAML through it, and run.yaml's `config:` map is written from it, so a run folder's run.yaml
// is a config that reproduces the run. Values go through text: numbers are written in the
// shortest form that reads back as the same number.
#pragma once

#include <cmath>
#include <functional>
#include <set>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "core/status.h"

namespace YAML {
class Node;
}

namespace sdslam {

class OptionTable {
 public:
  struct Field {
    std::string path;
    std::string help;
    std::string type;  // int, uint64, double, bool, string, doubles, or the enum's choices "a|b"
    bool list = false;
    std::function<std::string()> get;  // scalar text; lists: comma-separated
    // From text (lists: comma-separated); false with *why when malformed.
    std::function<bool(const std::string&, std::string*)> set;
  };

  void Int(const std::string& path, int* v, const std::string& help);
  void Uint64(const std::string& path, uint64_t* v, const std::string& help);
  // Numbers are finite: "inf" is refused (a weight or a threshold of infinity turns costs into
  // NaN or a gate into none), except where `infinite_ok` says `.inf` means something (no gate).
  // NaN passes the parse and is refused by the options' Check, which names the field.
  void Double(const std::string& path, double* v, const std::string& help,
              bool infinite_ok = false);
  void Bool(const std::string& path, bool* v, const std::string& help);
  void String(const std::string& path, std::string* v, const std::string& help);
  void Doubles(const std::string& path, std::vector<double>* v, const std::string& help);
  template <int N>
  void Vector(const std::string& path, Eigen::Matrix<double, N, 1>* v, const std::string& help);
  // An enum by its names: `name` and `parse` as every variant enum here has them.
  template <typename E>
  void Enum(const std::string& path, E* v, const char* (*name)(E),
            bool (*parse)(const std::string&, E*), const std::vector<E>& all,
            const std::string& help);

  const Field* Find(const std::string& path) const;
  const std::vector<Field>& fields() const { return fields_; }
  // Sets a field from text; the error names the path.
  Status Set(const std::string& path, const std::string& text);

  // Reads a YAML map whose nesting follows the paths (a key `a.b` nested as a: {b: ...} or
  // written flat); only the fields under `prefix` (empty: all). An unknown key or a malformed
  // value is an error that names the key and `source` (the file).
  // A key given twice in one map, or one path given twice (`a.b: 1` beside `a: {b: 2}`), is an
  // error too: YAML readers keep one of the two silently.
  Status Read(const YAML::Node& map, const std::string& source, const std::string& prefix = "");
  // Every field under `prefix`, nested by the paths' dots (the prefix itself dropped).
  YAML::Node ToYaml(const std::string& prefix = "") const;

 private:
  void Add(Field f);
  Status ReadNode(const YAML::Node& node, const std::string& path, const std::string& source,
                  std::set<std::string>* seen);
  std::vector<Field> fields_;
};

// An error naming `source`, the line and the key when some map of the document (at any depth)
// holds one key twice; yaml-cpp keeps the first and drops the second without a word.
Status RefuseRepeatedKeys(const YAML::Node& node, const std::string& source);

// Number text: the shortest that reads back as the same double (.inf, -.inf, .nan for the
// non-finite ones); parsing accepts that and C's forms, strictly (the whole text).
std::string FormatNumber(double v);
bool ParseNumber(const std::string& s, double* v);

template <int N>
void OptionTable::Vector(const std::string& path, Eigen::Matrix<double, N, 1>* v,
                         const std::string& help) {
  Field f;
  f.path = path;
  f.help = help;
  f.type = "doubles";
  f.list = true;
  f.get = [v] {
    std::string s;
    for (int i = 0; i < N; ++i) {
      if (i) s.push_back(',');
      s.append(FormatNumber((*v)(i)));
    }
    return s;
  };
  f.set = [v](const std::string& text, std::string* why) {
    Eigen::Matrix<double, N, 1> x;
    size_t start = 0;
    for (int i = 0; i < N; ++i) {
      const size_t end = text.find(',', start);
      if ((i + 1 < N) != (end != std::string::npos) ||
          !ParseNumber(text.substr(start, end == std::string::npos ? end : end - start), &x(i)) ||
          std::isinf(x(i))) {
        *why = "expected " + std::to_string(N) + " comma-separated numbers, not '" + text + "'";
        return false;
      }
      start = end + 1;
    }
    *v = x;
    return true;
  };
  Add(std::move(f));
}

template <typename E>
void OptionTable::Enum(const std::string& path, E* v, const char* (*name)(E),
                       bool (*parse)(const std::string&, E*), const std::vector<E>& all,
                       const std::string& help) {
  Field f;
  f.path = path;
  f.help = help;
  for (size_t i = 0; i < all.size(); ++i) {
    if (i) f.type.push_back('|');
    f.type.append(name(all[i]));
  }
  f.get = [v, name] { return std::string(name(*v)); };
  const std::string choices = f.type;
  f.set = [v, parse, choices](const std::string& text, std::string* why) {
    if (parse(text, v)) return true;
    *why = "'" + text + "' is not one of " + choices;
    return false;
  };
  Add(std::move(f));
}

}  // namespace sdslam
