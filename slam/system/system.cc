#include "slam/system/system_impl.h"

#include <cstring>

#include "slam/photometric/opencv_lk.h"

namespace sdslam {

// A new patch for a tracked point from this frame (pyramid with gradients), with its face's
// current estimate (camera frame Xc) as the geometry the homographies start from: the patch
// and the triangle then describe the same instant.
// (The DefSLAM mode has no patches: only the geometry is taken.)
void System::Impl::Reanchor(MapPoint* p, const ImagePyramid& pg, const MatrixX3d& Xc) {
  if (!defslam()) {
    ReferencePatch patch;
    if (!MakeReferencePatch(pg, p->uv, o.step1.tracker.lk.window, o.step1.tracker.lk.levels,
                            &patch))
      return;
    p->patch = std::move(patch);
  }
  ++p->anchor;
  p->ref_cam_from_world = cam_from_world;
  for (int k = 0; k < 3; ++k) p->tri_ref[k] = Xc.row(map.faces()(p->emb.face, k)).transpose();
}

// The reference triangle from the shape `V` (world frame) seen from the patch's frame.
void System::Impl::SetTriRef(MapPoint* p, const MatrixX3d& V) {
  for (int k = 0; k < 3; ++k)
    p->tri_ref[k] = p->ref_cam_from_world * Eigen::Vector3d(V.row(map.faces()(p->emb.face, k)));
}

// Drops patches that can no longer be used: untracked points outside the template (and, with
// relocalisation, outside every template of the map). Points of a template keep level 0 (the
// local-map search tracks one level).
void System::Impl::Prune() {
  for (MapPoint& p : map.points()) {
    if (p.tracked || p.pending > 0 || !p.alive()) continue;
    if (!p.embedded && !(reloc && p.stored)) {
      p.Retire();
    } else if (p.patch.levels.size() > 1) {
      p.patch.levels.resize(1);
    }
  }
}

bool System::Impl::MayJoin(int face, bool wide) const {
  return o.join.support_rings < 0 || FaceSupported(map.tmpl(), support, face, wide);
}

// A keyframe: the pose, new keypoints up to max_points, patches, embedding in the template.
int System::Impl::AddKeyFrame(int frame, bool detect, bool first) {
  KeyFrame kf;
  kf.frame = frame;
  kf.template_index = map.active_template();
  kf.cam_from_world = cam_from_world;
  if (map.has_template()) kf.nodes = map.nodes();
  const int kf_index = static_cast<int>(map.keyframes().size());
  int tracked = 0, tracked_in_template = 0;
  std::vector<Eigen::Vector2d> existing;
  for (const MapPoint& p : map.points())
    if (p.tracked) {
      existing.push_back(p.uv);
      kf.ids.push_back(p.id);
      kf.uv.push_back(p.uv);
      ++tracked;
      tracked_in_template += p.embedded;
    }
  // New points join the template (cast onto its estimated shape, which bakes the estimate's
  // error into their embedding) only while the template runs short of tracked points; the
  // others wait, tracked, for the next template. Points that waited join too when it does.
  // In SD mode they join only while the map explains what is seen, or the camera is over
  // ground the template does not cover (JoinOptions::min_map_inliers, lift_outside_above).
  bool embed = map.has_template() && o.join.embed_new_points &&
               (o.join.embed_new_below == 0 || tracked_in_template < o.join.embed_new_below);
  if (embed && !defslam() && o.join.min_map_inliers > 0 &&
      RecentMapInliers() < o.join.min_map_inliers) {
    embed = OffTemplate(o.join.lift_outside_above);
    ++(embed ? stats.join_gate_lifted : stats.join_gate_closed);
  }
  const bool wide = tracked_in_template < o.join.widen_below;
  const LkOptions& lk = o.step1.tracker.lk;
  // This frame's pyramid with gradients (for patches), built once and only when needed.
  ImagePyramid pg;
  auto gradients = [&]() -> const ImagePyramid& {
    if (pg.levels.empty()) pg = BuildPyramid(gray, lk.levels, true);
    return pg;
  };
  const MatrixX3d Xc = embed ? map.NodesInCamera(cam_from_world) : MatrixX3d();
  if (embed) {
    for (MapPoint& p : map.points())
      if (p.tracked && !p.embedded && p.alive() &&
          EmbedByRay(map.faces(), Xc, cam.PixelToNormalized(p.uv), &p.emb) &&
          MayJoin(p.emb.face, wide)) {
        p.embedded = true;
        Reanchor(&p, gradients(), Xc);
      }
  }
  if (defslam()) AddKeyframeDescriptors(orb, o.defslam.max_descriptors, &map);
  auto embed_new = [&](MapPoint* p) {
    if (embed && EmbedByRay(map.faces(), Xc, cam.PixelToNormalized(p->uv), &p->emb) &&
        MayJoin(p->emb.face, wide)) {
      p->embedded = true;
      for (int k = 0; k < 3; ++k) p->tri_ref[k] = Xc.row(map.faces()(p->emb.face, k)).transpose();
    }
  };
  KeypointOptions ko = o.keypoints;
  ko.max_points =
      first ? o.max_points : std::min(ko.max_points, std::max(0, o.max_points - tracked));
  if (detect && defslam()) {
    // New points are this frame's ORB features no point matched.
    for (int i :
         NewPointFeatures(orb, taken, existing, cam, ko.min_distance, ko.border, ko.max_points)) {
      MapPoint p;
      p.descriptor = orb.descriptor(i).clone();
      p.descriptors = {p.descriptor};
      p.angle = orb.keypoint(i).angle;
      p.octave = orb.keypoint(i).octave;
      p.feature = i;
      taken[i] = 1;
      p.ref_keyframe = kf_index;
      p.ref_cam_from_world = cam_from_world;
      p.tracked = true;
      p.uv = orb.uv(i);
      embed_new(&p);
      const MapPoint& added = map.AddPoint(std::move(p));
      kf.ids.push_back(added.id);
      kf.uv.push_back(added.uv);
    }
  } else if (detect) {
    if (ko.max_points > 0) {
      cv::Mat gray8;
      gray.convertTo(gray8, CV_8U);
      for (const Eigen::Vector2d& uv : DetectKeypoints(gray8, mask, existing, ko)) {
        MapPoint p;
        if (!MakeReferencePatch(gradients(), uv, lk.window, lk.levels, &p.patch)) continue;
        p.ref_keyframe = kf_index;
        p.ref_cam_from_world = cam_from_world;
        p.tracked = true;
        p.uv = uv;
        embed_new(&p);
        const MapPoint& added = map.AddPoint(std::move(p));
        kf.ids.push_back(added.id);
        kf.uv.push_back(uv);
      }
    }
  }
  if (reloc) AddPlace(kf_index, kf);
  map.keyframes().push_back(std::move(kf));
  last_kf_frame = frame;
  ++stats.keyframes;
  map.RebuildEmbedding();
  tracked_at_last_kf = 0;
  for (const MapPoint& p : map.points()) tracked_at_last_kf += p.tracked && p.embedded;
  return kf_index;
}

MappingJob System::Impl::MakeJob(int kf_index, bool initial, const DeformableMap* of) const {
  MappingJobContext c;
  c.camera = cam;
  c.generation = generation;
  c.plane_depth = init_depth;
  c.covisible_keyframes = o.mapping.covisible_keyframes;
  c.covisible_min_gap = o.covisible_min_gap;
  const WindowBaOptions& w = o.mapping.window;
  c.window_keyframes =
      w.enabled && (!w.plane_only || (of ? *of : map).plane_template()) ? w.keyframes : 0;
  c.window_first_keyframes = o.mapping.window.first_keyframes;
  // The SD mode's gate on later NRSfM templates (MappingOptions::nrsfm_below_map_inliers): the
  // DefSLAM baseline tries every one by NRSfM, as the original code does (0: never gated).
  if (!defslam()) c.map_inlier_fraction = RecentMapInliers();
  return MakeMappingJob(of ? *of : map, kf_index, initial, c);
}

void System::Impl::Log(const MappingResult& r) {
  char line[512];
  std::snprintf(
      line, sizeof line,
      "keyframe %d (frame %d): %s%s, nrsfm %d/%d points, %d covisible, scale %.4g, alignment "
      "%.0f %% inliers, tilt %.1f deg, %.1f ms%s%s",
      r.keyframe, r.frame, r.ok ? "template by " : "failed",
      r.ok ? TemplateSourceName(r.method) : "", r.nrsfm_solved, r.nrsfm_points, r.covisible_used,
      r.scale, 100 * r.alignment_inliers, r.alignment_tilt_deg, r.ms, r.message.empty() ? "" : ": ",
      r.message.c_str());
  if (r.rest_carried > 0)
    std::snprintf(line + std::strlen(line), sizeof line - std::strlen(line),
                  " (rest shape carried at %d vertices)", r.rest_carried);
  stats.mapping_log.push_back(line);
  stats.mapping_ms_total += r.ms;
  stats.mapping_ms_max = std::max(stats.mapping_ms_max, r.ms);
}

void System::Impl::LogWindow(const MappingResult& r) {
  const WindowBaResult& w = r.window;
  char line[512];
  if (w.ok)
    std::snprintf(line, sizeof line,
                  "keyframe %d (frame %d): window of %zu keyframes adjusted, %d points, %d "
                  "observations, reprojection %.2f -> %.2f px, %.1f ms",
                  r.keyframe, r.frame, r.window_keyframes.size(), w.points, w.observations,
                  w.rms_px_before, w.rms_px_after, w.ms);
  else
    std::snprintf(line, sizeof line, "keyframe %d (frame %d): window not adjusted, %.1f ms: %s",
                  r.keyframe, r.frame, w.ms, w.message.c_str());
  stats.mapping_log.push_back(line);
  stats.mapping_ms_total += w.ms;
  stats.mapping_ms_max = std::max(stats.mapping_ms_max, w.ms);
}

// More than `above` (> 0) of the tracked points lie off the template: their rays miss its
// estimated surface (points in the template count as on it).
bool System::Impl::OffTemplate(double above) const {
  if (above <= 0 || !map.has_template()) return false;
  const MatrixX3d Xc = map.NodesInCamera(cam_from_world);
  int tracked = 0, off = 0;
  for (const MapPoint& p : map.points()) {
    if (!p.tracked) continue;
    ++tracked;
    EmbeddedPoint e;
    off += !p.embedded && !EmbedByRay(map.faces(), Xc, cam.PixelToNormalized(p.uv), &e);
  }
  return off > above * tracked;
}

KeyframeCounts System::Impl::Counts(int frame) const {
  KeyframeCounts c;
  c.frame = frame;
  c.last_keyframe_frame = last_kf_frame;
  c.last_template_frame = last_template_frame;
  c.tracked_at_last_keyframe = tracked_at_last_kf;
  c.templates_made = stats.templates;
  for (const MapPoint& p : map.points()) {
    c.tracked += p.tracked;
    c.tracked_embedded += p.tracked && p.embedded;
  }
  // How much of the template the camera sees: its nodes that project into the image.
  const MatrixX3d& X = map.nodes();
  c.nodes = static_cast<int>(X.rows());
  if (o.keyframe_rule().policy == KeyframePolicy::kAdaptive)
    for (int v = 0; v < X.rows(); ++v) {
      const Eigen::Vector3d pc = cam_from_world * Eigen::Vector3d(X.row(v));
      c.nodes_in_view += pc.z() > 0 && cam.InImage(cam.Project(pc));
    }
  return c;
}

void System::Impl::MaybeKeyFrame(int frame, FrameResult* out) {
  const KeyframeDecision d = DecideKeyframe(o.keyframe_rule(), Counts(frame));
  if (!d.keyframe) return;
  const int kf = AddKeyFrame(frame, true);
  out->keyframe = true;
  if (d.new_template) last_template_frame = frame;
  // A job for a template, or (with the window adjustment) for every keyframe.
  if (!d.new_template && !o.mapping.window.enabled) return;
  MappingJob job = MakeJob(kf, false);
  job.make_template = d.new_template;
  job.template_needed = d.template_needed;
  if (!d.new_template && job.window_views.empty()) return;
  if (!mapper.Submit(std::move(job)) && d.new_template) ++stats.mapping_skipped_busy;
}

void System::Impl::ApplyWindow(const MappingResult& r) {
  const WindowBaResult& w = r.window;
  if (r.window_template != map.active_template()) return;  // the template changed since
  std::vector<KeyFrame>& keyframes = map.keyframes();
  const KeyFrame& last = keyframes[r.window_keyframes.back()];
  if (last.nodes.rows() != map.tmpl().num_nodes()) return;
  // The frames tracked since the window's last keyframe keep their motion and deformation
  // relative to it.
  const Rigid3d cam_from_last = cam_from_world * last.cam_from_world.Inverse();
  MatrixX3d nodes = map.nodes() + (w.nodes.back() - last.nodes);
  cam_from_world = cam_from_last * w.cam_from_world.back();
  for (size_t k = 0; k < r.window_keyframes.size(); ++k) {
    KeyFrame& kf = keyframes[r.window_keyframes[k]];
    kf.cam_from_world = w.cam_from_world[k];
    kf.nodes = w.nodes[k];
  }
  map.SetRestShape(w.rest);
  map.set_nodes(std::move(nodes));
  ++stats.window_adjustments;
}

void System::Impl::TakeMapping(FrameResult* out) {
  std::optional<MappingResult> r = mapper.Take();
  if (!r) return;
  if (r->generation != generation) return;  // made for a map closed since
  if (!r->window_keyframes.empty()) {
    LogWindow(*r);
    if (r->window.ok) ApplyWindow(*r);
  }
  if (!r->template_job) return;
  Log(*r);
  if (r->frame <= start_replaced_at) {
    stats.mapping_log.push_back("keyframe " + std::to_string(r->keyframe) +
                                ": dropped, made against the plane start replaced since");
    return;
  }
  if (!r->ok) {
    ++stats.mapping_failed;
    return;
  }
  if (!defslam() && o.mapping.map_fit_only_when_needed && r->method == TemplateSource::kMapFit &&
      !r->template_needed && !r->map_explains) {
    if (OffTemplate(o.mapping.map_fit_lift_outside_above)) {
      char line[160];
      std::snprintf(line, sizeof line,
                    "keyframe %d: the map-fit template applied though the map explains little: "
                    "more than %.0f %% of the tracked points lie off the current template",
                    r->keyframe, 100 * o.mapping.map_fit_lift_outside_above);
      stats.mapping_log.push_back(line);
      ++stats.map_fit_gate_lifted;
    } else {
      stats.mapping_log.push_back(
          "keyframe " + std::to_string(r->keyframe) +
          ": the map-fit template not applied (the map explains too little of what is "
          "seen, and the current template is in view)");
      ++stats.map_fit_not_applied;
      return;
    }
  }
  ApplyTemplate(*r, o.mapping.reanchor_new_template,
                r->nodes_in_world.rows() > 0 ? &r->nodes_in_world : nullptr);
  out->new_template = true;
}

// This frame's grey image, pyramid and dilated mask.
void System::Impl::PrepareImages(const cv::Mat& image, const cv::Mat& tool_mask) {
  gray = ToGrayFloat(image);
  pyr = BuildPyramid(gray, o.step1.tracker.lk.levels, false);
  if (o.step1.flow_prior && !defslam()) {
    cv::Mat gray8;
    gray.convertTo(gray8, CV_8U);
    previous_pyr8 = std::move(pyr8);
    pyr8 = BuildOpenCvPyramid(gray8, o.step1.tracker.lk);
  }
  if (tool_mask.empty() || o.mask_margin == 0) {
    mask = tool_mask;
  } else {
    const int s = 2 * o.mask_margin + 1;
    cv::dilate(tool_mask, mask, cv::getStructuringElement(cv::MORPH_ELLIPSE, cv::Size(s, s)));
  }
  if (defslam()) {
    cv::Mat gray8;
    gray.convertTo(gray8, CV_8U);
    orb = OrbFeatures::Extract(gray8, mask, o.defslam.orb);
    taken.assign(orb.size(), 0);
  }
}

System::System(const Camera& camera, const SystemOptions& options,
               std::shared_ptr<const Vocabulary> vocabulary) {
  std::string why;
  SDSLAM_CHECK_MSG(options.Check(&why), "invalid SystemOptions: " + why);
  SDSLAM_CHECK_MSG(!options.relocalisation.enabled || (vocabulary && !vocabulary->empty()),
                   "relocalisation needs a vocabulary (or relocalisation.enabled = false)");
  impl_ = std::make_unique<Impl>(camera, options, std::move(vocabulary));
}

System::~System() = default;

const SystemStats& System::stats() const { return impl_->stats; }

void System::Finish() { impl_->mapper.Stop(); }

std::vector<std::pair<std::string, TriangleMesh>> System::MapMeshes() const {
  return impl_->map.Meshes();
}

Status System::Track(int index, double timestamp, const cv::Mat& image, const cv::Mat& mask,
                     FrameResult* out) {
  Impl& m = *impl_;
  const auto t0 = SystemClock::now();
  const std::string where = "frame " + std::to_string(index) + ": ";
  if (image.empty()) return Status::Error(where + "empty image");
  if (image.depth() != CV_8U ||
      (image.channels() != 1 && image.channels() != 3 && image.channels() != 4))
    return Status::Error(where + "expected an 8-bit grey, BGR or BGRA image");
  if (image.cols != m.cam.width || image.rows != m.cam.height)
    return Status::Error(where + "image is " + std::to_string(image.cols) + "x" +
                         std::to_string(image.rows) + " but the calibration says " +
                         std::to_string(m.cam.width) + "x" + std::to_string(m.cam.height));
  if (!mask.empty() && (mask.type() != CV_8UC1 || mask.size() != image.size()))
    return Status::Error(where + "the mask must be 8-bit single-channel and of the image's size");
  *out = FrameResult();
  out->frame = index;
  out->timestamp = timestamp;
  // A map lost for `reinit_after` frames is closed; this frame starts a new one.
  const bool reset = m.initialized && m.o.reinit_after() > 0 && m.lost_run >= m.o.reinit_after();
  if (reset) m.Reset();
  if (m.initialized) m.TakeMapping(out);
  m.PrepareImages(image, mask);
  const auto t1 = SystemClock::now();
  out->ms.pyramid = Ms(t0, t1);
  if (!m.initialized) {
    m.InitFrame(index, out);
  } else {
    m.TrackingFrame(out);
    m.reloc_features = 0;
    if (out->state == TrackingState::kLost && m.reloc && m.map.has_template()) m.Relocalise(out);
    // With relocalisation, a frame counts toward a new map only when it had features to
    // relocalise with (LossOptions::reinit_min_features).
    if (out->state != TrackingState::kLost)
      m.lost_run = 0;
    else if (!m.reloc || m.reloc_features >= m.o.loss.reinit_min_features)
      ++m.lost_run;
    const auto tk = SystemClock::now();
    if (out->state == TrackingState::kOk) m.MaybeKeyFrame(index, out);
    if (m.rival.active) m.UpdateRival(index, out);
    m.Prune();
    out->ms.keyframe = Ms(tk, SystemClock::now());
  }
  if (reset)
    out->reason =
        "new map after " + std::to_string(m.o.reinit_after()) + " lost frames; " + out->reason;
  if (out->has_pose) {
    out->world_from_cam = m.cam_from_world.Inverse();
    if (m.map.has_template()) {
      out->template_number = m.map.active_template_number();
      const MatrixX3d& X = m.map.nodes();
      out->nodes_in_cam.resize(X.rows(), 3);
      for (Eigen::Index i = 0; i < X.rows(); ++i)
        out->nodes_in_cam.row(i) = (m.cam_from_world * Eigen::Vector3d(X.row(i))).transpose();
    }
  }
  out->n_map_points = m.map.embedding().size();
  ++m.stats.frames;
  if (out->state == TrackingState::kOk || out->state == TrackingState::kRelocalized)
    ++m.stats.tracked;
  out->ms.total = Ms(t0, SystemClock::now());
  return Status::Ok();
}

}  // namespace sdslam
