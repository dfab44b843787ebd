// Helpers shared by the tests: a temporary folder that removes itself, file comparison.
#pragma once

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <functional>
#include <sstream>
#include <string>

#include <nlohmann/json.hpp>
#include <opencv2/core.hpp>
#include <opencv2/imgproc.hpp>

namespace sdslam::testing {

// Blurred uniform noise stretched to 0..255 (CV_8UC1): corners everywhere, for feature tests.
inline cv::Mat BlurredNoise(int width, int height, int seed, double sigma) {
  cv::Mat noise(height, width, CV_8UC1), img;
  cv::setRNGSeed(seed);
  cv::randu(noise, 0, 255);
  cv::GaussianBlur(noise, img, cv::Size(0, 0), sigma);
  cv::normalize(img, img, 0, 255, cv::NORM_MINMAX);
  return img;
}

class TempDir {
 public:
  TempDir() {
    std::string tmpl = (std::filesystem::temp_directory_path() / "sdslam_test_XXXXXX").string();
    char* p = mkdtemp(tmpl.data());
    path_ = p ? p : "";
  }
  ~TempDir() {
    std::error_code ec;
    if (!path_.empty()) std::filesystem::remove_all(path_, ec);
  }
  const std::string& path() const { return path_; }
  std::string operator/(const std::string& name) const { return path_ + "/" + name; }

 private:
  std::string path_;
};

inline std::string ReadAll(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  std::ostringstream s;
  s << in.rdbuf();
  return s.str();
}

inline void WriteAll(const std::string& path, const std::string& data) {
  std::ofstream out(path, std::ios::binary);
  out << data;
}

// The number at `key` in a JSON text (metrics.json): at the top level, else in the first
// nested object that has it. -1e9 when no object has it as a number, or the text is not JSON
// (the test then fails on the value, saying so).
inline double JsonNumber(const std::string& json, const std::string& key) {
  const nlohmann::json j = nlohmann::json::parse(json, nullptr, false);
  if (j.is_discarded()) return -1e9;
  std::function<double(const nlohmann::json&)> find = [&](const nlohmann::json& o) {
    if (!o.is_object()) return -1e9;
    if (auto it = o.find(key); it != o.end() && it->is_number()) return it->get<double>();
    for (const auto& [k, v] : o.items())
      if (const double d = find(v); d != -1e9) return d;
    return -1e9;
  };
  return find(j);
}

// The parsed JSON file (an empty object when it does not parse).
inline nlohmann::json ReadJson(const std::string& path) {
  std::ifstream in(path);
  nlohmann::json j = nlohmann::json::parse(in, nullptr, false);
  return j.is_discarded() ? nlohmann::json::object() : j;
}

}  // namespace sdslam::testing
