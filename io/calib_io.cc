#include "io/calib_io.h"

#include <cmath>
#include <filesystem>

#include <opencv2/core.hpp>

#include "io/atomic_file.h"
#include "io/text_io.h"

namespace sdslam {

namespace {
// The keys, through `read` (which may throw cv::Exception on a malformed document).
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

// A calibration is a short YAML map. Lines that no calibration has are refused before OpenCV's
// parser sees them: OpenCV 4.6's FileStorage loops forever on some malformed documents (the fuzz
// suite found "%YAML:1.0\n---%YAML:1.0\n%-%-\n\n# C# ..."), so directives are allowed only on
// the first line and a document marker only alone on its line.
Status CheckCalibLines(const std::string& path) {
  std::string text;
  SDSLAM_RETURN_IF_ERROR(ReadFileToString(path, &text));
  if (text.size() > (1 << 20)) return Status::Error(path + ": over 1 MB, not a calibration file");
  if (text.find('\0') != std::string::npos)
    return Status::Error(path + ": holds NUL bytes, not a YAML calibration");
  const auto lines = SplitLines(text);
  for (size_t i = 0; i < lines.size(); ++i) {
    const std::string_view l = Trim(lines[i]);
    const std::string where = path + ":" + std::to_string(i + 1);
    if (!l.empty() && l.front() == '%' && i > 0)
      return Status::Error(where + ": a YAML directive ('%...') is allowed only on the first line");
    if (l.rfind("---", 0) == 0) {
      const std::string_view rest = Trim(l.substr(3));
      if (!rest.empty() && rest.front() != '#')
        return Status::Error(where + ": '---' must stand alone on its line");
    }
  }
  return Status::Ok();
}

}  // namespace

Status ReadCalib(const std::string& path, Camera* camera) {
  if (!std::filesystem::is_regular_file(path)) return Status::Error(path + ": no such file");
  SDSLAM_RETURN_IF_ERROR(CheckCalibLines(path));
  cv::FileStorage fs;
  try {
    if (!fs.open(path, cv::FileStorage::READ | cv::FileStorage::FORMAT_YAML))
      return Status::Error(path + ": not a readable OpenCV YAML file");
  } catch (const cv::Exception& e) {
    return Status::Error(path + ": malformed YAML (" + std::string(e.what()) + ")");
  }
  // OpenCV's FileNode throws on a document that is not a map (a list, a scalar): check first.
  try {
    if (!fs.root().isMap())
      return Status::Error(path + ": not a map of Camera.* keys (an OpenCV YAML calibration)");
  } catch (const cv::Exception& e) {
    return Status::Error(path + ": malformed YAML (" + std::string(e.what()) + ")");
  }
  auto read = [&](const char* key, double* value, bool required) -> Status {
    const cv::FileNode n = fs[key];
    if (n.empty() || n.isNone()) {
      if (required) return Status::Error(path + ": missing required key " + key);
      return Status::Ok();
    }
    if (!n.isReal() && !n.isInt()) return Status::Error(path + ": key " + key + " is not a number");
    *value = static_cast<double>(n);
    return Status::Ok();
  };
  try {
    return ReadCalibKeys(path, read, camera);
  } catch (const cv::Exception& e) {
    return Status::Error(path + ": malformed YAML (" + std::string(e.what()) + ")");
  }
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
