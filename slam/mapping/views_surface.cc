#include "slam/mapping/views_surface.h"

#include <algorithm>
#include <cmath>
#include <limits>

namespace sdslam {

namespace {

// p95 / p5 of a keyframe's depths: how far the surface runs in depth across the view.
double DepthSpread(std::vector<double> d) {
  if (d.size() < 2) return 1;
  const size_t lo = d.size() / 20, hi = d.size() - 1 - d.size() / 20;
  std::nth_element(d.begin(), d.begin() + lo, d.end());
  const double a = d[lo];
  std::nth_element(d.begin(), d.begin() + hi, d.end());
  return a > 0 ? d[hi] / a : std::numeric_limits<double>::infinity();
}

}  // namespace

bool SurfaceFromViews(const std::vector<Eigen::Vector2d>& x0,
                      const std::vector<std::vector<Eigen::Vector2d>>& views, double fx,
                      const ViewsSurfaceOptions& o, ViewsSurface* out) {
  *out = ViewsSurface();
  const bool solved = NormalsFromViews(x0, views, fx, o.warp, o.nrsfm, &out->nrsfm);
  const ViewsNrsfm& vn = out->nrsfm;
  // SolveNormals ran: the warps were fitted and the views differ.
  const bool views_ok = vn.summary.points > 0;
  if (!solved && !(o.refine && views_ok)) {
    out->message = vn.message;
    return false;
  }
  const size_t n = x0.size();
  std::vector<Eigen::Vector2d> ip_x, ip_k;
  std::vector<bool> ip_ok(n, false);
  for (size_t p = 0; p < vn.normals.size(); ++p)
    if (vn.normals[p].ok) {
      ip_ok[p] = true;
      ip_x.push_back(x0[p]);
      ip_k.push_back(vn.normals[p].k);
    }
  // The shape-from-normals surface: the result without the refinement, a start with it.
  DepthSurface from_normals;
  const bool want_surface = !o.refine || o.refine_from_nrsfm;
  const bool ip_surface = want_surface && static_cast<int>(ip_x.size()) >= o.sfn.min_points &&
                          from_normals.Fit(ip_x, ip_k, {}, o.sfn).ok;
  if (!o.refine) {
    if (!ip_surface) {
      out->message = "shape-from-normals: too few points solved by NRSfM (" +
                     std::to_string(ip_x.size()) + ")";
      return false;
    }
    out->surface = from_normals;
    out->point_ok = ip_ok;
    out->used_points = static_cast<int>(ip_x.size());
    return true;
  }
  std::vector<std::vector<Eigen::Vector2d>> xs = {x0};
  for (const SplineWarp& w : vn.warps) {
    xs.emplace_back();
    for (const auto& x : x0) xs.back().push_back(w.Apply(x));
  }
  std::vector<std::vector<double>> depths;
  out->iso = RefineIsometric(xs, {}, o.iso, &depths, &out->point_ok);  // from planes
  out->refine_ms = out->iso.ms;
  // The refinement from a start of the reference's depths; kept when `accept` says so of its
  // result (which must also beat the kept one's edge RMS).
  auto try_start = [&](const std::vector<double>& start, int index, const auto& accept) {
    std::vector<std::vector<double>> d2;
    std::vector<bool> ok2;
    const IsometricRefineSummary s2 = RefineIsometric(xs, {start}, o.iso, &d2, &ok2);
    out->refine_ms += s2.ms;
    if (!s2.ok || (out->iso.ok && s2.final_rms >= out->iso.final_rms) || !accept(s2, d2[0])) return;
    out->iso = s2;
    depths.swap(d2);
    out->point_ok.swap(ok2);
    out->refined_from_nrsfm = index == 1;
    out->refine_start = index;
  };
  if (o.refine_from_nrsfm && ip_surface) {
    std::vector<double> start;
    for (const auto& x : x0) start.push_back(from_normals.Depth(x));
    try_start(start, 1,
              [](const IsometricRefineSummary&, const std::vector<double>&) { return true; });
  }
  if (o.refine_tilt_starts > 0) {
    Eigen::Vector2d c = Eigen::Vector2d::Zero();
    for (const auto& x : x0) c += x;
    c /= static_cast<double>(std::max<size_t>(1, n));
    const double t = std::tan(o.refine_tilt_deg * M_PI / 180);
    // A tilted start must fit clearly better than the untilted ones: edges agreeing a few
    // per cent better along a soft valley of the cost say little about the shape.
    const double bar = out->iso.ok ? (1 - o.refine_tilt_min_gain) * out->iso.final_rms
                                   : std::numeric_limits<double>::infinity();
    const auto clearly_better = [&](const IsometricRefineSummary& s2,
                                    const std::vector<double>& reference_depths) {
      return s2.final_rms < bar && DepthSpread(reference_depths) <= o.refine_tilt_max_spread;
    };
    for (int k = 0; k < o.refine_tilt_starts; ++k) {
      const double a = 2 * M_PI * k / o.refine_tilt_starts;
      const Eigen::Vector2d g(t * std::cos(a), t * std::sin(a));
      // The plane through depth 1 at the centre with gradient g of its inverse depth.
      std::vector<double> start;
      bool valid = true;
      for (const auto& x : x0) {
        const double inv = 1 + g.dot(x - c);
        valid = valid && inv > 0.2;
        start.push_back(1 / std::max(inv, 0.2));
      }
      if (!valid) continue;  // the plane would pass behind the camera inside the points
      try_start(start, 2 + k, clearly_better);
    }
  }
  if (!out->iso.ok) {
    out->message = out->iso.message;
    return false;
  }
  std::vector<Eigen::Vector2d> fit_x;
  std::vector<double> fit_d;
  for (size_t p = 0; p < n; ++p)
    if (out->point_ok[p]) {
      fit_x.push_back(x0[p]);
      fit_d.push_back(depths[0][p]);
    }
  const ShapeFromNormalsSummary fs = out->surface.FitToDepths(fit_x, fit_d, o.sfn);
  if (!fs.ok) {
    out->message = "surface through the refined depths: " + fs.message;
    return false;
  }
  out->refined = true;
  out->used_points = static_cast<int>(fit_x.size());
  return true;
}

}  // namespace sdslam
