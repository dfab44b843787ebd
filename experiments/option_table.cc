#include "experiments/option_table.h"

#include <charconv>
#include <cmath>
#include <limits>

#include <yaml-cpp/yaml.h>

#include "io/text_io.h"

namespace sdslam {

std::string FormatNumber(double v) {
  if (std::isnan(v)) return ".nan";
  if (std::isinf(v)) return v > 0 ? ".inf" : "-.inf";
  char buf[64];
  const auto r = std::to_chars(buf, buf + sizeof buf, v);  // shortest form: at most 24 chars
  if (r.ec != std::errc()) return FormatDouble(v, 17);
  return std::string(buf, r.ptr);
}

bool ParseNumber(const std::string& s, double* v) {
  if (s == ".inf" || s == "+.inf" || s == ".Inf" || s == "inf") {
    *v = std::numeric_limits<double>::infinity();
    return true;
  }
  if (s == "-.inf" || s == "-.Inf" || s == "-inf") {
    *v = -std::numeric_limits<double>::infinity();
    return true;
  }
  if (s == ".nan" || s == ".NaN" || s == "nan") {
    *v = std::numeric_limits<double>::quiet_NaN();
    return true;
  }
  const char* b = s.data() + (!s.empty() && s[0] == '+');
  const char* e = s.data() + s.size();
  if (b == e) return false;
  const auto r = std::from_chars(b, e, *v);
  return r.ec == std::errc() && r.ptr == e;
}

namespace {

template <typename T>
bool ParseInteger(const std::string& s, T* v) {
  const char* b = s.data() + (!s.empty() && s[0] == '+');
  const char* e = s.data() + s.size();
  if (b == e) return false;
  const auto r = std::from_chars(b, e, *v);
  return r.ec == std::errc() && r.ptr == e;
}

// "a,b,c" -> {a, b, c}; "" -> {}.
std::vector<std::string> SplitCommas(const std::string& s) {
  std::vector<std::string> out;
  if (s.empty()) return out;
  size_t start = 0;
  while (true) {
    const size_t end = s.find(',', start);
    std::string item = s.substr(start, end == std::string::npos ? end : end - start);
    const size_t a = item.find_first_not_of(' '), z = item.find_last_not_of(' ');
    out.push_back(a == std::string::npos ? "" : item.substr(a, z - a + 1));
    if (end == std::string::npos) return out;
    start = end + 1;
  }
}

bool UnderPrefix(const std::string& path, const std::string& prefix) {
  return prefix.empty() ||
         (path.size() > prefix.size() && path.compare(0, prefix.size(), prefix) == 0 &&
          path[prefix.size()] == '.');
}

}  // namespace

void OptionTable::Add(Field f) {
  for (const Field& g : fields_)
    if (g.path == f.path)
      CheckFailed(__FILE__, __LINE__, "unique path", "option " + f.path + " twice");
  fields_.push_back(std::move(f));
}

void OptionTable::Int(const std::string& path, int* v, const std::string& help) {
  Add({path, help, "int", false, [v] { return std::to_string(*v); },
       [v](const std::string& s, std::string* why) {
         if (ParseInteger(s, v)) return true;
         *why = "expected an integer, not '" + s + "'";
         return false;
       }});
}

void OptionTable::Uint64(const std::string& path, uint64_t* v, const std::string& help) {
  Add({path, help, "uint64", false, [v] { return std::to_string(*v); },
       [v](const std::string& s, std::string* why) {
         if (!s.empty() && s[0] != '-' && ParseInteger(s, v)) return true;
         *why = "expected a non-negative integer, not '" + s + "'";
         return false;
       }});
}

void OptionTable::Double(const std::string& path, double* v, const std::string& help,
                         bool infinite_ok) {
  Add({path, help, "double", false, [v] { return FormatNumber(*v); },
       [v, infinite_ok](const std::string& s, std::string* why) {
         double d;
         if (!ParseNumber(s, &d)) {
           *why = "expected a number, not '" + s + "'";
           return false;
         }
         if (std::isinf(d) && !infinite_ok) {
           *why = "expected a finite number, not '" + s + "'";
           return false;
         }
         *v = d;
         return true;
       }});
}

void OptionTable::Bool(const std::string& path, bool* v, const std::string& help) {
  Add({path, help, "bool", false, [v] { return std::string(*v ? "true" : "false"); },
       [v](const std::string& s, std::string* why) {
         if (s == "true" || s == "1")
           *v = true;
         else if (s == "false" || s == "0")
           *v = false;
         else {
           *why = "expected true or false, not '" + s + "'";
           return false;
         }
         return true;
       }});
}

void OptionTable::String(const std::string& path, std::string* v, const std::string& help) {
  Add({path, help, "string", false, [v] { return *v; },
       [v](const std::string& s, std::string*) {
         *v = s;
         return true;
       }});
}

void OptionTable::Doubles(const std::string& path, std::vector<double>* v,
                          const std::string& help) {
  Add({path, help, "doubles", true,
       [v] {
         std::string s;
         for (size_t i = 0; i < v->size(); ++i) {
           if (i) s += ',';
           s += FormatNumber((*v)[i]);
         }
         return s;
       },
       [v](const std::string& s, std::string* why) {
         std::vector<double> out;
         for (const std::string& item : SplitCommas(s)) {
           double d;
           if (!ParseNumber(item, &d) || std::isinf(d)) {
             *why = "expected comma-separated finite numbers, not '" + s + "'";
             return false;
           }
           out.push_back(d);
         }
         *v = std::move(out);
         return true;
       }});
}

const OptionTable::Field* OptionTable::Find(const std::string& path) const {
  for (const Field& f : fields_)
    if (f.path == path) return &f;
  return nullptr;
}

Status OptionTable::Set(const std::string& path, const std::string& text) {
  const Field* f = Find(path);
  if (!f) return Status::Error("unknown option '" + path + "'");
  std::string why;
  if (!f->set(text, &why)) return Status::Error(path + ": " + why);
  return Status::Ok();
}

Status RefuseRepeatedKeys(const YAML::Node& node, const std::string& source) {
  if (node.IsSequence()) {
    for (const YAML::Node& item : node) SDSLAM_RETURN_IF_ERROR(RefuseRepeatedKeys(item, source));
  } else if (node.IsMap()) {
    std::set<std::string> keys;
    for (const auto& kv : node) {
      if (kv.first.IsScalar() && !keys.insert(kv.first.Scalar()).second)
        return Status::Error(source + ":" + std::to_string(kv.first.Mark().line + 1) + ": '" +
                             kv.first.Scalar() + "' given twice in one map");
      SDSLAM_RETURN_IF_ERROR(RefuseRepeatedKeys(kv.second, source));
    }
  }
  return Status::Ok();
}

Status OptionTable::ReadNode(const YAML::Node& node, const std::string& path,
                             const std::string& source, std::set<std::string>* seen) {
  if (node.IsMap()) {
    for (const auto& kv : node) {
      if (!kv.first.IsScalar())
        return Status::Error(source + ": a key under '" + path + "' is not a name");
      const std::string key = kv.first.Scalar();
      SDSLAM_RETURN_IF_ERROR(
          ReadNode(kv.second, path.empty() ? key : path + "." + key, source, seen));
    }
    return Status::Ok();
  }
  if (!seen->insert(path).second)
    return Status::Error(source + ": " + path + ": given twice (once nested, once with dots?)");
  const Field* f = Find(path);
  if (!f) return Status::Error(source + ": unknown option '" + path + "'");
  std::string text;
  if (node.IsSequence()) {
    if (!f->list) return Status::Error(source + ": " + path + ": expected one value, not a list");
    for (size_t i = 0; i < node.size(); ++i) {
      if (!node[i].IsScalar()) return Status::Error(source + ": " + path + ": a list of numbers");
      if (i) text += ',';
      text += node[i].Scalar();
    }
  } else if (node.IsScalar()) {
    text = node.Scalar();
  } else {
    return Status::Error(source + ": " + path + ": no value");
  }
  std::string why;
  if (!f->set(text, &why)) return Status::Error(source + ": " + path + ": " + why);
  return Status::Ok();
}

Status OptionTable::Read(const YAML::Node& map, const std::string& source,
                         const std::string& prefix) {
  if (!map.IsMap()) return Status::Error(source + ": expected a map of options");
  SDSLAM_RETURN_IF_ERROR(RefuseRepeatedKeys(map, source));
  std::set<std::string> seen;
  return ReadNode(map, prefix, source, &seen);
}

namespace {

// The fields' paths as a tree, in the order the fields were added.
// (Names and nodes apart: a pair holding the incomplete PathTree is not portable; a vector of
// it is, since C++17.)
struct PathTree {
  std::vector<std::string> names;
  std::vector<PathTree> nodes;  // nodes[i] is the child called names[i]
  const OptionTable::Field* field = nullptr;
  PathTree* Child(const std::string& name) {
    for (size_t i = 0; i < names.size(); ++i)
      if (names[i] == name) return &nodes[i];
    names.push_back(name);
    nodes.emplace_back();
    return &nodes.back();
  }
};

YAML::Node ToNode(const PathTree& t) {
  if (t.field) {
    if (!t.field->list) return YAML::Node(t.field->get());
    YAML::Node seq(YAML::NodeType::Sequence);
    seq.SetStyle(YAML::EmitterStyle::Flow);
    for (const std::string& item : SplitCommas(t.field->get())) seq.push_back(item);
    return seq;
  }
  YAML::Node map(YAML::NodeType::Map);
  for (size_t i = 0; i < t.names.size(); ++i) map[t.names[i]] = ToNode(t.nodes[i]);
  return map;
}

}  // namespace

YAML::Node OptionTable::ToYaml(const std::string& prefix) const {
  PathTree root;
  for (const Field& f : fields_) {
    if (!UnderPrefix(f.path, prefix)) continue;
    const std::string rel = prefix.empty() ? f.path : f.path.substr(prefix.size() + 1);
    PathTree* t = &root;
    for (size_t start = 0;;) {
      const size_t dot = rel.find('.', start);
      t = t->Child(rel.substr(start, dot == std::string::npos ? dot : dot - start));
      if (dot == std::string::npos) break;
      start = dot + 1;
    }
    t->field = &f;
  }
  return ToNode(root);
}

}  // namespace sdslam
