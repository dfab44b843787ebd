#include "io/tracks_io.h"

#include <limits>

#include "io/atomic_file.h"
#include "io/text_io.h"

namespace sdslam {

void AppendTrackRow(std::string* out, const TrackRow& r) {
  out->append(std::to_string(r.frame));
  out->push_back(',');
  out->append(std::to_string(r.track_id));
  out->push_back(',');
  AppendFixed(out, r.uv.x(), 6);
  out->push_back(',');
  AppendFixed(out, r.uv.y(), 6);
  out->append(r.visible ? ",1," : ",0,");
  AppendFixed(out, r.p_in_world.x(), 9);
  out->push_back(',');
  AppendFixed(out, r.p_in_world.y(), 9);
  out->push_back(',');
  AppendFixed(out, r.p_in_world.z(), 9);
  out->push_back('\n');
}

Status ReadTracksCsv(const std::string& path, std::vector<TrackRow>* rows) {
  std::string text;
  SDSLAM_RETURN_IF_ERROR(ReadFileToString(path, &text));
  const auto lines = SplitLines(text);
  if (lines.empty())
    return Status::Error(path + ": empty file (expected header " +
                         std::string(kTracksHeader).substr(0, 33) + ")");
  const auto header = SplitFields(lines[0], ',');
  const char* want[] = {"frame", "track_id", "u", "v", "visible", "x", "y", "z"};
  for (int k = 0; k < 8; ++k) {
    if (static_cast<int>(header.size()) <= k || header[k] != want[k])
      return Status::Error(
          path + ": header must start with frame,track_id,u,v,visible,x,y,z; column " +
          std::to_string(k + 1) + " is '" +
          (static_cast<int>(header.size()) > k ? std::string(header[k]) : "") + "'");
  }
  rows->clear();
  rows->reserve(lines.size());
  for (size_t i = 1; i < lines.size(); ++i) {
    if (Trim(lines[i]).empty()) continue;
    const auto f = SplitFields(lines[i], ',');
    const std::string where = path + ":" + std::to_string(i + 1);
    if (f.size() < 8)
      return Status::Error(where + ": expected 8 columns, found " + std::to_string(f.size()));
    TrackRow r;
    long frame, id, vis;
    double v[5];
    if (!ParseInt(f[0], &frame) || !ParseInt(f[1], &id) || !ParseInt(f[4], &vis))
      return Status::Error(where + ": frame, track_id and visible must be integers");
    constexpr long kMax = std::numeric_limits<int>::max();
    if (frame < 0 || frame > kMax || id < 0 || id > kMax || (vis != 0 && vis != 1))
      return Status::Error(where + ": frame and track_id must be within 0.." +
                           std::to_string(kMax) + " and visible 0 or 1");
    const int idx[5] = {2, 3, 5, 6, 7};
    for (int k = 0; k < 5; ++k)
      if (!ParseDouble(f[idx[k]], &v[k]))
        return Status::Error(where + ": not a number: '" + std::string(f[idx[k]]) + "'");
    r.frame = static_cast<int>(frame);
    r.track_id = static_cast<int>(id);
    r.visible = vis != 0;
    r.uv = {v[0], v[1]};
    r.p_in_world = {v[2], v[3], v[4]};
    rows->push_back(r);
  }
  return Status::Ok();
}

}  // namespace sdslam
