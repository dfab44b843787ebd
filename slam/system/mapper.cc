#include "slam/system/mapper.h"

#include "core/check.h"
#include "core/plane_fit.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <limits>
#include <unordered_map>

#include "slam/mapping/views_surface.h"
#include "slam/system/rest_transfer.h"

namespace sdslam {

namespace {

bool Finite(const Eigen::Vector2d& x) { return std::isfinite(x.x()) && std::isfinite(x.y()); }

// NRSfM and shape-from-normals on the keyframe: a relative depth surface, or false with why.
bool SurfaceFromNrsfm(const MappingJob& job, const MappingOptions& o, DepthSurface* surface,
                      MappingResult* r, std::string* why) {
  // The covisible keyframes: as many (most recent first) as share enough points with all.
  std::vector<int> use;
  std::vector<int> shared;
  for (size_t j = 0; j < job.others.size() && static_cast<int>(use.size()) < o.covisible_keyframes;
       ++j) {
    std::vector<int> next;
    for (size_t i = 0; i < job.x.size(); ++i) {
      bool all = Finite(job.others[j][i]);
      for (int u : use) all = all && Finite(job.others[u][i]);
      if (all) next.push_back(static_cast<int>(i));
    }
    if (static_cast<int>(next.size()) < o.min_shared_points) continue;
    use.push_back(static_cast<int>(j));
    shared.swap(next);
  }
  r->covisible_used = static_cast<int>(use.size());
  if (use.size() < 2) {
    *why =
        "fewer than 2 covisible keyframes share " + std::to_string(o.min_shared_points) + " points";
    return false;
  }
  std::vector<Eigen::Vector2d> x0;
  for (int i : shared) x0.push_back(job.x[i]);
  std::vector<std::vector<Eigen::Vector2d>> views(use.size());
  for (size_t j = 0; j < use.size(); ++j)
    for (int i : shared) views[j].push_back(job.others[use[j]][i]);
  ViewsSurfaceOptions so;
  so.warp = o.warp;
  so.nrsfm = o.nrsfm;
  so.sfn = o.sfn;
  so.refine = o.isometric_refine || (job.initial && o.isometric_refine_initial);
  so.iso = o.iso;
  ViewsSurface vs;
  const bool solved = SurfaceFromViews(x0, views, job.camera.fx, so, &vs);
  const ViewsNrsfm& vn = vs.nrsfm;
  const NrsfmSummary& ns = vn.summary;
  if (ns.points > 0) {
    r->nrsfm_points = static_cast<int>(x0.size());
    r->nrsfm_solved = vs.refined ? vs.used_points : ns.solved;
  }
  if (!solved) {
    *why = vn.failed_view >= 0 ? "warp fit failed: " + vs.message
           : ns.points > 0     ? "NRSfM: " + vs.message
                               : vs.message;
    return false;
  }
  if (vs.used_points < o.min_solved_fraction * x0.size()) {
    *why = "NRSfM solved only " + std::to_string(vs.used_points) + " of " +
           std::to_string(x0.size()) + " points";
    return false;
  }
  *surface = vs.surface;
  return true;
}

// The job's view of the map (the keyframe's points and the template's mesh in its camera
// frame) replaced by the window adjustment's, whose last view is this keyframe.
void AdoptWindow(const WindowBaResult& w, MappingJob* job) {
  const Rigid3d& T = w.cam_from_world.back();
  const MatrixX3d& X = w.nodes.back();
  job->cam_from_world = T;
  if (job->map_nodes_in_cam.rows() == X.rows())
    for (Eigen::Index v = 0; v < X.rows(); ++v)
      job->map_nodes_in_cam.row(v) = (T * Eigen::Vector3d(X.row(v))).transpose();
  std::unordered_map<long, int> slot_of;
  for (size_t s = 0; s < job->window_point_ids.size(); ++s)
    slot_of[job->window_point_ids[s]] = static_cast<int>(s);
  for (size_t i = 0; i < job->ids.size(); ++i) {
    if (!job->has_map[i]) continue;
    const auto it = slot_of.find(job->ids[i]);
    if (it == slot_of.end()) continue;
    const Eigen::Vector3d p =
        T * PointOnMesh(job->window_tmpl.F, X, job->window_points[it->second]);
    if (p.z() > 0) job->map_in_cam[i] = p;
  }
}

}  // namespace

Eigen::Vector3d TiltedPlaneNormal(double ax_deg, double ay_deg) {
  return Eigen::AngleAxisd(ay_deg * M_PI / 180, Eigen::Vector3d::UnitY()) *
         Eigen::AngleAxisd(ax_deg * M_PI / 180, Eigen::Vector3d::UnitX()) *
         Eigen::Vector3d::UnitZ();
}

const char* TemplateSourceName(TemplateSource s) {
  switch (s) {
    case TemplateSource::kNrsfm:
      return "nrsfm";
    case TemplateSource::kMapFit:
      return "map-fit";
    case TemplateSource::kPlane:
      return "plane";
    case TemplateSource::kNone:
      break;
  }
  return "none";
}

MappingResult RunMappingJob(const MappingJob& window_job, const MappingOptions& o) {
  const auto t0 = std::chrono::steady_clock::now();
  MappingResult r;
  r.keyframe = window_job.keyframe;
  r.generation = window_job.generation;
  r.frame = window_job.frame;
  r.template_job = window_job.make_template;
  r.template_needed = window_job.template_needed;
  r.replaces = !window_job.initial;
  // The window adjustment first: a template made at this keyframe then starts from the
  // adjusted estimate of it (the window's last view).
  const MappingJob* jp = &window_job;
  MappingJob adjusted;
  if (!window_job.window_views.empty()) {
    r.window_template = window_job.window_template;
    r.window_keyframes = window_job.window_keyframes;
    r.window = RefineWindow(window_job.window_tmpl, window_job.window_points,
                            window_job.window_views, window_job.camera, o.window);
    if (r.window.ok && window_job.make_template) {
      adjusted = window_job;
      AdoptWindow(r.window, &adjusted);
      jp = &adjusted;
    }
  }
  const MappingJob& job = *jp;
  r.ids = job.ids;
  if (!job.make_template) {
    r.ms = std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
    return r;
  }
  auto ray = [](const Eigen::Vector2d& x) { return Eigen::Vector3d(x.x(), x.y(), 1); };
  std::function<Eigen::Vector3d(const Eigen::Vector2d&)> place;
  DepthSurface nrsfm_surface, fit_surface;
  Sim3 align;  // captured by `place` below: it must outlive the branches that set it
  std::string why;
  const bool plane = job.initial && (o.initial_plane || job.plane_start);
  const bool map_explains = !job.initial && o.nrsfm_below_map_inliers < 1 &&
                            job.map_inlier_fraction >= o.nrsfm_below_map_inliers;
  r.map_explains = map_explains;
  if (map_explains) {
    char line[160];
    std::snprintf(line, sizeof line,
                  "the map explains %.1f %% of its local map's points: its own estimate continues",
                  100 * job.map_inlier_fraction);
    why = line;
  }
  const bool have_nrsfm =
      !plane && !map_explains && SurfaceFromNrsfm(job, o, &nrsfm_surface, &r, &why);
  if (!have_nrsfm) r.message = plane ? "plane start requested" : why;
  // The map's estimate of the keyframe's points.
  std::vector<Eigen::Vector2d> map_x;
  std::vector<Eigen::Vector3d> map_p;
  std::vector<double> map_z;
  for (size_t i = 0; i < job.ids.size(); ++i)
    if (job.has_map[i] && job.map_in_cam[i].z() > 0) {
      map_x.push_back(job.x[i]);
      map_p.push_back(job.map_in_cam[i]);
      map_z.push_back(job.map_in_cam[i].z());
    }
  double mean_depth = 0;
  for (double z : map_z) mean_depth += z / map_z.size();
  if (job.initial) {
    if (have_nrsfm) {
      r.method = TemplateSource::kNrsfm;
      place = [&](const Eigen::Vector2d& x) { return Eigen::Vector3d(nrsfm_surface.Point(x)); };
    } else {
      r.method =
          TemplateSource::kPlane;  // the original code's start: a fronto-parallel plane at depth 1
      if (job.plane_normal == Eigen::Vector3d::UnitZ()) {
        place = [&](const Eigen::Vector2d& x) { return Eigen::Vector3d(job.plane_depth * ray(x)); };
      } else {  // tilted: about the point at plane_depth on the mean ray
        Eigen::Vector2d mean_x = Eigen::Vector2d::Zero();
        for (const auto& x : job.x) mean_x += x / static_cast<double>(job.x.size());
        const double offset = job.plane_normal.dot(job.plane_depth * ray(mean_x));
        place = [&, offset](const Eigen::Vector2d& x) {
          return Eigen::Vector3d(ray(x) * (offset / job.plane_normal.dot(ray(x))));
        };
      }
    }
  } else {
    bool aligned = false;
    if (have_nrsfm) {
      std::vector<Eigen::Vector3d> surf;
      for (const auto& x : map_x) surf.push_back(nrsfm_surface.Point(x));
      const AlignmentResult a = AlignSurfaceToMap(surf, map_p, o.align);
      if (a.ok) {
        r.alignment_inliers = a.points > 0 ? static_cast<double>(a.inliers) / a.points : 0;
        std::vector<Eigen::Vector3d> aligned_surf;
        for (const auto& p : surf) aligned_surf.push_back(a.map_from_surface * p);
        r.alignment_tilt_deg = AngleBetweenPlanes(FitPlane(map_p), FitPlane(aligned_surf));
      }
      if (!a.ok) {
        r.message = "alignment: " + a.message;
      } else if (a.rms > o.max_alignment_rms * mean_depth) {
        r.message = "the NRSfM surface disagrees with the map (alignment RMS " +
                    std::to_string(a.rms / mean_depth * 100) + " % of depth)";
      } else if (o.max_template_tilt_deg > 0 && r.alignment_tilt_deg > o.max_template_tilt_deg) {
        r.message = "the NRSfM surface is tilted against the map by " +
                    std::to_string(r.alignment_tilt_deg) + " deg";
      } else if (r.alignment_inliers < o.min_alignment_inliers) {
        r.message = "the NRSfM surface agrees with only " +
                    std::to_string(100 * r.alignment_inliers) + " % of the map's points";
      } else {
        aligned = true;
        align = a.map_from_surface;
        r.scale = align.scale;
        r.alignment_rms = a.rms;
      }
    }
    if (aligned) {
      r.method = TemplateSource::kNrsfm;
      place = [&](const Eigen::Vector2d& x) {
        return Eigen::Vector3d(align * nrsfm_surface.Point(x));
      };
    } else {
      ShapeFromNormalsOptions fo = o.sfn;
      fo.smoothness = o.map_fit_smoothness;
      const ShapeFromNormalsSummary fs = fit_surface.FitToDepths(map_x, map_z, fo);
      if (!fs.ok) {
        r.message += (r.message.empty() ? "" : "; ") + std::string("map fit: ") + fs.message;
        r.ms = std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0)
                   .count();
        return r;
      }
      r.method = TemplateSource::kMapFit;
      // The map's own mesh where the ray meets it (no smoothing of what it knows); the fit
      // of its points' depths beyond.
      place = [&](const Eigen::Vector2d& x) {
        EmbeddedPoint e;
        double z;
        if (o.map_fit_on_mesh && job.map_faces.rows() > 0 &&
            EmbedByRay(job.map_faces, job.map_nodes_in_cam, x, &e, &z))
          return Eigen::Vector3d(z * ray(x));
        return Eigen::Vector3d(fit_surface.Point(x));
      };
    }
  }
  // The points the template covers: all, except beyond the map fit's reach.
  std::vector<char> covered(job.ids.size(), 1);
  std::vector<Eigen::Vector2d> cover_x;
  if (r.method == TemplateSource::kMapFit && o.map_fit_reach_px > 0) {
    const double reach2 = std::pow(o.map_fit_reach_px / job.camera.fx, 2);
    for (size_t i = 0; i < job.ids.size(); ++i) {
      if (job.has_map[i]) continue;
      double best = std::numeric_limits<double>::infinity();
      for (const Eigen::Vector2d& m : map_x) best = std::min(best, (m - job.x[i]).squaredNorm());
      covered[i] = best <= reach2;
    }
  }
  for (size_t i = 0; i < job.ids.size(); ++i)
    if (covered[i]) cover_x.push_back(job.x[i]);
  TemplateBuildOptions to = o.templ;
  if (r.method == TemplateSource::kPlane) to.margin = o.initial_plane_margin;
  TriangleMesh mesh;
  if (!BuildSurfaceTemplate(cover_x, place, to, &mesh, &why)) {
    r.message += (r.message.empty() ? "" : "; ") + std::string("template: ") + why;
    r.ms = std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
    return r;
  }
  r.embedding.resize(job.ids.size());
  for (size_t i = 0; i < job.ids.size(); ++i) {
    EmbeddedPoint on_old;
    if (!covered[i] || !EmbedByRay(mesh.F, mesh.V, job.x[i], &r.embedding[i]) ||
        (o.join_outside_old && !job.has_map[i] && job.map_faces.rows() > 0 &&
         EmbedByRay(job.map_faces, job.map_nodes_in_cam, job.x[i], &on_old)))
      r.embedding[i].face = -1;
  }
  if (o.carry_untracked)
    for (size_t i = 0; i < job.untracked_ids.size(); ++i) {
      const Eigen::Vector3d& p = job.untracked_in_cam[i];
      EmbeddedPoint e;
      double z = 0;
      if (EmbedByRay(mesh.F, mesh.V, p.head<2>() / p.z(), &e, &z) &&
          std::abs(z - p.z()) <= 0.05 * p.z()) {
        r.carried_ids.push_back(job.untracked_ids[i]);
        r.carried_embedding.push_back(e);
      }
    }
  const Rigid3d world_from_cam = job.cam_from_world.Inverse();
  r.mesh_in_world = mesh;
  for (int v = 0; v < mesh.V.rows(); ++v)
    r.mesh_in_world.V.row(v) = (world_from_cam * Eigen::Vector3d(mesh.V.row(v))).transpose();
  if (o.carry_rest && !job.initial) {
    RestTransfer t = TransferRest(mesh, world_from_cam, job.map_faces, job.map_nodes_in_cam,
                                  job.map_rest_in_world);
    if (t.carried > 0) {
      r.nodes_in_world = r.mesh_in_world.V;
      r.mesh_in_world.V = std::move(t.rest);
      r.rest_carried = t.carried;
    }
  }
  r.ok = true;
  r.ms = std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
  return r;
}

bool MappingOptions::Check(std::string* why) const {
  return CheckOption(covisible_keyframes >= 2, "covisible_keyframes must be >= 2", why) &&
         CheckOption(min_shared_points >= 12, "min_shared_points must be >= 12", why) &&
         CheckOption(min_solved_fraction >= 0 && min_solved_fraction <= 1,
                     "min_solved_fraction must be in [0, 1]", why) &&
         CheckOption(max_alignment_rms > 0, "max_alignment_rms must be > 0", why) &&
         CheckOption(max_template_tilt_deg >= 0 && max_template_tilt_deg <= 90,
                     "max_template_tilt_deg must be in [0, 90]", why) &&
         CheckOption(min_alignment_inliers >= 0 && min_alignment_inliers <= 1,
                     "min_alignment_inliers must be in [0, 1]", why) &&
         CheckOption(map_fit_smoothness > 0, "map_fit_smoothness must be > 0", why) &&
         CheckOption(nrsfm_below_map_inliers >= 0 && nrsfm_below_map_inliers <= 1,
                     "nrsfm_below_map_inliers must be in [0, 1]", why) &&
         CheckOption(map_fit_lift_outside_above >= 0 && map_fit_lift_outside_above <= 1,
                     "map_fit_lift_outside_above must be in [0, 1]", why) &&
         CheckOption(map_fit_reach_px >= 0, "map_fit_reach_px must be >= 0", why) &&
         CheckOption(initial_plane_margin >= 0 && initial_plane_margin <= 0.5,
                     "initial_plane_margin must be in [0, 0.5]", why) &&
         CheckNested(warp, "warp", why) && CheckNested(nrsfm, "nrsfm", why) &&
         CheckNested(sfn, "sfn", why) && CheckNested(iso, "iso", why) &&
         CheckNested(templ, "templ", why) && CheckNested(align, "align", why) &&
         CheckNested(window, "window", why);
}

}  // namespace sdslam
