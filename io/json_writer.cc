#include "io/json_writer.h"

#include <cmath>
#include <cstdio>
#include <cstdlib>

#include <nlohmann/json.hpp>

#include "core/status.h"

namespace sdslam {

struct JsonWriter::Impl {
  nlohmann::ordered_json root = nlohmann::ordered_json::object();
  std::vector<nlohmann::ordered_json*> stack{&root};
  nlohmann::ordered_json& top() { return *stack.back(); }
};

JsonWriter::JsonWriter() : impl_(std::make_unique<Impl>()) {}
JsonWriter::~JsonWriter() = default;

void JsonWriter::Value(const std::string& key, double v) {
  if (!std::isfinite(v)) {
    impl_->top()[key] = nullptr;
    return;
  }
  char buf[64];
  std::snprintf(buf, sizeof(buf), "%.10g", v);
  impl_->top()[key] = std::strtod(buf, nullptr);
}

void JsonWriter::Value(const std::string& key, std::optional<double> v) {
  if (v)
    Value(key, *v);
  else
    impl_->top()[key] = nullptr;
}

void JsonWriter::Value(const std::string& key, int v) { impl_->top()[key] = v; }
void JsonWriter::Value(const std::string& key, long v) { impl_->top()[key] = v; }
void JsonWriter::Value(const std::string& key, bool v) { impl_->top()[key] = v; }
void JsonWriter::Value(const std::string& key, const std::string& v) { impl_->top()[key] = v; }

void JsonWriter::BeginObject(const std::string& key) {
  nlohmann::ordered_json& child = impl_->top()[key] = nlohmann::ordered_json::object();
  impl_->stack.push_back(&child);
}

void JsonWriter::EndObject() {
  SDSLAM_CHECK_MSG(impl_->stack.size() > 1, "JsonWriter: EndObject without BeginObject");
  impl_->stack.pop_back();
}

std::string JsonWriter::str() const {
  SDSLAM_CHECK_MSG(impl_->stack.size() == 1, "JsonWriter: an object left open");
  // Invalid UTF-8 in a string (a user's path) is replaced rather than thrown on.
  return impl_->root.dump(2, ' ', false, nlohmann::ordered_json::error_handler_t::replace) + "\n";
}

}  // namespace sdslam
