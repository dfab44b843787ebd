#include "slam/system/orb_steps.h"

#include <algorithm>
#include <numeric>

namespace sdslam {

namespace {

// Writes the matches into the points: tracked at the feature, or not tracked.
int Apply(const OrbFeatures& f, const std::vector<PointId>& ids, const std::vector<int>& match,
          const TrackingImage& image, DeformableMap* map, bool untrack_unmatched) {
  int n = 0;
  for (size_t k = 0; k < ids.size(); ++k) {
    MapPoint& p = map->point(ids[k]);
    if (match[k] >= 0 && !image.Masked(f.uv(match[k]))) {
      p.tracked = true;
      p.uv = f.uv(match[k]);
      p.angle = f.keypoint(match[k]).angle;
      p.octave = f.keypoint(match[k]).octave;
      p.feature = match[k];
      ++n;
    } else if (untrack_unmatched) {
      p.tracked = false;
      p.feature = -1;
    }
  }
  return n;
}

}  // namespace

int MatchFrameToFrame(const DefslamOptions& o, const OrbFeatures& f, const TrackingImage& image,
                      const Rigid3d& cam_from_world, DeformableMap* map, std::vector<char>* taken) {
  std::vector<PointId> ids;
  std::vector<ProjectionQuery> q;
  const Embedding& emb = map->embedding();
  for (MapPoint& p : map->points()) {
    p.feature = -1;
    if (!p.tracked) continue;
    Eigen::Vector2d uv = p.uv;
    const int slot = emb.slot(p.id);
    if (map->has_template() && p.embedded && slot >= 0) {
      const Eigen::Vector3d pc = cam_from_world * map->PointInWorld(slot);
      if (pc.z() > 0) uv = image.camera.Project(pc);
    }
    ids.push_back(p.id);
    q.push_back({uv, p.descriptor, p.angle, p.octave});
  }
  // DefSLAM's motion-model search: the window, and a wider one when too few matched.
  std::vector<char> before = *taken;
  std::vector<int> match = MatchByProjection(f, q, o.window_px, o.match, taken);
  const int n =
      static_cast<int>(std::count_if(match.begin(), match.end(), [](int i) { return i >= 0; }));
  if (n < o.widen_below && o.wide_window_px > o.window_px) {
    *taken = std::move(before);
    match = MatchByProjection(f, q, o.wide_window_px, o.match, taken);
  }
  return Apply(f, ids, match, image, map, true);
}

LocalMapSearch SearchLocalMapByProjection(const DefslamOptions& o, const OrbFeatures& f,
                                          const TrackingImage& image, DeformableMap* map,
                                          const Rigid3d& cam_from_world, const MatrixX3d& nodes,
                                          std::vector<char>* taken) {
  LocalMapSearch s;
  const Embedding& emb = map->embedding();
  std::vector<PointId> ids;
  std::vector<ProjectionQuery> q;
  s.in_local_map.assign(emb.size(), 0);
  for (int e = 0; e < emb.size(); ++e) {
    const MapPoint& p = map->point(emb.id(e));
    Eigen::Vector3d tri[3];
    Eigen::Vector2d uv;
    if (!ProjectLocalMapPoint(image.camera, map->faces(), p, cam_from_world, nodes, 0, &uv, tri))
      continue;
    ++s.in_view;
    s.in_local_map[e] = 1;
    if (p.tracked || p.descriptor.empty() || image.Masked(uv)) continue;
    ids.push_back(p.id);
    q.push_back({uv, p.descriptor, p.angle, p.octave});
  }
  const std::vector<int> match = MatchByProjection(f, q, o.local_window_px, o.local_match, taken);
  for (size_t k = 0; k < ids.size(); ++k) {
    if (match[k] < 0 || image.Masked(f.uv(match[k]))) continue;
    MapPoint& p = map->point(ids[k]);
    p.feature = match[k];
    p.angle = f.keypoint(match[k]).angle;
    p.octave = f.keypoint(match[k]).octave;
    s.found.emplace_back(p.id, f.uv(match[k]));
  }
  return s;
}

void AddKeyframeDescriptors(const OrbFeatures& f, int max_descriptors, DeformableMap* map) {
  for (MapPoint& p : map->points()) {
    if (!p.tracked || p.feature < 0 || p.feature >= f.size()) continue;
    p.descriptors.push_back(f.descriptor(p.feature).clone());
    if (static_cast<int>(p.descriptors.size()) > max_descriptors)
      p.descriptors.erase(p.descriptors.begin());
    p.descriptor = DistinctiveDescriptor(p.descriptors);
  }
}

std::vector<int> NewPointFeatures(const OrbFeatures& f, const std::vector<char>& taken,
                                  const std::vector<Eigen::Vector2d>& existing, const Camera& cam,
                                  double min_distance, int border, int count) {
  std::vector<int> order(f.size());
  std::iota(order.begin(), order.end(), 0);
  std::stable_sort(order.begin(), order.end(),
                   [&](int a, int b) { return f.keypoint(a).response > f.keypoint(b).response; });
  // Occupancy on a grid of min_distance cells: neighbours are checked exactly.
  const double cell = std::max(1.0, min_distance);
  const int gw = static_cast<int>(cam.width / cell) + 1,
            gh = static_cast<int>(cam.height / cell) + 1;
  std::vector<std::vector<Eigen::Vector2d>> grid(static_cast<size_t>(gw) * gh);
  auto cell_of = [&](const Eigen::Vector2d& uv, int* cx, int* cy) {
    *cx = std::clamp(static_cast<int>(uv.x() / cell), 0, gw - 1);
    *cy = std::clamp(static_cast<int>(uv.y() / cell), 0, gh - 1);
  };
  auto add = [&](const Eigen::Vector2d& uv) {
    int cx, cy;
    cell_of(uv, &cx, &cy);
    grid[cy * gw + cx].push_back(uv);
  };
  auto free_at = [&](const Eigen::Vector2d& uv) {
    int cx, cy;
    cell_of(uv, &cx, &cy);
    for (int y = std::max(0, cy - 1); y <= std::min(gh - 1, cy + 1); ++y)
      for (int x = std::max(0, cx - 1); x <= std::min(gw - 1, cx + 1); ++x)
        for (const Eigen::Vector2d& e : grid[y * gw + x])
          if ((e - uv).norm() < min_distance) return false;
    return true;
  };
  for (const Eigen::Vector2d& e : existing) add(e);
  std::vector<int> out;
  for (int i : order) {
    if (static_cast<int>(out.size()) >= count) break;
    if (!taken.empty() && taken[i]) continue;
    const Eigen::Vector2d uv = f.uv(i);
    if (!cam.InImage(uv, border) || !free_at(uv)) continue;
    add(uv);
    out.push_back(i);
  }
  return out;
}

}  // namespace sdslam
