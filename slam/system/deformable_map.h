// The map of one SD-DefSLAM session (paper section III): the points with their reference
// patches and tracks, the keyframes, the active template (rest shape and current deformed
// nodes, world frame), the embedding that ties points to the template's faces, and the
// templates made before. Points are named by typed ids (`PointId`), dense from 0 in this map.
#pragma once

#include <string>
#include <unordered_map>
#include <utility>
#include <vector>

#include <Eigen/Core>
#include <opencv2/core.hpp>

#include "core/mesh.h"
#include "core/rigid3.h"
#include "slam/deformation/template.h"
#include "slam/photometric/lk_tracker.h"

namespace sdslam {

enum class PointId : long {};
inline long Index(PointId id) { return static_cast<long>(id); }

struct MapPoint {
  PointId id{};
  int ref_keyframe = 0;  // the keyframe that detected it
  ReferencePatch patch;  // empty once the point can no longer be used
  bool tracked = false;  // tracked in the last frame, at `uv`
  // Frames since the point was last an inlier while its track went on (0: an inlier, or not
  // tracked); FrameToFrameOptions::keep_rejected.
  int pending = 0;
  Eigen::Vector2d uv = Eigen::Vector2d::Zero();
  bool embedded = false;  // in the active template, at `emb`
  EmbeddedPoint emb;
  // Its face in the camera frame of the frame its patch was taken in, and that frame's pose:
  // the geometry the step-2 homographies (eq. 3) start from.
  Eigen::Vector3d tri_ref[3] = {Eigen::Vector3d::Zero(), Eigen::Vector3d::Zero(),
                                Eigen::Vector3d::Zero()};
  Rigid3d ref_cam_from_world;
  // The DefSLAM mode's appearance instead of the patch: the descriptors of its keyframe
  // observations, the most distinctive of them, the keypoint angle and level where last matched
  // (the orientation and level checks) and this frame's matched feature (-1: none).
  std::vector<cv::Mat> descriptors;
  cv::Mat descriptor;
  float angle = -1;
  int octave = -1;
  int feature = -1;
  // Incremented whenever the patch (and its reference geometry) is taken anew.
  int anchor = 0;
  // A member of an inactive template of this map (relocalisation may bring it back): kept alive
  // while untracked outside the active template.
  bool stored = false;
  bool alive() const { return !patch.levels.empty() || !descriptor.empty(); }
  // Drops what it is found by: the point can no longer be used.
  void Retire() {
    patch.levels.clear();
    patch.levels.shrink_to_fit();
    descriptors.clear();
    descriptor.release();
  }
};

struct KeyFrame {
  int frame = 0;
  int template_index = -1;  // the map's template active when it was made (-1: none yet)
  Rigid3d cam_from_world;
  std::vector<PointId> ids;         // the points tracked or detected there ...
  std::vector<Eigen::Vector2d> uv;  // ... and where, pixels
  MatrixX3d nodes;  // the active template's estimate there (world frame; empty: none)
};

// The embedded points as the deformable optimiser sees them: slot s is point `id(s)`.
class Embedding {
 public:
  void Rebuild(const std::vector<MapPoint>& points);
  void Clear();
  int size() const { return static_cast<int>(emb_.size()); }
  const std::vector<EmbeddedPoint>& points() const { return emb_; }
  const EmbeddedPoint& operator[](int slot) const { return emb_[slot]; }
  PointId id(int slot) const { return ids_[slot]; }
  // -1 when the point is not in the template.
  int slot(PointId id) const {
    const long i = Index(id);
    return i >= 0 && i < static_cast<long>(slot_of_.size()) ? slot_of_[i] : -1;
  }

 private:
  std::vector<EmbeddedPoint> emb_;
  std::vector<PointId> ids_;
  std::vector<int> slot_of_;
};

// A template of this map with the points embedded in it when it was last active: what
// relocalisation retrieves (paper III-C: the candidate keyframe's template).
struct TemplateRecord {
  int number = 0;     // over the run, as Meshes() names it (template_NNN_*)
  TriangleMesh mesh;  // rest shape, world frame
  Template tmpl;
  MatrixX3d nodes;  // its last estimate (world frame)
  struct Member {
    EmbeddedPoint emb;
    Eigen::Vector3d tri_ref[3];
    int anchor = 0;  // the point's `anchor` when stored: tri_ref is its patch's geometry
  };
  std::unordered_map<long, Member> members;  // by point index; filled when it is deactivated
};

class DeformableMap {
 public:
  std::vector<MapPoint>& points() { return points_; }
  const std::vector<MapPoint>& points() const { return points_; }
  MapPoint& point(PointId id) { return points_[Index(id)]; }
  const MapPoint& point(PointId id) const { return points_[Index(id)]; }
  // Appends `p` under the next id and returns it.
  MapPoint& AddPoint(MapPoint p);
  PointId next_id() const { return PointId{static_cast<long>(points_.size())}; }

  std::vector<KeyFrame>& keyframes() { return keyframes_; }
  const std::vector<KeyFrame>& keyframes() const { return keyframes_; }

  bool has_template() const { return has_template_; }
  const Template& tmpl() const { return tmpl_; }
  const MatrixX3i& faces() const { return tmpl_.F; }
  // The current deformed nodes, world frame (#V x 3).
  const MatrixX3d& nodes() const { return nodes_; }
  void set_nodes(MatrixX3d nodes) { nodes_ = std::move(nodes); }
  // Makes `mesh_in_world` the active template (nodes at rest); the previous one is kept with
  // its members (TemplateRecord). Every point leaves the template; the caller embeds them anew.
  void SetTemplate(const TriangleMesh& mesh_in_world);
  // The templates of this map (the active one's record holds no members until deactivated).
  int num_templates() const { return static_cast<int>(templates_.size()); }
  int active_template() const { return active_; }
  // The active template's number over the run, as Meshes() names it (template_NNN_*); -1 when
  // there is none.
  int active_template_number() const { return has_template_ ? templates_[active_].number : -1; }
  const TemplateRecord& template_record(int k) const { return templates_[k]; }
  // Whether the active template is a plane start (the first map's or one after a loss), which
  // the window adjustment corrects (WindowBaOptions::plane_only); SetTemplate clears it.
  bool plane_template() const { return plane_template_; }
  void set_plane_template(bool plane) { plane_template_ = plane; }
  // Whether point `id` is in template k (the active one: embedded now), and its position there
  // (world frame, that template's last estimate).
  bool InTemplate(int k, PointId id, Eigen::Vector3d* p_world = nullptr) const;
  // Makes template k active again with its members as they were, their reference geometry
  // restored (or, for a patch taken since, the template's rest shape seen from its frame).
  void ActivateTemplate(int k);
  MatrixX3d NodesInCamera(const Rigid3d& cam_from_world) const;
  // The active template's rest shape replaced by `rest_in_world` (same faces): the points keep
  // their embedding; the template's lengths and Laplacians are those of the new shape.
  void SetRestShape(const MatrixX3d& rest_in_world);
  // An embedded point's current position, world frame.
  Eigen::Vector3d PointInWorld(int slot) const {
    return PointOnMesh(tmpl_.F, nodes_, embedding_[slot]);
  }
  Eigen::Vector3d PointInWorld(const EmbeddedPoint& e) const {
    return PointOnMesh(tmpl_.F, nodes_, e);
  }

  const Embedding& embedding() const { return embedding_; }
  void RebuildEmbedding() { embedding_.Rebuild(points_); }

  // Drops the points and keyframes (a restarted initialisation; the template stays).
  void ClearPoints();
  // Closes this map: archives the template and drops everything.
  void Close();
  // Takes over `from`'s archive (its Meshes(), but for this map's own templates) and template
  // numbering: this map goes on as the run's map where `from` stops (an earlier map resumed
  // after relocalisation, or a new one: DeformableMap{} then equals `from` closed).
  void ContinueFrom(const DeformableMap& from);
  // Every template archived so far (rest shape, then its last estimate: template_NNN_rest,
  // template_NNN_last) and the active one, for the run folder's map/.
  std::vector<std::pair<std::string, TriangleMesh>> Meshes() const;

 private:
  void AppendTemplates(std::vector<std::pair<std::string, TriangleMesh>>* meshes) const;
  void StashActive();
  std::vector<MapPoint> points_;
  std::vector<KeyFrame> keyframes_;
  bool has_template_ = false;
  bool plane_template_ = false;
  Template tmpl_;
  TriangleMesh mesh_;
  MatrixX3d nodes_;
  Embedding embedding_;
  std::vector<TemplateRecord> templates_;  // this map's, in the order made
  int active_ = -1;
  int next_number_ = 0;  // the next template's number over the run
  std::vector<std::pair<std::string, TriangleMesh>> archived_;  // closed maps' templates
};

// Which template nodes the last tracked frame supports (paper: new points join where the
// estimate is observed): 2 within `rings` of the faces that hold an inlier observation, 1
// within one ring more, 0 beyond.
std::vector<char> SupportedNodes(const Template& tmpl, const std::vector<int>& observed_faces,
                                 int rings);
// Whether a point may join `face`: all three nodes at support level 2 (1 when `wide`).
// A `support` not made for this many nodes (empty after a loss) supports nothing.
bool FaceSupported(const Template& tmpl, const std::vector<char>& support, int face, bool wide);

}  // namespace sdslam
