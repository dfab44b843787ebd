// Time per keyframe of each mapping step at 200 points and 5 covisible keyframes, one core:
// warps (5 fits), NRSfM, shape-from-normals, the isometric refinement (and its surface fit),
// the grid template and the scale alignment, and the whole job as the system runs it
// (RunMappingJob, with the refinement). The data: a 0.3 m sheet bent into
// cylinders of different radii in each keyframe (isometric), seen from about 0.5 m, with
// 0.1 px of noise on the correspondences.
//   build/bin/bench_mapping --benchmark_repetitions=5 --benchmark_report_aggregates_only=true
#include <benchmark/benchmark.h>

#include <Eigen/Geometry>
#include <cmath>

#include "core/mesh.h"
#include "core/random.h"
#include "slam/deformation/window_ba.h"
#include "slam/mapping/isometric_refine.h"
#include "slam/mapping/nrsfm.h"
#include "slam/mapping/shape_from_normals.h"
#include "slam/mapping/spline_warp.h"
#include "slam/mapping/template_builder.h"
#include "slam/system/mapper.h"

namespace sdslam {
namespace {

struct Data {
  Camera cam = MakeDefaultCamera(640, 480, 30);
  std::vector<std::vector<Eigen::Vector2d>> x;  // per keyframe (0 = reference), normalised
  std::vector<Eigen::Vector3d> p0;              // reference camera frame
  Data() {
    Rng rng(7);
    const double radii[6] = {0.6, 0.45, 0.8, 0.5, 1.2, 0.7};
    std::vector<Eigen::Vector2d> st;
    for (int i = 0; i < 200; ++i)
      st.emplace_back(rng.Uniform(-0.15, 0.15), rng.Uniform(-0.12, 0.12));
    for (int v = 0; v < 6; ++v) {
      const Eigen::Matrix3d R = (Eigen::AngleAxisd(0.04 * v, Eigen::Vector3d::UnitY()) *
                                 Eigen::AngleAxisd(-0.03 * v, Eigen::Vector3d::UnitX()))
                                    .toRotationMatrix();
      const Eigen::Vector3d t(0.01 * v, -0.005 * v, 0.5);
      std::vector<Eigen::Vector2d> xs;
      for (const auto& q : st) {
        const double r = radii[v];
        const Eigen::Vector3d p =
            R * Eigen::Vector3d(r * std::sin(q.x() / r), q.y(), r * (1 - std::cos(q.x() / r))) + t;
        if (v == 0) p0.push_back(p);
        const double noise = 0.1 / cam.fx;
        xs.push_back(p.head<2>() / p.z() + noise * Eigen::Vector2d(rng.Gaussian(), rng.Gaussian()));
      }
      x.push_back(xs);
    }
  }
};

const Data& D() {
  static Data d;
  return d;
}

MappingOptions Options() {
  MappingOptions o;
  o.covisible_keyframes = 5;
  return o;
}

std::vector<SplineWarp> FitWarps(const MappingOptions& o) {
  WarpOptions wo = o.warp;
  wo.huber_px /= D().cam.fx;
  std::vector<SplineWarp> w(5);
  for (int j = 0; j < 5; ++j) w[j].Fit(D().x[0], D().x[j + 1], wo);
  return w;
}

void BM_Warps(benchmark::State& state) {
  const MappingOptions o = Options();
  for (auto _ : state) benchmark::DoNotOptimize(FitWarps(o));
}

void BM_Nrsfm(benchmark::State& state) {
  const MappingOptions o = Options();
  const auto warps = FitWarps(o);
  std::vector<NrsfmPoint> out;
  int solved = 0;
  for (auto _ : state) solved = SolveNormals(D().x[0], warps, o.nrsfm, &out).solved;
  state.counters["solved"] = solved;
}

void BM_ShapeFromNormals(benchmark::State& state) {
  const MappingOptions o = Options();
  std::vector<NrsfmPoint> n;
  SolveNormals(D().x[0], FitWarps(o), o.nrsfm, &n);
  std::vector<Eigen::Vector2d> pts, ks;
  for (size_t i = 0; i < n.size(); ++i)
    if (n[i].ok) {
      pts.push_back(D().x[0][i]);
      ks.push_back(n[i].k);
    }
  for (auto _ : state) {
    DepthSurface s;
    benchmark::DoNotOptimize(s.Fit(pts, ks, {}, o.sfn));
  }
}

// The refinement as the mapping job runs it: the other views' points through the warps, the
// reference started from the shape-from-normals surface, then the surface through the
// refined reference depths.
void BM_IsometricRefine(benchmark::State& state) {
  const MappingOptions o = Options();
  const auto warps = FitWarps(o);
  std::vector<NrsfmPoint> n;
  SolveNormals(D().x[0], warps, o.nrsfm, &n);
  std::vector<Eigen::Vector2d> pts, ks;
  for (size_t i = 0; i < n.size(); ++i)
    if (n[i].ok) {
      pts.push_back(D().x[0][i]);
      ks.push_back(n[i].k);
    }
  DepthSurface sfn;
  sfn.Fit(pts, ks, {}, o.sfn);
  std::vector<std::vector<Eigen::Vector2d>> xs = {D().x[0]};
  for (const auto& w : warps) {
    xs.emplace_back();
    for (const auto& x : D().x[0]) xs.back().push_back(w.Apply(x));
  }
  std::vector<std::vector<double>> init(1);
  for (const auto& x : D().x[0]) init[0].push_back(sfn.Depth(x));
  IsometricRefineSummary s;
  for (auto _ : state) {
    std::vector<std::vector<double>> d;
    std::vector<bool> ok;
    s = RefineIsometric(xs, init, o.iso, &d, &ok);
    std::vector<Eigen::Vector2d> fx;
    std::vector<double> fd;
    for (size_t i = 0; i < ok.size(); ++i)
      if (ok[i]) {
        fx.push_back(D().x[0][i]);
        fd.push_back(d[0][i]);
      }
    DepthSurface surf;
    benchmark::DoNotOptimize(surf.FitToDepths(fx, fd, o.sfn));
  }
  state.counters["iterations"] = s.iterations;
  state.counters["final_rms"] = s.final_rms;
  state.counters["good_points"] = s.good_points;
}

void BM_TemplateAndAlignment(benchmark::State& state) {
  const MappingOptions o = Options();
  std::vector<Eigen::Vector3d> map;
  for (const auto& p : D().p0) map.push_back(0.8 * p);
  for (auto _ : state) {
    TriangleMesh m;
    std::string why;
    BuildSurfaceTemplate(
        D().x[0], [](const Eigen::Vector2d& x) { return Eigen::Vector3d(x.x(), x.y(), 1); },
        o.templ, &m, &why);
    benchmark::DoNotOptimize(AlignSurfaceToMap(D().p0, map, o.align));
  }
}

// The whole job; state.range(0) = 1 with the isometric refinement (MappingOptions'
// isometric_refine, `sdslam run --nrsfm-refine isometric`).
void BM_WholeKeyframe(benchmark::State& state) {
  MappingJob job;
  job.camera = D().cam;
  for (size_t i = 0; i < D().x[0].size(); ++i) {
    job.ids.push_back(static_cast<long>(i));
    job.x.push_back(D().x[0][i]);
    job.has_map.push_back(true);
    job.map_in_cam.push_back(0.8 * D().p0[i]);
  }
  for (int j = 1; j <= 5; ++j) job.others.push_back(D().x[j]);
  MappingOptions o = Options();
  o.isometric_refine = state.range(0) == 1;
  MappingResult r;
  for (auto _ : state) r = RunMappingJob(job, o);
  if (r.method != TemplateSource::kNrsfm) {
    state.SkipWithError(("the keyframe's template is not NRSfM's: " +
                         std::string(TemplateSourceName(r.method)) + " (" + r.message + ")")
                            .c_str());
    return;
  }
  state.SetLabel(TemplateSourceName(r.method));
}

// The window adjustment at the system's size (MappingOptions::window, run at every keyframe):
// the 14 x 14 template, 400 points, state.range(0) keyframes 10 frames apart, the start a
// one-view template of a tilted plane (what the plane start is) with poses 1 cm / 0.6 deg off.
void BM_WindowAdjustment(benchmark::State& state) {
  const TriangleMesh truth = MakeGridMesh(14, 14, [](double u, double v) {
    return Eigen::Vector3d(0.6 * u - 0.3, 0.45 * v - 0.225, 0.8 + 0.15 * (u - 0.5));
  });
  MatrixX3d start = truth.V;
  for (int i = 0; i < start.rows(); ++i) start.row(i) *= 0.8 / start(i, 2);
  const Template tmpl = BuildTemplate(start, truth.F, LaplacianWeights::kMeanValue);
  Rng rng(5);
  std::vector<EmbeddedPoint> points(400);
  for (EmbeddedPoint& e : points) {
    e.face = rng.UniformInt(0, static_cast<int>(truth.F.rows()) - 1);
    double a = rng.Uniform(0, 1), b = rng.Uniform(0, 1);
    if (a + b > 1) a = 1 - a, b = 1 - b;
    e.bary = Eigen::Vector3d(1 - a - b, a, b);
  }
  std::vector<WindowBaView> views(state.range(0));
  for (int k = 0; k < state.range(0); ++k) {
    const Rigid3d pose(Eigen::Quaterniond(Eigen::AngleAxisd(-0.05 * k, Eigen::Vector3d::UnitY())),
                       Eigen::Vector3d(-0.04 * k, 0.01 * k, 0));
    views[k].cam_from_world =
        k == 0 ? pose
               : Rigid3d(Eigen::Quaterniond(Eigen::AngleAxisd(0.01, Eigen::Vector3d::UnitX())) *
                             pose.rotation,
                         pose.translation + Eigen::Vector3d(0.01, 0, 0));
    views[k].nodes = start;
    for (size_t p = 0; p < points.size(); ++p) {
      views[k].points.push_back(static_cast<int>(p));
      views[k].uv.push_back(D().cam.Project(pose * PointOnMesh(truth.F, truth.V, points[p])));
    }
  }
  WindowBaOptions o;
  o.max_rms_px_before = 1e9;  // the one-view start is pixels off in the other views
  WindowBaResult r;
  for (auto _ : state) r = RefineWindow(tmpl, points, views, D().cam, o);
  if (!r.ok || !(r.rms_px_after < 0.5 * r.rms_px_before)) {
    state.SkipWithError(("the adjustment did not reduce the reprojection: " + r.message).c_str());
    return;
  }
  state.counters["rms_px_before"] = r.rms_px_before;
  state.counters["rms_px_after"] = r.rms_px_after;
}

BENCHMARK(BM_Warps)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_Nrsfm)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_ShapeFromNormals)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_IsometricRefine)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_TemplateAndAlignment)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_WholeKeyframe)->Arg(0)->Arg(1)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_WindowAdjustment)->Arg(2)->Arg(3)->Arg(5)->Unit(benchmark::kMillisecond);

}  // namespace
}  // namespace sdslam

BENCHMARK_MAIN();
