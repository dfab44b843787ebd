#include "io/tum_io.h"

#include <cmath>

#include "io/atomic_file.h"
#include "io/text_io.h"

namespace sdslam {

std::string FormatTumLine(double timestamp, const Rigid3d& T) {
  Eigen::Quaterniond q = T.rotation.normalized();
  if (q.w() < 0) q.coeffs() = -q.coeffs();  // one sign, so files compare byte for byte
  std::string s;
  AppendFixed(&s, timestamp, 6);
  for (double v :
       {T.translation.x(), T.translation.y(), T.translation.z(), q.x(), q.y(), q.z(), q.w()}) {
    s += ' ';
    AppendFixed(&s, v, 9);
  }
  s += '\n';
  return s;
}

Status ReadTumTrajectory(const std::string& path, std::vector<StampedPose>* poses) {
  std::string text;
  SDSLAM_RETURN_IF_ERROR(ReadFileToString(path, &text));
  poses->clear();
  const auto lines = SplitLines(text);
  for (size_t i = 0; i < lines.size(); ++i) {
    const std::string_view line = Trim(lines[i]);
    if (line.empty() || line.front() == '#') continue;
    const auto f = SplitFields(line, ' ');
    const std::string where = path + ":" + std::to_string(i + 1);
    if (f.size() != 8)
      return Status::Error(where + ": expected 8 numbers (t tx ty tz qx qy qz qw), found " +
                           std::to_string(f.size()));
    double v[8];
    for (int k = 0; k < 8; ++k)
      if (!ParseDouble(f[k], &v[k]))
        return Status::Error(where + ": not a number: '" + std::string(f[k]) + "'");
    Eigen::Quaterniond q(v[7], v[4], v[5], v[6]);
    // A rotation is a unit quaternion; files round it (9 decimals here, fewer elsewhere), so
    // the norm may be off by a little, never by much.
    const double norm = q.norm();
    if (!(std::abs(norm - 1) <= 1e-2))
      return Status::Error(where + ": the quaternion's norm is " + FormatDouble(norm, 6) +
                           ", not 1 (qx qy qz qw must be a unit quaternion)");
    SDSLAM_RETURN_IF_ERROR(
        CheckTimestamp(where, v[0], poses->empty() ? nullptr : &poses->back().timestamp));
    poses->push_back({v[0], Rigid3d(q.normalized(), Eigen::Vector3d(v[1], v[2], v[3]))});
  }
  return Status::Ok();
}

}  // namespace sdslam
