#include "slam/system/system_impl.h"

namespace sdslam {

// This frame's ORB features for relocalisation (the DefSLAM mode's own, extracted already).
OrbFeatures System::Impl::RelocFeatures() const {
  if (defslam()) return orb;
  cv::Mat gray8;
  gray.convertTo(gray8, CV_8U);
  return OrbFeatures::Extract(gray8, mask, o.relocalisation.orb);
}

// The keyframe into the place database, its features linked to the points tracked there:
// the DefSLAM mode's own matches, or the closest feature to each point.
void System::Impl::AddPlace(int kf_index, const KeyFrame& kf) {
  const OrbFeatures f = RelocFeatures();
  std::vector<long> link(f.size(), -1);
  if (defslam()) {
    for (const MapPoint& p : map.points())
      if (p.tracked && p.feature >= 0 && p.feature < f.size()) link[p.feature] = Index(p.id);
  } else {
    std::vector<std::pair<long, Eigen::Vector2d>> pts;
    for (size_t i = 0; i < kf.ids.size(); ++i) pts.emplace_back(Index(kf.ids[i]), kf.uv[i]);
    link =
        LinkFeaturesToPoints(f, pts, o.relocalisation.link_px, o.relocalisation.orb.scale_factor);
  }
  reloc->AddKeyframe(kf_index, f, link);
}

// Step 2's optimisation rounds, from step 1's solution.
SftOptions System::Impl::RefineOptions() const {
  SftOptions refine = o.sft;
  refine.outlier_thresholds_px = o.step2.refine_thresholds_px;
  refine.iterations_per_round = o.step2.refine_iterations;
  return refine;
}

// LOST: place recognition over the keyframes, PnP on a candidate's map points, the deformable
// optimisation on the template that holds most of them from that pose, then step 2 from
// there and the optimisation again (paper III-C). Returns whether the frame is RELOCALIZED.
bool System::Impl::Relocalise(FrameResult* out) {
  const auto t0 = SystemClock::now();
  const OrbFeatures f = RelocFeatures();
  reloc_features = f.size();
  ++stats.relocalisation_attempts;
  std::string why = "no candidate keyframe";
  // What the failed tracking left tracked (the next frame's step 1 starts from it), restored
  // when relocalisation fails too.
  std::vector<std::pair<char, Eigen::Vector2d>> left;
  for (MapPoint& p : map.points()) {
    left.emplace_back(p.tracked, p.uv);
    p.tracked = false;
  }
  bool done = RelocaliseInMap(f, out, &why);
  // Then the maps closed after earlier losses, newest first: the view may have come back over
  // tissue only one of them holds.
  const long end_current = EndId();
  for (size_t k = earlier_maps.size(); !done && k-- > 0;) {
    SwapWithEarlier(k);
    const long points_before = static_cast<long>(map.points().size());
    for (MapPoint& p : map.points()) p.tracked = false;
    std::string why_k = "no candidate keyframe";
    if (!RelocaliseInMap(f, out, &why_k)) {
      char head[96];
      std::snprintf(head, sizeof head,
                    "; in the map of keyframes at frames %d-%d: ", map.keyframes().front().frame,
                    map.keyframes().back().frame);
      why += head + why_k;
      SwapWithEarlier(k);
      continue;
    }
    // That map goes on; the one that was current is kept in its place, as the newest. Points
    // the resumed map makes from now on take ids after every id given so far.
    done = true;
    next_free_id = std::max(next_free_id, end_current);
    id_segments.push_back({points_before, next_free_id});
    map.ContinueFrom(earlier_maps[k].map);
    std::rotate(earlier_maps.begin() + static_cast<long>(k),
                earlier_maps.begin() + static_cast<long>(k) + 1, earlier_maps.end());
    recent_inliers.clear();
    ++stats.earlier_map_relocalisations;
    out->reason = "in a map closed after an earlier loss: " + out->reason;
  }
  if (!done) {
    out->reason += "; relocalisation: " + why;
    for (size_t i = 0; i < left.size(); ++i) {
      map.points()[i].tracked = left[i].first;
      map.points()[i].uv = left[i].second;
    }
  }
  out->ms.relocalisation = Ms(t0, SystemClock::now());
  stats.relocalisation_ms_total += out->ms.relocalisation;
  return done;
}

void System::Impl::SwapWithEarlier(size_t k) {
  EarlierMap& e = earlier_maps[k];
  std::swap(map, e.map);
  std::swap(reloc, e.reloc);
  std::swap(id_segments, e.id_segments);
}

bool System::Impl::RelocaliseInMap(const OrbFeatures& f, FrameResult* out, std::string* why) {
  const RelocalisationOptions& ro = o.relocalisation;
  for (const RelocalisationCandidate& c : reloc->Candidates(f)) {
    const KeyFrame& kf = map.keyframes()[c.keyframe];
    char head[96];
    std::snprintf(head, sizeof head, "keyframe %d (frame %d, score %.3f)", c.keyframe, kf.frame,
                  c.score);
    // The template holding most of the matched points (the later one on a tie).
    int k = -1, best_votes = 0;
    for (int t = 0; t < map.num_templates(); ++t) {
      int votes = 0;
      for (const auto& m : c.matches) votes += map.InTemplate(t, PointId{m.first});
      if (votes >= best_votes && votes > 0) {
        best_votes = votes;
        k = t;
      }
    }
    if (best_votes < ro.min_matches) {
      *why = std::string(head) + ": " + std::to_string(best_votes) +
             " matches to map points in a template (" + std::to_string(c.matches.size()) +
             " matched)";
      continue;
    }
    std::vector<Eigen::Vector3d> world;
    std::vector<Eigen::Vector2d> normalized;
    std::vector<std::pair<long, int>> used;
    for (const auto& m : c.matches) {
      Eigen::Vector3d pw;
      if (!map.InTemplate(k, PointId{m.first}, &pw)) continue;
      world.push_back(pw);
      normalized.push_back(cam.PixelToNormalized(f.uv(m.second)));
      used.push_back(m);
    }
    const PnpResult pnp = SolvePnpRansac(world, normalized, ro.pnp_threshold_px / cam.fx,
                                         ro.pnp_iterations, ro.min_pnp_inliers);
    if (!pnp.ok) {
      *why = std::string(head) + ": PnP failed on " + std::to_string(used.size()) + " matches";
      continue;
    }
    const int before = map.active_template();
    map.ActivateTemplate(k);
    std::vector<SftObservation> obs;
    std::vector<int> feature_of;  // per observation, its ORB feature (-1: step 2)
    for (int i : pnp.inliers) {
      const int slot = map.embedding().slot(PointId{used[i].first});
      if (slot < 0) continue;
      obs.push_back({slot, f.uv(used[i].second)});
      feature_of.push_back(used[i].second);
    }
    Rigid3d T1 = pnp.cam_from_world;
    MatrixX3d X1 = map.nodes();
    std::vector<bool> inlier;
    SftSummary s =
        OptimizeFrame(map.tmpl(), map.embedding().points(), obs, cam, T1, o.sft, &T1, &X1, &inlier);
    if (!s.ok || s.inliers < ro.min_pnp_inliers) {
      map.ActivateTemplate(before);
      *why = std::string(head) + ": the deformable optimisation kept " + std::to_string(s.inliers) +
             " of " + std::to_string(obs.size()) + " PnP inliers";
      continue;
    }
    // Step 2 from there: the template's other points, searched as in a tracked frame.
    std::vector<SftObservation> kept;
    std::vector<int> kept_feature;
    if (defslam()) taken.assign(orb.size(), 0);
    for (size_t i = 0; i < obs.size(); ++i) {
      if (!inlier[i]) continue;
      kept.push_back(obs[i]);
      kept_feature.push_back(feature_of[i]);
      MapPoint& p = map.point(map.embedding().id(obs[i].point));
      p.tracked = true;  // not searched again by step 2
      p.uv = obs[i].uv;
      if (defslam()) taken[feature_of[i]] = 1;
    }
    obs.swap(kept);
    feature_of.swap(kept_feature);
    const LocalMapSearch search = Step2Association(T1, X1, true);
    for (const auto& [id, uv] : search.found) {
      obs.push_back({map.embedding().slot(id), uv});
      feature_of.push_back(-1);
    }
    Rigid3d T2 = T1;
    MatrixX3d X2 = X1;
    s = OptimizeFrame(map.tmpl(), map.embedding().points(), obs, cam, T1, RefineOptions(), &T2, &X2,
                      &inlier);
    if (!s.ok || s.inliers < ro.min_inliers) {
      for (MapPoint& p : map.points()) p.tracked = false;
      map.ActivateTemplate(before);
      *why = std::string(head) + ": " + std::to_string(s.inliers) + " inliers of " +
             std::to_string(obs.size()) + " after step 2 (min " + std::to_string(ro.min_inliers) +
             ")";
      continue;
    }
    cam_from_world = T2;
    map.set_nodes(std::move(X2));
    out->state = TrackingState::kRelocalized;
    out->has_pose = true;
    out->n_tracked = static_cast<int>(obs.size());
    out->local_map = search.in_view;
    out->found_step2 = static_cast<int>(search.found.size());
    out->associations.clear();  // the failed tracking's, replaced by relocalisation's
    AcceptObservations(obs, inlier, search, out);
    if (defslam())
      for (size_t i = 0; i < obs.size(); ++i)
        if (inlier[i] && feature_of[i] >= 0) {
          MapPoint& p = map.point(map.embedding().id(obs[i].point));
          p.feature = feature_of[i];
          p.angle = f.keypoint(feature_of[i]).angle;
          p.octave = f.keypoint(feature_of[i]).octave;
        }
    // New patches from this frame for the points kept (most have only the level the
    // local-map search uses), with the relocalised estimate as their geometry.
    const ImagePyramid pg =
        defslam() ? ImagePyramid() : BuildPyramid(gray, o.step1.tracker.lk.levels, true);
    const MatrixX3d Xc = map.NodesInCamera(cam_from_world);
    for (MapPoint& p : map.points())
      if (p.tracked && p.embedded && p.alive()) Reanchor(&p, pg, Xc);
    char line[200];
    std::snprintf(line, sizeof line,
                  "relocalised on %s, template %d: %zu matches, %zu PnP inliers, %d inliers", head,
                  k, used.size(), pnp.inliers.size(), out->n_inliers);
    out->reason = line;
    velocity.reset();
    last_lost = false;
    last_ok_small = CoarseLevel(pyr);
    ++generation;  // mapping started before the loss is for a template no longer active
    ++stats.relocalisations;
    --stats.lost;  // counted by the tracking that failed
    return true;
  }
  return false;
}

}  // namespace sdslam
