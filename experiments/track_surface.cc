#include "experiments/track_surface.h"

#include <Eigen/Geometry>
#include <cmath>

namespace sdslam {

Status LoadTrackSurface(const SequenceReader& seq, const std::vector<TrackRow>& rows,
                        int num_tracks, TrackSurface* g) {
  TriangleMesh rest;
  SDSLAM_RETURN_IF_ERROR(seq.LoadRestMesh(&rest));
  SDSLAM_RETURN_IF_ERROR(seq.LoadVertices(rest.num_vertices(), &g->vertices));
  SDSLAM_RETURN_IF_ERROR(seq.LoadPoses(&g->poses));
  g->F = rest.F;
  // Face bounding boxes at frame 0, then an exact point-in-triangle test (the tracks are
  // barycentric points of the mesh, so one face holds each at distance ~0).
  const MatrixX3d& V = g->vertices[0];
  const int nf = static_cast<int>(g->F.rows());
  std::vector<Eigen::AlignedBox3d> boxes(nf);
  for (int f = 0; f < nf; ++f)
    for (int k = 0; k < 3; ++k) boxes[f].extend(Eigen::Vector3d(V.row(g->F(f, k))));
  g->face_of_track.assign(num_tracks, -1);
  for (const TrackRow& r : rows) {
    if (r.frame != 0 || r.track_id < 0 || r.track_id >= num_tracks) continue;
    double best = 1e-4;  // 0.1 mm
    for (int f = 0; f < nf; ++f) {
      if (boxes[f].exteriorDistance(r.p_in_world) > best) continue;
      const Eigen::Vector3d a = V.row(g->F(f, 0)), b = V.row(g->F(f, 1)), c = V.row(g->F(f, 2));
      const Eigen::Vector3d n = (b - a).cross(c - a).normalized();
      const Eigen::Vector3d p = r.p_in_world - n * n.dot(r.p_in_world - a);
      const Eigen::Vector3d v0 = b - a, v1 = c - a, v2 = p - a;
      const double d00 = v0.dot(v0), d01 = v0.dot(v1), d11 = v1.dot(v1), d20 = v2.dot(v0),
                   d21 = v2.dot(v1);
      const double den = d00 * d11 - d01 * d01;
      const double v = (d11 * d20 - d01 * d21) / den, w = (d00 * d21 - d01 * d20) / den;
      if (v < -1e-6 || w < -1e-6 || v + w > 1 + 1e-6) continue;
      const double dist = std::abs(n.dot(r.p_in_world - a));
      if (dist <= best) {
        best = dist;
        g->face_of_track[r.track_id] = f;
      }
    }
  }
  return Status::Ok();
}

bool TrackSurface::NormalInCamera(int track, int frame, Eigen::Vector3d* n) const {
  if (track < 0 || track >= static_cast<int>(face_of_track.size()) || face_of_track[track] < 0)
    return false;
  const int f = face_of_track[track];
  const Rigid3d cam_from_world = poses[frame].world_from_cam.Inverse();
  Eigen::Vector3d x[3];
  for (int k = 0; k < 3; ++k) x[k] = cam_from_world * Eigen::Vector3d(vertices[frame].row(F(f, k)));
  *n = (x[1] - x[0]).cross(x[2] - x[0]).normalized();
  if (n->dot(x[0]) > 0) *n = -*n;
  return true;
}

}  // namespace sdslam
