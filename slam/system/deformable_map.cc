#include "slam/system/deformable_map.h"

#include <algorithm>
#include <cstdio>

namespace sdslam {

void Embedding::Rebuild(const std::vector<MapPoint>& points) {
  emb_.clear();
  ids_.clear();
  slot_of_.assign(points.size(), -1);
  for (const MapPoint& p : points)
    if (p.embedded && p.alive()) {
      slot_of_[Index(p.id)] = static_cast<int>(emb_.size());
      emb_.push_back(p.emb);
      ids_.push_back(p.id);
    }
}

void Embedding::Clear() {
  emb_.clear();
  ids_.clear();
  slot_of_.clear();
}

MapPoint& DeformableMap::AddPoint(MapPoint p) {
  p.id = next_id();
  points_.push_back(std::move(p));
  return points_.back();
}

void DeformableMap::SetTemplate(const TriangleMesh& mesh_in_world) {
  AppendActive(&archived_);
  mesh_ = mesh_in_world;
  tmpl_ = BuildTemplate(mesh_.V, mesh_.F, LaplacianWeights::kMeanValue);
  nodes_ = tmpl_.V_rest;
  has_template_ = true;
  for (MapPoint& p : points_) p.embedded = false;
}

MatrixX3d DeformableMap::NodesInCamera(const Rigid3d& cam_from_world) const {
  MatrixX3d Xc(nodes_.rows(), 3);
  for (int v = 0; v < nodes_.rows(); ++v)
    Xc.row(v) = (cam_from_world * Eigen::Vector3d(nodes_.row(v))).transpose();
  return Xc;
}

void DeformableMap::ClearPoints() {
  points_.clear();
  keyframes_.clear();
}

void DeformableMap::Close() {
  AppendActive(&archived_);
  has_template_ = false;
  points_.clear();
  keyframes_.clear();
  embedding_.Clear();
}

std::vector<std::pair<std::string, TriangleMesh>> DeformableMap::Meshes() const {
  auto out = archived_;
  AppendActive(&out);
  return out;
}

void DeformableMap::AppendActive(std::vector<std::pair<std::string, TriangleMesh>>* meshes) const {
  if (!has_template_) return;
  const int k = static_cast<int>(meshes->size() / 2);
  char name[64];
  std::snprintf(name, sizeof name, "template_%03d_rest", k);
  meshes->emplace_back(name, mesh_);
  TriangleMesh last = mesh_;
  last.V = nodes_;
  std::snprintf(name, sizeof name, "template_%03d_last", k);
  meshes->emplace_back(name, last);
}

std::vector<char> SupportedNodes(const Template& tmpl, const std::vector<int>& observed_faces,
                                 int rings) {
  std::vector<int> faces = observed_faces;
  std::sort(faces.begin(), faces.end());
  faces.erase(std::unique(faces.begin(), faces.end()), faces.end());
  std::vector<char> support(tmpl.V_rest.rows(), 0);
  rings = std::max(0, rings);
  for (int v : GrowZone(tmpl, faces, rings + 1)) support[v] = 1;
  for (int v : GrowZone(tmpl, faces, rings)) support[v] = 2;
  return support;
}

bool FaceSupported(const Template& tmpl, const std::vector<char>& support, int face, bool wide) {
  if (support.size() != static_cast<size_t>(tmpl.num_nodes())) return false;
  for (int k = 0; k < 3; ++k)
    if (support[tmpl.F(face, k)] < (wide ? 1 : 2)) return false;
  return true;
}

}  // namespace sdslam
