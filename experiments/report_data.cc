// The data of a run's report page: everything the page draws, computed here so that the page
// only draws (the errors are the evaluator's, the alignment is the ATE's).
#include <array>
#include <cmath>
#include <filesystem>
#include <limits>
#include <map>
#include <memory>
#include <optional>
#include <set>

#include <yaml-cpp/yaml.h>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "eval/evaluate.h"
#include "experiments/frame_source.h"
#include "experiments/progress.h"
#include "experiments/report.h"
#include "experiments/report_encoding.h"
#include "experiments/run_folder.h"
#include "io/csv.h"
#include "io/ply_io.h"
#include "io/run_detail_io.h"
#include "io/sequence.h"

namespace sdslam {

namespace {

namespace fs = std::filesystem;
constexpr float kNaN = std::numeric_limits<float>::quiet_NaN();

// Camera-frame estimate -> the page's 3D frame, for one frame.
struct Placement {
  bool ok = false;
  Sim3 m;
};

void AppendPoint(std::vector<float>* out, const Eigen::Vector3d& p) {
  for (int k = 0; k < 3; ++k) out->push_back(static_cast<float>(p[k]));
}

void AppendPose(std::vector<float>* out, const Eigen::Matrix3d& R, const Eigen::Vector3d& t,
                bool ok) {
  for (int r = 0; r < 3; ++r)
    for (int c = 0; c < 3; ++c) out->push_back(ok ? static_cast<float>(R(r, c)) : kNaN);
  for (int k = 0; k < 3; ++k) out->push_back(ok ? static_cast<float>(t[k]) : kNaN);
}

nlohmann::json OrNull(bool ok, double v) {
  return ok && std::isfinite(v) ? nlohmann::json(v) : nullptr;
}

// The run's optional per-frame timing.csv columns, by frame.
struct TimingRow {
  double stage[6] = {0, 0, 0, 0, 0, 0};
  double total = 0, matched = 0, inliers = 0;
  bool new_template = false;
  std::string reason;
};
const char* kStages[6] = {"pyramid", "lk", "opt1", "search", "opt2", "keyframe"};

Status ReadTiming(const std::string& path, std::map<int, TimingRow>* rows) {
  if (!fs::is_regular_file(path)) return Status::Ok();
  CsvTable t;
  SDSLAM_RETURN_IF_ERROR(t.Read(path));
  int c_frame, c_total, c_matched, c_inlier, c_new, c_stage[6];
  SDSLAM_RETURN_IF_ERROR(t.Column("frame", &c_frame));
  SDSLAM_RETURN_IF_ERROR(t.Column("total_ms", &c_total));
  SDSLAM_RETURN_IF_ERROR(t.Column("matched_fraction", &c_matched));
  SDSLAM_RETURN_IF_ERROR(t.Column("inlier_fraction", &c_inlier));
  SDSLAM_RETURN_IF_ERROR(t.Column("new_template", &c_new));
  for (int k = 0; k < 6; ++k)
    SDSLAM_RETURN_IF_ERROR(t.Column(std::string(kStages[k]) + "_ms", &c_stage[k]));
  const bool has_reason = t.HasColumn("reason");
  int c_reason = -1;
  if (has_reason) SDSLAM_RETURN_IF_ERROR(t.Column("reason", &c_reason));
  for (size_t i = 0; i < t.num_rows(); ++i) {
    long frame, nt;
    TimingRow r;
    SDSLAM_RETURN_IF_ERROR(t.GetInt(i, c_frame, &frame));
    SDSLAM_RETURN_IF_ERROR(t.GetDouble(i, c_total, &r.total));
    SDSLAM_RETURN_IF_ERROR(t.GetDouble(i, c_matched, &r.matched));
    SDSLAM_RETURN_IF_ERROR(t.GetDouble(i, c_inlier, &r.inliers));
    SDSLAM_RETURN_IF_ERROR(t.GetInt(i, c_new, &nt, 0, 1));
    for (int k = 0; k < 6; ++k) SDSLAM_RETURN_IF_ERROR(t.GetDouble(i, c_stage[k], &r.stage[k]));
    r.new_template = nt == 1;
    if (has_reason) r.reason = std::string(t.Field(i, c_reason));
    (*rows)[static_cast<int>(frame)] = r;
  }
  return Status::Ok();
}

// The frames of the run's input for thumbnails: the sequence, or what run.yaml names.
Status OpenThumbnailSource(const RunReportInput& in, std::unique_ptr<FrameSource>* source,
                           std::string* note) {
  if (!in.sequence.empty()) return OpenSequenceSource(in.sequence, false, source);
  std::string images = in.images, video = in.video, calib = in.calib, sequence;
  const std::string yaml = in.run + "/run.yaml";
  if (images.empty() && video.empty() && fs::is_regular_file(yaml)) {
    try {
      const YAML::Node input = YAML::LoadFile(yaml)["config"]["input"];
      if (input) {
        sequence = input["sequence"].as<std::string>("");
        images = input["images"].as<std::string>("");
        video = input["video"].as<std::string>("");
        if (calib.empty()) calib = input["calib"].as<std::string>("");
      }
    } catch (const YAML::Exception& e) {
      return Status::Error(yaml + ": " + e.what());
    }
  }
  Status st;
  if (!sequence.empty() && fs::is_directory(sequence)) {
    // The folder run.yaml names may hold another sequence by now (generated again with other
    // options): its frames would be shown as the run's.
    SequenceReader named;
    if (named.Open(sequence).ok()) {
      if (const Status made_on = CheckRunMadeOn(in.run, named); !made_on.ok()) {
        *note = sequence + " is no longer the sequence the run was made on (" + made_on.message() +
                "): no thumbnails";
        return Status::Ok();
      }
    }
    st = OpenSequenceSource(sequence, false, source);
  } else if (!images.empty() && fs::is_directory(images) && fs::is_regular_file(calib))
    st = OpenImageFolderSource(images, calib, source);
  else if (!video.empty() && fs::is_regular_file(video) && fs::is_regular_file(calib))
    st = OpenVideoSource(video, calib, source);
  else
    *note =
        "the run's input frames were not found (give --images/--video and --calib): no "
        "thumbnails";
  if (!st.ok()) {
    *note = "the run's input could not be opened (" + st.message() + "): no thumbnails";
    source->reset();
  }
  return Status::Ok();
}

}  // namespace

Status BuildRunReport(const RunReportInput& in, nlohmann::json* data) {
  RunData run;
  SDSLAM_RETURN_IF_ERROR(ReadRun(in.run, &run));
  if (run.frames.empty()) return Status::Error(in.run + "/frames.csv: no frames");
  ProgressLine progress("report", in.quiet);
  nlohmann::json& d = *data;
  d = nlohmann::json::object();
  d["format"] = "sdslam report 1";
  d["run"] = in.run;
  d["notes"] = nlohmann::json::array();
  const std::string yaml_path = in.run + "/run.yaml";
  if (fs::is_regular_file(yaml_path)) {
    try {
      const YAML::Node y = YAML::LoadFile(yaml_path);
      d["command"] = y["command"].as<std::string>("");
      d["method"] = y["method"].as<std::string>("");
      d["input"] = y["input"].as<std::string>("");
    } catch (const YAML::Exception& e) {
      return Status::Error(yaml_path + ": " + e.what());
    }
  }
  const int n = static_cast<int>(run.frames.size());
  std::map<int, int> row_of;  // frame number -> row
  for (int i = 0; i < n; ++i) {
    if (!row_of.emplace(run.frames[i].frame, i).second)
      return Status::Error(in.run + "/frames.csv: frame " + std::to_string(run.frames[i].frame) +
                           " appears twice");
  }
  std::map<int, TimingRow> timing;
  SDSLAM_RETURN_IF_ERROR(ReadTiming(in.run + "/timing.csv", &timing));

  // Per-frame table.
  nlohmann::json frame = nlohmann::json::array(), state = nlohmann::json::array(),
                 keyframe = nlohmann::json::array(), tracked = nlohmann::json::array(),
                 inliers = nlohmann::json::array(), new_template = nlohmann::json::array(),
                 matched_f = nlohmann::json::array(), inlier_f = nlohmann::json::array(),
                 total = nlohmann::json::array(), reason = nlohmann::json::array();
  nlohmann::json stages = nlohmann::json::object();
  for (const char* s : kStages) stages[s] = nlohmann::json::array();
  for (const RunFrameRow& f : run.frames) {
    frame.push_back(f.frame);
    state.push_back(TrackingStateName(f.state));
    keyframe.push_back(f.keyframe ? 1 : 0);
    tracked.push_back(f.n_tracked);
    inliers.push_back(f.n_inliers);
    const auto t = timing.find(f.frame);
    const bool has = t != timing.end();
    new_template.push_back(has && t->second.new_template ? 1 : 0);
    matched_f.push_back(OrNull(has, has ? t->second.matched : 0));
    inlier_f.push_back(OrNull(has, has ? t->second.inliers : 0));
    total.push_back(has ? t->second.total : f.ms_total);
    reason.push_back(has ? t->second.reason : "");
    for (int k = 0; k < 6; ++k)
      stages[kStages[k]].push_back(OrNull(has, has ? t->second.stage[k] : 0));
  }
  d["n"] = n;
  d["frames"] = {{"frame", frame},
                 {"state", state},
                 {"keyframe", keyframe},
                 {"n_tracked", tracked},
                 {"n_inliers", inliers},
                 {"new_template", new_template},
                 {"matched_fraction", matched_f},
                 {"inlier_fraction", inlier_f},
                 {"total_ms", total},
                 {"stage_ms", stages},
                 {"reason", reason}};
  d["has_timing"] = !timing.empty();

  // The estimated poses by frame (trajectory.txt is by timestamp).
  std::vector<std::optional<Rigid3d>> est_pose(n);
  {
    size_t j = 0;
    for (int i = 0; i < n && j < run.trajectory.size(); ++i)
      if (std::abs(run.trajectory[j].timestamp - run.frames[i].timestamp) < 1e-5)
        est_pose[i] = run.trajectory[j++].world_from_cam;
  }

  // The ground truth and the evaluation.
  SequenceReader seq;
  EvaluationResult ev;
  std::vector<StampedPose> true_poses;
  const bool truth = !in.sequence.empty();
  d["has_truth"] = truth;
  d["sequence"] = truth ? nlohmann::json(in.sequence) : nlohmann::json(nullptr);
  std::vector<Placement> place(n);
  if (truth) {
    SDSLAM_RETURN_IF_ERROR(seq.Open(in.sequence));
    if (!in.any_sequence) {
      const Status made_on = CheckRunMadeOn(in.run, seq);
      if (!made_on.ok())
        return Status::Error(made_on.message() + "; --any-sequence shows it anyway");
    }
    SDSLAM_RETURN_IF_ERROR(seq.RequireGroundTruth());
    SDSLAM_RETURN_IF_ERROR(EvaluateRun(seq, run, EvaluateOptions(), &ev));
    SDSLAM_RETURN_IF_ERROR(seq.LoadPoses(&true_poses));
    if (static_cast<int>(true_poses.size()) != seq.num_frames())
      return Status::Error(in.sequence +
                           "/groundtruth/poses.txt: " + std::to_string(true_poses.size()) +
                           " poses for " + std::to_string(seq.num_frames()) + " frames");
  }
  d["width"] = 0;
  d["height"] = 0;
  std::map<int, const FrameEvaluation*> eval_of;
  for (const FrameEvaluation& e : ev.frames) eval_of[e.frame] = &e;
  nlohmann::json err_rmse = nlohmann::json::array(), err_sd = nlohmann::json::array(),
                 err_nr = nlohmann::json::array(), scale = nlohmann::json::array(),
                 usable = nlohmann::json::array();
  for (int i = 0; i < n; ++i) {
    const int f = run.frames[i].frame;
    const auto it = eval_of.find(f);
    const FrameEvaluation* e = it == eval_of.end() ? nullptr : it->second;
    const bool ok = e && e->evaluated;
    err_rmse.push_back(OrNull(ok, ok ? 1000 * e->rmse.error_m : 0));
    err_sd.push_back(OrNull(ok, ok ? 1000 * e->sd_defslam.error_m : 0));
    err_nr.push_back(OrNull(ok, ok ? 1000 * e->nr_slam.error_m : 0));
    scale.push_back(OrNull(ok, ok ? e->rmse.scale : 0));
    usable.push_back(e ? e->n_usable : 0);
    // With the truth: the frame's estimate (camera frame) scaled by its rmse-protocol scale and
    // placed at the true camera, the frame in which the error is measured; frames without a
    // scale, by the trajectory's Sim(3) alignment. Without: the estimate as it is.
    if (truth && ok && f < static_cast<int>(true_poses.size())) {
      const Rigid3d& T = true_poses[f].world_from_cam;
      place[i] = {true, {e->rmse.scale, T.R(), T.translation}};
    } else if (truth && est_pose[i] && ev.ate_alignment) {
      const Sim3& a = *ev.ate_alignment;
      place[i] = {true, {a.scale, a.R * est_pose[i]->R(), a * est_pose[i]->translation}};
    } else if (!truth && est_pose[i]) {
      place[i] = {true, {1.0, est_pose[i]->R(), est_pose[i]->translation}};
    }
  }
  d["error_mm"] = {{"rmse", err_rmse}, {"sd_defslam", err_sd}, {"nr_slam", err_nr}};
  d["scale"] = scale;
  d["n_usable"] = usable;
  if (truth) {
    nlohmann::json m;
    m["rmse_mm"] = OrNull(ev.frames_evaluated > 0, ev.rmse_mm);
    m["mean_error_mm"] = OrNull(ev.frames_evaluated > 0, ev.mean_error_mm);
    m["nr_slam_rmse_mm"] = OrNull(ev.frames_evaluated > 0, ev.nr_slam_rmse_mm);
    m["scale_drift"] = OrNull(ev.frames_evaluated > 0, ev.scale_drift);
    m["tracked_fraction"] = ev.tracked_fraction;
    m["frames_evaluated"] = ev.frames_evaluated;
    m["ate_rmse_mm"] = OrNull(ev.ate_rmse_mm.has_value(), ev.ate_rmse_mm.value_or(0));
    d["metrics"] = m;
  }

  // Points: the run's inliers, placed, with their error against the truth (mm, NaN unknown).
  {
    std::vector<float> xyz, err;
    std::vector<int> offset(n + 1, 0);
    std::map<int, std::vector<const RunPointRow*>> by_frame;
    for (const RunPointRow& p : run.points) by_frame[p.frame].push_back(&p);
    for (int i = 0; i < n; ++i) {
      offset[i] = static_cast<int>(err.size());
      const int f = run.frames[i].frame;
      const auto it = by_frame.find(f);
      if (it == by_frame.end() || !place[i].ok) continue;
      cv::Mat depth, mask;
      const auto ei = eval_of.find(f);
      const bool scored = truth && ei != eval_of.end() && ei->second->evaluated;
      if (scored) {
        SDSLAM_RETURN_IF_ERROR(seq.LoadDepth(f, &depth));
        SDSLAM_RETURN_IF_ERROR(seq.LoadMask(f, &mask));
      }
      for (const RunPointRow* p : it->second) {
        if (!p->p_in_cam.allFinite()) continue;
        AppendPoint(&xyz, place[i].m * p->p_in_cam);
        Eigen::Vector3d q;
        float e = kNaN;
        if (scored && GroundTruthPointAt(seq.camera(), depth, mask, p->uv,
                                         EvaluateOptions().depth_agreement, &q))
          e = static_cast<float>(1000 * (q - ei->second->rmse.scale * p->p_in_cam).norm());
        err.push_back(e);
      }
      progress.Update(i + 1, 2 * n);
    }
    offset[n] = static_cast<int>(err.size());
    d["points"] = {{"offset", offset}, {"xyz", Base64Floats(xyz)}, {"error_mm", Base64Floats(err)}};
  }

  // The estimated surface: the template's nodes per tracked frame, placed; faces per template.
  {
    std::vector<RunFrameNodes> nodes;
    const std::string bin = in.run + "/map/nodes.bin", index = in.run + "/map/nodes.csv";
    nlohmann::json templ = nlohmann::json::array(), offset = nlohmann::json::array(),
                   faces = nlohmann::json::object();
    std::vector<float> xyz;
    if (fs::is_regular_file(bin) && fs::is_regular_file(index)) {
      SDSLAM_RETURN_IF_ERROR(ReadNodes(bin, index, &nodes));
    } else {
      d["notes"].push_back(
          "the run folder has no map/nodes.bin (a run made before it existed, "
          "or by sdslam sft): no estimated surface");
    }
    std::map<int, const RunFrameNodes*> nodes_of;
    for (const RunFrameNodes& f : nodes) nodes_of[f.frame] = &f;
    std::map<int, int> template_vertices;
    for (int i = 0; i < n; ++i) {
      const auto it = nodes_of.find(run.frames[i].frame);
      if (it == nodes_of.end() || !place[i].ok) {
        templ.push_back(-1);
        offset.push_back(-1);
        continue;
      }
      const RunFrameNodes& f = *it->second;
      const std::string key = std::to_string(f.template_number);
      if (!faces.contains(key)) {
        char name[64];
        std::snprintf(name, sizeof name, "/map/template_%03d_rest.ply", f.template_number);
        TriangleMesh mesh;
        SDSLAM_RETURN_IF_ERROR(ReadPly(in.run + name, &mesh));
        std::vector<uint32_t> F;
        for (int r = 0; r < mesh.num_faces(); ++r)
          for (int k = 0; k < 3; ++k) F.push_back(static_cast<uint32_t>(mesh.F(r, k)));
        faces[key] = Base64Uints(F);
        template_vertices[f.template_number] = mesh.num_vertices();
      }
      if (template_vertices[f.template_number] != f.nodes.rows())
        return Status::Error(index + ": frame " + std::to_string(f.frame) + " has " +
                             std::to_string(f.nodes.rows()) + " nodes but template " + key +
                             " has " + std::to_string(template_vertices[f.template_number]) +
                             " vertices");
      templ.push_back(f.template_number);
      offset.push_back(static_cast<int>(xyz.size() / 3));
      for (Eigen::Index v = 0; v < f.nodes.rows(); ++v)
        AppendPoint(&xyz, place[i].m * Eigen::Vector3d(f.nodes.row(v)));
    }
    d["surface"] = {
        {"template", templ}, {"offset", offset}, {"faces", faces}, {"xyz", Base64Floats(xyz)}};
  }

  // The true surface (wireframe) and both trajectories with the cameras.
  {
    std::vector<float> true_c, est_c, true_cam, est_cam;
    for (int i = 0; i < n; ++i) {
      const int f = run.frames[i].frame;
      const bool has_true = truth && f < static_cast<int>(true_poses.size());
      if (has_true) {
        const Rigid3d& T = true_poses[f].world_from_cam;
        AppendPoint(&true_c, T.translation);
        AppendPose(&true_cam, T.R(), T.translation, true);
      } else {
        AppendPoint(&true_c, Eigen::Vector3d::Constant(kNaN));
        AppendPose(&true_cam, Eigen::Matrix3d::Zero(), Eigen::Vector3d::Zero(), false);
      }
      const bool has_est = est_pose[i] && (!truth || ev.ate_alignment);
      if (has_est) {
        const Sim3 a = truth ? *ev.ate_alignment : Sim3();
        const Eigen::Vector3d c = a * est_pose[i]->translation;
        AppendPoint(&est_c, c);
        AppendPose(&est_cam, a.R * est_pose[i]->R(), c, true);
      } else {
        AppendPoint(&est_c, Eigen::Vector3d::Constant(kNaN));
        AppendPose(&est_cam, Eigen::Matrix3d::Zero(), Eigen::Vector3d::Zero(), false);
      }
    }
    d["trajectory"] = {{"true", Base64Floats(true_c)},
                       {"estimated", Base64Floats(est_c)},
                       {"true_camera", Base64Floats(true_cam)},
                       {"estimated_camera", Base64Floats(est_cam)}};
    if (truth) {
      TriangleMesh rest;
      SDSLAM_RETURN_IF_ERROR(seq.LoadRestMesh(&rest));
      std::vector<MatrixX3d> vertices;
      SDSLAM_RETURN_IF_ERROR(seq.LoadVertices(rest.num_vertices(), &vertices));
      const ClusteredWireframe wire = ClusterWireframe(rest, in.truth_wireframe_vertices);
      const std::vector<int>& reps = wire.vertices;
      std::vector<uint32_t> e;
      for (const auto& [a, b] : wire.edges) {
        e.push_back(static_cast<uint32_t>(a));
        e.push_back(static_cast<uint32_t>(b));
      }
      std::vector<float> xyz;
      for (int i = 0; i < n; ++i) {
        const MatrixX3d& V = vertices[run.frames[i].frame];
        for (int r : reps) AppendPoint(&xyz, V.row(r).transpose());
      }
      d["truth_mesh"] = {{"vertices", static_cast<int>(reps.size())},
                         {"edges", Base64Uints(e)},
                         {"xyz", Base64Floats(xyz)}};
    }
  }

  // Thumbnails and the associations drawn on them (pixels of the full image).
  {
    std::unique_ptr<FrameSource> source;
    std::string note;
    if (in.thumbnails) SDSLAM_RETURN_IF_ERROR(OpenThumbnailSource(in, &source, &note));
    if (!note.empty()) d["notes"].push_back(note);
    nlohmann::json thumbs = nlohmann::json::array();
    if (source) {
      d["width"] = source->camera().width;
      d["height"] = source->camera().height;
      SourceFrame sf;
      bool got = true;
      int i = 0;
      while (i < n) {
        SDSLAM_RETURN_IF_ERROR(source->Next(&sf, &got));
        if (!got) break;
        if (sf.index < run.frames[i].frame) continue;
        while (i < n && run.frames[i].frame < sf.index) {
          thumbs.push_back(nullptr);
          ++i;
        }
        if (i == n) break;
        cv::Mat small;
        const int w = std::min(in.thumb_width, sf.image.cols);
        cv::resize(sf.image, small, cv::Size(w, std::max(1, sf.image.rows * w / sf.image.cols)), 0,
                   0, cv::INTER_AREA);
        std::vector<uchar> jpg;
        cv::imencode(".jpg", small, jpg, {cv::IMWRITE_JPEG_QUALITY, in.jpeg_quality});
        thumbs.push_back(Base64(jpg.data(), jpg.size()));
        ++i;
        progress.Update(n + i, 2 * n);
      }
      while (static_cast<int>(thumbs.size()) < n) thumbs.push_back(nullptr);
    } else if (truth) {
      d["width"] = seq.camera().width;
      d["height"] = seq.camera().height;
    }
    d["thumbnails"] = thumbs;
    std::vector<RunAssociationRow> assoc;
    const std::string path = in.run + "/associations.csv";
    if (fs::is_regular_file(path))
      SDSLAM_RETURN_IF_ERROR(ReadAssociationsCsv(path, &assoc));
    else
      d["notes"].push_back(
          "the run folder has no associations.csv: no tracked points on the "
          "frames");
    std::vector<float> uv;
    std::vector<uint8_t> kind;  // 0 step-1 inlier, 1 step-2 inlier, 2 rejected
    std::vector<int> offset(n + 1, 0);
    size_t j = 0;
    for (int i = 0; i < n; ++i) {
      offset[i] = static_cast<int>(kind.size());
      while (j < assoc.size() && assoc[j].frame < run.frames[i].frame) ++j;
      for (; j < assoc.size() && assoc[j].frame == run.frames[i].frame; ++j) {
        uv.push_back(static_cast<float>(assoc[j].uv.x()));
        uv.push_back(static_cast<float>(assoc[j].uv.y()));
        kind.push_back(!assoc[j].inlier ? 2 : assoc[j].step == 2 ? 1 : 0);
      }
    }
    offset[n] = static_cast<int>(kind.size());
    d["associations"] = {
        {"offset", offset}, {"uv", Base64Floats(uv)}, {"kind", Base64(kind.data(), kind.size())}};
  }
  progress.Finish();
  return Status::Ok();
}

}  // namespace sdslam
