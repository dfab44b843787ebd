#include "slam/system/deformable_map.h"

#include <algorithm>
#include <cstdio>
#include <cstdlib>

#include "core/status.h"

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

void DeformableMap::StashActive() {
  if (active_ < 0) return;
  TemplateRecord& r = templates_[active_];
  r.nodes = nodes_;
  r.members.clear();
  for (MapPoint& p : points_)
    if (p.embedded && p.alive()) {
      TemplateRecord::Member m;
      m.emb = p.emb;
      for (int k = 0; k < 3; ++k) m.tri_ref[k] = p.tri_ref[k];
      m.anchor = p.anchor;
      r.members.emplace(Index(p.id), m);
      p.stored = true;
    }
}

void DeformableMap::SetTemplate(const TriangleMesh& mesh_in_world) {
  StashActive();
  mesh_ = mesh_in_world;
  tmpl_ = BuildTemplate(mesh_.V, mesh_.F, LaplacianWeights::kMeanValue);
  nodes_ = tmpl_.V_rest;
  has_template_ = true;
  plane_template_ = false;
  TemplateRecord r;
  r.number = next_number_++;
  r.mesh = mesh_;
  r.tmpl = tmpl_;
  r.nodes = nodes_;
  templates_.push_back(std::move(r));
  active_ = static_cast<int>(templates_.size()) - 1;
  for (MapPoint& p : points_) p.embedded = false;
}

void DeformableMap::SetRestShape(const MatrixX3d& rest_in_world) {
  SDSLAM_CHECK(has_template_ && rest_in_world.rows() == mesh_.V.rows());
  mesh_.V = rest_in_world;
  tmpl_ = BuildTemplate(mesh_.V, mesh_.F, LaplacianWeights::kMeanValue);
  templates_[active_].mesh = mesh_;
  templates_[active_].tmpl = tmpl_;
}

bool DeformableMap::InTemplate(int k, PointId id, Eigen::Vector3d* p_world) const {
  if (k < 0 || k >= num_templates()) return false;
  if (k == active_) {
    const int slot = embedding_.slot(id);
    if (slot < 0) return false;
    if (p_world) *p_world = PointInWorld(slot);
    return true;
  }
  const TemplateRecord& r = templates_[k];
  const auto it = r.members.find(Index(id));
  if (it == r.members.end() || !point(id).alive()) return false;
  if (p_world) *p_world = PointOnMesh(r.tmpl.F, r.nodes, it->second.emb);
  return true;
}

void DeformableMap::ActivateTemplate(int k) {
  if (k == active_ || k < 0 || k >= num_templates()) return;
  StashActive();
  const TemplateRecord& r = templates_[k];
  mesh_ = r.mesh;
  tmpl_ = r.tmpl;
  nodes_ = r.nodes;
  active_ = k;
  for (MapPoint& p : points_) {
    p.embedded = false;
    const auto it = r.members.find(Index(p.id));
    if (it == r.members.end() || !p.alive()) continue;
    p.embedded = true;
    p.emb = it->second.emb;
    if (it->second.anchor == p.anchor) {
      for (int j = 0; j < 3; ++j) p.tri_ref[j] = it->second.tri_ref[j];
    } else {
      for (int j = 0; j < 3; ++j)
        p.tri_ref[j] =
            p.ref_cam_from_world * Eigen::Vector3d(tmpl_.V_rest.row(tmpl_.F(p.emb.face, j)));
    }
  }
  RebuildEmbedding();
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
  for (TemplateRecord& r : templates_) r.members.clear();
}

void DeformableMap::Close() {
  AppendTemplates(&archived_);
  templates_.clear();
  active_ = -1;
  has_template_ = false;
  plane_template_ = false;
  points_.clear();
  keyframes_.clear();
  embedding_.Clear();
}

void DeformableMap::ContinueFrom(const DeformableMap& from) {
  std::vector<std::pair<std::string, TriangleMesh>> own;
  AppendTemplates(&own);
  archived_.clear();
  for (auto& m : from.Meshes())
    if (std::none_of(own.begin(), own.end(), [&](const auto& o) { return o.first == m.first; }))
      archived_.push_back(std::move(m));
  next_number_ = std::max(next_number_, from.next_number_);
}

std::vector<std::pair<std::string, TriangleMesh>> DeformableMap::Meshes() const {
  auto out = archived_;
  AppendTemplates(&out);
  // By number, rest before last within one (stable): a resumed earlier map's templates come
  // before the archive's later ones. Names are template_NNN_{rest,last}.
  auto number = [](const std::string& name) { return std::atoi(name.c_str() + 9); };
  std::stable_sort(out.begin(), out.end(),
                   [&](const auto& a, const auto& b) { return number(a.first) < number(b.first); });
  return out;
}

void DeformableMap::AppendTemplates(
    std::vector<std::pair<std::string, TriangleMesh>>* meshes) const {
  for (int t = 0; t < num_templates(); ++t) {
    const int k = templates_[t].number;
    char name[64];
    std::snprintf(name, sizeof name, "template_%03d_rest", k);
    meshes->emplace_back(name, templates_[t].mesh);
    TriangleMesh last = templates_[t].mesh;
    last.V = t == active_ ? nodes_ : templates_[t].nodes;
    std::snprintf(name, sizeof name, "template_%03d_last", k);
    meshes->emplace_back(name, last);
  }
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
