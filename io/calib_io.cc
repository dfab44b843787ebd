#include "io/calib_io.h"

#include <cmath>
#include <filesystem>
#include <limits>
#include <string_view>

#include <yaml-cpp/yaml.h>

#include "io/atomic_file.h"
#include "io/text_io.h"

namespace sdslam {

namespace {
// A YAML number as OpenCV writes them: decimal, exponent, .inf / .nan (the checks refuse those).
bool ParseYamlNumber(const std::string& s, double* v) {
  const std::string_view t = Trim(s);
  if (t == ".inf" || t == ".Inf" || t == "+.inf") {
    *v = std::numeric_limits<double>::infinity();
    return true;
  }
  if (t == "-.inf" || t == "-.Inf") {
    *v = -std::numeric_limits<double>::infinity();
    return true;
  }
  if (t == ".nan" || t == ".NaN") {
    *v = std::numeric_limits<double>::quiet_NaN();
    return true;
  }
  return ParseDouble(t, v);
}

// The keys, through `read`.
template <typename Read>
Status ReadCalibKeys(const std::string& path, Read& read, Camera* camera) {
  Camera c;
  double w = 0, h = 0;
  SDSLAM_RETURN_IF_ERROR(read("Camera.fx", &c.fx, true));
  SDSLAM_RETURN_IF_ERROR(read("Camera.fy", &c.fy, true));
  SDSLAM_RETURN_IF_ERROR(read("Camera.cx", &c.cx, true));
  SDSLAM_RETURN_IF_ERROR(read("Camera.cy", &c.cy, true));
  SDSLAM_RETURN_IF_ERROR(read("Camera.width", &w, true));
  SDSLAM_RETURN_IF_ERROR(read("Camera.height", &h, true));
  SDSLAM_RETURN_IF_ERROR(read("Camera.k1", &c.k1, false));
  SDSLAM_RETURN_IF_ERROR(read("Camera.k2", &c.k2, false));
  SDSLAM_RETURN_IF_ERROR(read("Camera.p1", &c.p1, false));
  SDSLAM_RETURN_IF_ERROR(read("Camera.p2", &c.p2, false));
  SDSLAM_RETURN_IF_ERROR(read("Camera.k3", &c.k3, false));
  SDSLAM_RETURN_IF_ERROR(read("Camera.fps", &c.fps, false));
  for (const double side : {w, h})
    if (!(side >= 1 && side <= Camera::kMaxImageSide) || side != std::floor(side))
      return Status::Error(path +
                           ": Camera.width and Camera.height must be whole numbers within 1.." +
                           std::to_string(Camera::kMaxImageSide));
  c.width = static_cast<int>(w);
  c.height = static_cast<int>(h);
  std::string why;
  if (!c.Check(&why)) return Status::Error(path + ": " + why);
  *camera = c;
  return Status::Ok();
}

}  // namespace

// Parsed by yaml-cpp, not OpenCV's FileStorage: on malformed documents FileStorage 4.6 can loop
// forever (libFuzzer found two such calibrations; tests/io/hostile_input_test.cc keeps them).
// OpenCV's "%YAML:1.0" first line is not standard YAML and is dropped; OpenCV's `!!opencv-matrix`
// tags on other keys are ordinary tags to yaml-cpp.
Status ReadCalib(const std::string& path, Camera* camera) {
  if (!std::filesystem::is_regular_file(path)) return Status::Error(path + ": no such file");
  std::string text;
  SDSLAM_RETURN_IF_ERROR(ReadFileToString(path, &text));
  if (text.size() > (1 << 20)) return Status::Error(path + ": over 1 MB, not a calibration file");
  if (text.find('\0') != std::string::npos)
    return Status::Error(path + ": holds NUL bytes, not a YAML calibration");
  if (text.rfind("%YAML:", 0) == 0) {
    const size_t eol = text.find('\n');
    text = eol == std::string::npos ? std::string() : "\n" + text.substr(eol + 1);
  }
  YAML::Node doc;
  try {
    doc = YAML::Load(text);
  } catch (const YAML::Exception& e) {
    return Status::Error(path + ":" + std::to_string(e.mark.line + 1) + ": malformed YAML (" +
                         e.msg + ")");
  }
  if (!doc.IsMap())
    return Status::Error(path + ": not a map of Camera.* keys (an OpenCV YAML calibration)");
  auto read = [&](const char* key, double* value, bool required) -> Status {
    const YAML::Node n = doc[key];
    if (!n || n.IsNull()) {
      if (required) return Status::Error(path + ": missing required key " + key);
      return Status::Ok();
    }
    if (!n.IsScalar() || !ParseYamlNumber(n.Scalar(), value))
      return Status::Error(path + ": key " + key + " is not a number");
    return Status::Ok();
  };
  return ReadCalibKeys(path, read, camera);
}

std::string FormatCalib(const Camera& c) {
  std::string s =
      "%YAML:1.0\n---\n# Camera intrinsics (pinhole, pixels; OpenCV distortion model)\n";
  auto num = [&](const char* key, double v) {
    s += std::string(key) + ": " + FormatDouble(v, 10) + "\n";
  };
  num("Camera.fx", c.fx);
  num("Camera.fy", c.fy);
  num("Camera.cx", c.cx);
  num("Camera.cy", c.cy);
  num("Camera.k1", c.k1);
  num("Camera.k2", c.k2);
  num("Camera.p1", c.p1);
  num("Camera.p2", c.p2);
  num("Camera.k3", c.k3);
  s += "Camera.width: " + std::to_string(c.width) + "\n";
  s += "Camera.height: " + std::to_string(c.height) + "\n";
  num("Camera.fps", c.fps);
  return s;
}

Status WriteCalib(const std::string& path, const Camera& camera) {
  return WriteFileAtomic(path, FormatCalib(camera));
}

}  // namespace sdslam
