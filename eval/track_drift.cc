#include "eval/track_drift.h"

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <limits>
#include <optional>
#include <string>

#include "core/mesh.h"
#include "core/rigid3.h"
#include "io/tum_io.h"

namespace sdslam {
namespace {

// Where a point of the image meets the true surface of one frame: a face and the barycentric
// weights of the material point on it (perspective-correct).
struct Material {
  int face = -1;
  double w[3] = {0, 0, 0};
};

double Quantile(std::vector<double> v, double q) {
  const size_t k = std::min(v.size() - 1, static_cast<size_t>(q * (v.size() - 1) + 0.5));
  std::nth_element(v.begin(), v.begin() + static_cast<long>(k), v.end());
  return v[k];
}

// The faces of the surface of one frame projected into the image, bucketed by 16-pixel cells.
class ProjectedSurface {
 public:
  ProjectedSurface(const Camera& cam, const TriangleMesh& mesh, const MatrixX3d& world_vertices,
                   const Rigid3d& cam_from_world)
      : cam_(cam), mesh_(mesh) {
    const int nv = mesh.num_vertices();
    uv_.resize(nv);
    z_.resize(nv);
    for (int i = 0; i < nv; ++i) {
      const Eigen::Vector3d p = cam_from_world * Eigen::Vector3d(world_vertices.row(i));
      z_[i] = p.z();
      uv_[i] = p.z() > 1e-9 ? cam.Project(p) : Eigen::Vector2d::Constant(NAN);
    }
    cols_ = (cam.width + kCell - 1) / kCell;
    rows_ = (cam.height + kCell - 1) / kCell;
    cells_.assign(static_cast<size_t>(cols_) * rows_, {});
    for (int f = 0; f < mesh.num_faces(); ++f) {
      double lo_u = INFINITY, lo_v = INFINITY, hi_u = -INFINITY, hi_v = -INFINITY;
      bool ok = true;
      for (int k = 0; k < 3; ++k) {
        const Eigen::Vector2d& q = uv_[mesh.F(f, k)];
        ok = ok && std::isfinite(q.x()) && std::isfinite(q.y());
        lo_u = std::min(lo_u, q.x()), hi_u = std::max(hi_u, q.x());
        lo_v = std::min(lo_v, q.y()), hi_v = std::max(hi_v, q.y());
      }
      if (!ok || hi_u < 0 || hi_v < 0 || lo_u > cam.width || lo_v > cam.height) continue;
      const int c0 = std::max(0, static_cast<int>(lo_u) / kCell);
      const int c1 = std::min(cols_ - 1, static_cast<int>(hi_u) / kCell);
      const int r0 = std::max(0, static_cast<int>(lo_v) / kCell);
      const int r1 = std::min(rows_ - 1, static_cast<int>(hi_v) / kCell);
      for (int r = r0; r <= r1; ++r)
        for (int c = c0; c <= c1; ++c) cells_[static_cast<size_t>(r) * cols_ + c].push_back(f);
    }
  }

  // The nearest face under pixel uv, or face -1.
  Material At(const Eigen::Vector2d& uv) const {
    Material best;
    if (!(uv.x() >= 0 && uv.y() >= 0 && uv.x() < cam_.width && uv.y() < cam_.height)) return best;
    double best_z = INFINITY;
    const int c = static_cast<int>(uv.x()) / kCell, r = static_cast<int>(uv.y()) / kCell;
    for (int f : cells_[static_cast<size_t>(r) * cols_ + c]) {
      const int i0 = mesh_.F(f, 0), i1 = mesh_.F(f, 1), i2 = mesh_.F(f, 2);
      const Eigen::Vector2d a = uv_[i0], e1 = uv_[i1] - a, e2 = uv_[i2] - a, d = uv - a;
      const double det = e1.x() * e2.y() - e1.y() * e2.x();
      if (std::abs(det) < 1e-12) continue;
      const double b1 = (d.x() * e2.y() - d.y() * e2.x()) / det;
      const double b2 = (e1.x() * d.y() - e1.y() * d.x()) / det;
      const double b0 = 1 - b1 - b2;
      constexpr double kEps = -1e-9;
      if (b0 < kEps || b1 < kEps || b2 < kEps) continue;
      // Image-space weights to the face's own (perspective-correct): w_k ~ b_k / z_k.
      const double q0 = b0 / z_[i0], q1 = b1 / z_[i1], q2 = b2 / z_[i2], s = q0 + q1 + q2;
      if (!(s > 0)) continue;
      const double z = 1 / s;
      if (z < best_z) {
        best_z = z;
        best.face = f;
        best.w[0] = q0 / s, best.w[1] = q1 / s, best.w[2] = q2 / s;
      }
    }
    return best;
  }

 private:
  static constexpr int kCell = 16;
  const Camera& cam_;
  const TriangleMesh& mesh_;
  std::vector<Eigen::Vector2d> uv_;
  std::vector<double> z_;
  int cols_ = 0, rows_ = 0;
  std::vector<std::vector<int>> cells_;
};

}  // namespace

Status EvaluateTrackDrift(const SequenceReader& seq, const RunData& run, TrackDriftResult* r) {
  *r = TrackDriftResult();
  std::error_code ec;
  if (!std::filesystem::exists(seq.dir() + "/groundtruth/mesh/rest.ply", ec)) return Status::Ok();
  TriangleMesh mesh;
  SDSLAM_RETURN_IF_ERROR(seq.LoadRestMesh(&mesh));
  const int nv = mesh.num_vertices();
  for (int f = 0; f < mesh.num_faces(); ++f)
    for (int k = 0; k < 3; ++k)
      if (mesh.F(f, k) < 0 || mesh.F(f, k) >= nv)
        return Status::Error(seq.dir() + "/groundtruth/mesh/rest.ply: face " + std::to_string(f) +
                             " names vertex " + std::to_string(mesh.F(f, k)) + " of " +
                             std::to_string(nv));
  VertexFrameReader vertices;
  SDSLAM_RETURN_IF_ERROR(vertices.Open(seq, nv));
  std::vector<StampedPose> poses;
  SDSLAM_RETURN_IF_ERROR(seq.LoadPoses(&poses));
  if (static_cast<int>(poses.size()) != seq.num_frames())
    return Status::Error(seq.dir() + "/groundtruth/poses.txt: " + std::to_string(poses.size()) +
                         " poses for " + std::to_string(seq.num_frames()) + " frames");
  r->available = true;
  const Camera& cam = seq.camera();

  // Each point's observations in frame order; then, per frame, (point, index of the
  // observation): index 0 fixes the material point, the others are compared with it.
  std::map<long, std::vector<const RunPointRow*>> by_point;
  for (const RunPointRow& p : run.points) {
    if (p.frame < 0 || p.frame >= seq.num_frames())
      return Status::Error(run.dir + "/points.csv: frame " + std::to_string(p.frame) +
                           " does not exist in " + seq.dir());
    by_point[p.point_id].push_back(&p);
  }
  std::map<int, std::vector<std::pair<long, size_t>>> by_frame;
  for (auto& [id, obs] : by_point) {
    std::stable_sort(obs.begin(), obs.end(), [](const RunPointRow* a, const RunPointRow* b) {
      return a->frame < b->frame;
    });
    for (size_t k = 0; k < obs.size(); ++k) by_frame[obs[k]->frame].emplace_back(id, k);
  }

  // One pass over the frames (one frame of vertices in memory): a first observation cast onto
  // that frame's surface gives the point's material point, a later one is compared with where
  // the truth moves it.
  std::map<long, Material> material;
  std::map<int, std::vector<double>> errors;
  MatrixX3d V;
  for (const auto& [t, items] : by_frame) {
    SDSLAM_RETURN_IF_ERROR(vertices.Read(t, &V));
    const Rigid3d cam_from_world = poses[t].world_from_cam.Inverse();
    std::optional<ProjectedSurface> surface;
    cv::Mat mask;
    for (const auto& [id, k] : items) {
      const RunPointRow& ob = *by_point[id][k];
      if (k == 0) {
        if (!surface) {
          surface.emplace(cam, mesh, V, cam_from_world);
          SDSLAM_RETURN_IF_ERROR(seq.LoadMask(t, &mask));
        }
        const Eigen::Vector2d uv = ob.uv;
        const int x = std::isfinite(uv.x()) ? static_cast<int>(std::lround(uv.x())) : -1;
        const int y = std::isfinite(uv.y()) ? static_cast<int>(std::lround(uv.y())) : -1;
        const bool on_tool = !mask.empty() && x >= 0 && y >= 0 && x < mask.cols && y < mask.rows &&
                             mask.at<uint8_t>(y, x) != 0;
        const Material m = on_tool ? Material() : surface->At(uv);
        if (m.face < 0)
          ++r->points_skipped;
        else
          material[id] = m;
        continue;
      }
      const auto it = material.find(id);
      if (it == material.end()) continue;
      const Material& m = it->second;
      Eigen::Vector3d X = Eigen::Vector3d::Zero();
      for (int j = 0; j < 3; ++j) X += m.w[j] * Eigen::Vector3d(V.row(mesh.F(m.face, j)));
      const Eigen::Vector3d p = cam_from_world * X;
      // Behind the camera, or a non-finite observation: as far off as can be.
      double e = std::numeric_limits<double>::infinity();
      if (p.z() > 1e-9 && ob.uv.allFinite()) e = (cam.Project(p) - ob.uv).norm();
      errors[t].push_back(e);
    }
  }
  r->points = static_cast<long>(material.size());
  std::vector<double> all;
  for (const auto& [t, es] : errors) {
    TrackDriftFrame f;
    f.observations = static_cast<int>(es.size());
    f.median_px = Quantile(es, 0.5);
    f.off_4px_fraction = static_cast<double>(std::count_if(
                             es.begin(), es.end(), [](double e) { return e > kTrackDriftPx; })) /
                         es.size();
    r->frames[t] = f;
    all.insert(all.end(), es.begin(), es.end());
  }
  r->observations = static_cast<long>(all.size());
  if (!all.empty()) {
    r->median_px = Quantile(all, 0.5);
    r->p90_px = Quantile(all, 0.9);
    r->off_4px_fraction = static_cast<double>(std::count_if(
                              all.begin(), all.end(), [](double e) { return e > kTrackDriftPx; })) /
                          all.size();
  }
  return Status::Ok();
}

}  // namespace sdslam
