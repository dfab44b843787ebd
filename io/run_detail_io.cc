#include "io/run_detail_io.h"

#include <bit>
#include <cmath>
#include <cstring>
#include <limits>

#include "io/atomic_file.h"
#include "io/csv.h"
#include "io/text_io.h"

namespace sdslam {

void AppendAssociationRow(std::string* out, const RunAssociationRow& r) {
  out->append(std::to_string(r.frame)).append(",").append(std::to_string(r.point_id)).append(",");
  AppendFixed(out, r.uv.x(), 3);
  out->append(",");
  AppendFixed(out, r.uv.y(), 3);
  out->append(",").append(std::to_string(r.step)).append(r.inlier ? ",1\n" : ",0\n");
}

Status ReadAssociationsCsv(const std::string& path, std::vector<RunAssociationRow>* rows) {
  CsvTable t;
  SDSLAM_RETURN_IF_ERROR(t.Read(path));
  int c[6];
  const char* names[6] = {"frame", "point_id", "u", "v", "step", "inlier"};
  for (int k = 0; k < 6; ++k) SDSLAM_RETURN_IF_ERROR(t.Column(names[k], &c[k]));
  rows->clear();
  rows->reserve(t.num_rows());
  for (size_t i = 0; i < t.num_rows(); ++i) {
    RunAssociationRow r;
    long frame, step, inlier;
    SDSLAM_RETURN_IF_ERROR(t.GetInt(i, c[0], &frame));
    SDSLAM_RETURN_IF_ERROR(t.GetInt(i, c[1], &r.point_id, 0, std::numeric_limits<long>::max()));
    SDSLAM_RETURN_IF_ERROR(t.GetDouble(i, c[2], &r.uv.x()));
    SDSLAM_RETURN_IF_ERROR(t.GetDouble(i, c[3], &r.uv.y()));
    SDSLAM_RETURN_IF_ERROR(t.GetInt(i, c[4], &step, 1, 2));
    SDSLAM_RETURN_IF_ERROR(t.GetInt(i, c[5], &inlier, 0, 1));
    if (!std::isfinite(r.uv.x()) || !std::isfinite(r.uv.y()))
      return Status::Error(path + ": row " + std::to_string(i + 1) + ": u, v must be finite");
    r.frame = static_cast<int>(frame);
    r.step = static_cast<int>(step);
    r.inlier = inlier == 1;
    rows->push_back(r);
  }
  return Status::Ok();
}

void FormatNodes(const std::vector<RunFrameNodes>& frames, std::string* bin, std::string* index) {
  static_assert(std::endian::native == std::endian::little, "nodes.bin is little-endian");
  bin->clear();
  *index = kNodesIndexHeader;
  long offset = 0;
  for (const RunFrameNodes& f : frames) {
    const long n = static_cast<long>(f.nodes.rows());
    index->append(std::to_string(f.frame))
        .append(",")
        .append(std::to_string(f.template_number))
        .append(",")
        .append(std::to_string(offset))
        .append(",")
        .append(std::to_string(n))
        .append("\n");
    for (long i = 0; i < n; ++i)
      for (int k = 0; k < 3; ++k) {
        const float v = static_cast<float>(f.nodes(i, k));
        bin->append(reinterpret_cast<const char*>(&v), sizeof v);
      }
    offset += n;
  }
}

Status ReadNodes(const std::string& bin_path, const std::string& index_path,
                 std::vector<RunFrameNodes>* frames) {
  std::string data;
  SDSLAM_RETURN_IF_ERROR(ReadFileToString(bin_path, &data));
  CsvTable t;
  SDSLAM_RETURN_IF_ERROR(t.Read(index_path));
  int c[4];
  const char* names[4] = {"frame", "template", "offset", "vertices"};
  for (int k = 0; k < 4; ++k) SDSLAM_RETURN_IF_ERROR(t.Column(names[k], &c[k]));
  const long file_vertices = static_cast<long>(data.size() / (3 * sizeof(float)));
  if (data.size() % (3 * sizeof(float)) != 0)
    return Status::Error(bin_path + ": " + std::to_string(data.size()) +
                         " bytes, not a whole number of float32 x 3 vertices");
  frames->clear();
  long end = 0;
  for (size_t i = 0; i < t.num_rows(); ++i) {
    long frame, templ, offset, n;
    SDSLAM_RETURN_IF_ERROR(t.GetInt(i, c[0], &frame));
    SDSLAM_RETURN_IF_ERROR(t.GetInt(i, c[1], &templ));
    SDSLAM_RETURN_IF_ERROR(t.GetInt(i, c[2], &offset, 0, std::numeric_limits<long>::max()));
    SDSLAM_RETURN_IF_ERROR(t.GetInt(i, c[3], &n, 1));
    const std::string row = index_path + ": row " + std::to_string(i + 1) + ": ";
    if (offset < end)
      return Status::Error(row + "offset " + std::to_string(offset) +
                           " overlaps the previous frame's vertices (they end at " +
                           std::to_string(end) + ")");
    if (offset + n > file_vertices)
      return Status::Error(row + "vertices " + std::to_string(offset) + ".." +
                           std::to_string(offset + n) + " are beyond " + bin_path + " (" +
                           std::to_string(file_vertices) + " vertices)");
    if (!frames->empty() && frame <= frames->back().frame)
      return Status::Error(row + "frames must increase");
    RunFrameNodes f;
    f.frame = static_cast<int>(frame);
    f.template_number = static_cast<int>(templ);
    f.nodes.resize(n, 3);
    const char* p = data.data() + offset * 3 * sizeof(float);
    for (long v = 0; v < n; ++v)
      for (int k = 0; k < 3; ++k) {
        float x;
        std::memcpy(&x, p, sizeof x);
        p += sizeof x;
        if (!std::isfinite(x))
          return Status::Error(bin_path + ": frame " + std::to_string(frame) +
                               " holds a coordinate that is not a finite number");
        f.nodes(v, k) = x;
      }
    end = offset + n;
    frames->push_back(std::move(f));
  }
  return Status::Ok();
}

}  // namespace sdslam
