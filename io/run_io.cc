#include "io/run_io.h"

#include <filesystem>

#include "io/csv.h"
#include "io/text_io.h"

namespace sdslam {

void AppendFrameRow(std::string* out, const RunFrameRow& r) {
  *out += std::to_string(r.frame) + ",";
  AppendFixed(out, r.timestamp, 6);
  *out += std::string(",") + TrackingStateName(r.state) + "," + (r.keyframe ? "1" : "0") + "," +
          std::to_string(r.n_tracked) + "," + std::to_string(r.n_inliers) + "," +
          std::to_string(r.n_map_points) + ",";
  AppendFixed(out, r.ms_total, 3);
  *out += "\n";
}

void AppendPointRow(std::string* out, const RunPointRow& r) {
  *out += std::to_string(r.frame) + "," + std::to_string(r.point_id) + ",";
  AppendFixed(out, r.uv.x(), 4);
  *out += ",";
  AppendFixed(out, r.uv.y(), 4);
  for (int k = 0; k < 3; ++k) {
    *out += ",";
    AppendFixed(out, r.p_in_cam[k], 9);
  }
  *out += "\n";
}

Status ReadFramesCsv(const std::string& path, std::vector<RunFrameRow>* rows) {
  CsvTable t;
  SDSLAM_RETURN_IF_ERROR(t.Read(path));
  int c[8];
  const char* names[8] = {"frame",     "timestamp", "state",        "keyframe",
                          "n_tracked", "n_inliers", "n_map_points", "ms_total"};
  for (int k = 0; k < 8; ++k) SDSLAM_RETURN_IF_ERROR(t.Column(names[k], &c[k]));
  rows->clear();
  for (size_t i = 0; i < t.num_rows(); ++i) {
    RunFrameRow r;
    long frame, kf, a, b, m;
    SDSLAM_RETURN_IF_ERROR(t.GetInt(i, c[0], &frame));
    SDSLAM_RETURN_IF_ERROR(t.GetDouble(i, c[1], &r.timestamp));
    const std::string state(t.Field(i, c[2]));
    if (!ParseTrackingState(state, &r.state))
      return Status::Error(path + ": row " + std::to_string(i + 1) + ": unknown state '" + state +
                           "' (OK, LOST, RELOCALIZED, NOT_INITIALIZED)");
    SDSLAM_RETURN_IF_ERROR(t.GetInt(i, c[3], &kf));
    SDSLAM_RETURN_IF_ERROR(t.GetInt(i, c[4], &a));
    SDSLAM_RETURN_IF_ERROR(t.GetInt(i, c[5], &b));
    SDSLAM_RETURN_IF_ERROR(t.GetInt(i, c[6], &m));
    SDSLAM_RETURN_IF_ERROR(t.GetDouble(i, c[7], &r.ms_total));
    r.frame = static_cast<int>(frame);
    if (!rows->empty() && r.frame <= rows->back().frame)
      return Status::Error(path + ": row " + std::to_string(i + 1) + ": frame " +
                           std::to_string(r.frame) + " after frame " +
                           std::to_string(rows->back().frame) +
                           " (one row per frame, in increasing order)");
    r.keyframe = kf != 0;
    r.n_tracked = static_cast<int>(a);
    r.n_inliers = static_cast<int>(b);
    r.n_map_points = static_cast<int>(m);
    rows->push_back(r);
  }
  return Status::Ok();
}

Status ReadPointsCsv(const std::string& path, std::vector<RunPointRow>* rows) {
  CsvTable t;
  SDSLAM_RETURN_IF_ERROR(t.Read(path));
  int c[7];
  const char* names[7] = {"frame", "point_id", "u", "v", "x", "y", "z"};
  for (int k = 0; k < 7; ++k) SDSLAM_RETURN_IF_ERROR(t.Column(names[k], &c[k]));
  rows->clear();
  rows->reserve(t.num_rows());
  for (size_t i = 0; i < t.num_rows(); ++i) {
    RunPointRow r;
    long frame;
    double v[5];
    SDSLAM_RETURN_IF_ERROR(t.GetInt(i, c[0], &frame));
    SDSLAM_RETURN_IF_ERROR(t.GetInt(i, c[1], &r.point_id));
    for (int k = 0; k < 5; ++k) SDSLAM_RETURN_IF_ERROR(t.GetDouble(i, c[2 + k], &v[k]));
    r.frame = static_cast<int>(frame);
    r.uv = {v[0], v[1]};
    r.p_in_cam = {v[2], v[3], v[4]};
    rows->push_back(r);
  }
  return Status::Ok();
}

Status ReadRun(const std::string& dir, RunData* run) {
  namespace fs = std::filesystem;
  if (!fs::is_directory(dir)) return Status::Error(dir + ": no such run folder");
  run->dir = dir;
  for (const char* f : {"frames.csv", "points.csv"})
    if (!fs::is_regular_file(dir + "/" + f))
      return Status::Error(dir + "/" + f + ": missing (is this a run folder?)");
  SDSLAM_RETURN_IF_ERROR(ReadFramesCsv(dir + "/frames.csv", &run->frames));
  SDSLAM_RETURN_IF_ERROR(ReadPointsCsv(dir + "/points.csv", &run->points));
  run->trajectory.clear();
  if (fs::is_regular_file(dir + "/trajectory.txt"))
    SDSLAM_RETURN_IF_ERROR(ReadTumTrajectory(dir + "/trajectory.txt", &run->trajectory));
  return Status::Ok();
}

}  // namespace sdslam
