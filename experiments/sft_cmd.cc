// sdslam sft: the shape-from-template bench of the deformable optimiser.
#include <cstdio>
#include <string>

#include "core/io/text_io.h"
#include "core/io/yaml_writer.h"
#include "experiments/commands.h"
#include "experiments/flags.h"
#include "experiments/output_dir.h"
#include "experiments/progress.h"
#include "experiments/sft_experiment.h"

namespace sdslam {

int SftCommand(int argc, char** argv) {
  SftExperimentOptions o;
  std::string seq_dir, out, bending = "length";
  bool quiet = false;
  double w_rot = o.sft.camera_prior[0], w_trans = o.sft.camera_prior[3];
  FlagSet flags(
      "sdslam sft --sequence SEQ --out RUN [options]",
      "Shape-from-template on a synthetic sequence: a grid template from the ground-truth surface "
      "at frame\n"
      "0, the visible tracks embedded in it, then every frame's camera pose and deformation "
      "estimated from\n"
      "the previous one (paper eq. 4-5). Writes a run folder; score it with `sdslam evaluate`.");
  flags.String("sequence", &seq_dir, "sequence folder with groundtruth/");
  flags.String("out", &out, "run folder to write");
  flags.String("correspondences", &o.correspondences,
               "gt (ground-truth tracks) | lk (gain-bias LK from frame 0)");
  flags.Int("grid", &o.grid, "template nodes per side");
  flags.Double("noise-px", &o.noise_px, "gt: Gaussian noise on the observations, pixels");
  flags.Double("outliers", &o.outliers, "gt: fraction of gross outliers (20-60 px off)");
  flags.Uint64("seed", &o.seed, "seed of the noise and outliers");
  flags.Int("frames", &o.max_frames, "use only the first N frames; 0 = all");
  flags.Int("points", &o.max_points,
            "embed at most N of the visible tracks (an even subset); 0 = all");
  flags.Bool("oracle-start", &o.oracle_start,
             "diagnostic: start every frame at the true pose and the template's best nodes for the "
             "true points (not tracking; shows where the energy's minimum lies)");
  flags.Double("restart-blend", &o.sft.restart_blend,
               "also solve each frame from the previous nodes moved this fraction back to rest; "
               "keep the better by consensus (0 = one start)");
  flags.Int("restart-iterations", &o.sft.restart_iterations,
            "LM iterations per outlier round of that second start");
  flags.Double("w-stretch", &o.sft.stretch_weight, "stretching weight");
  flags.Double("w-bend", &o.sft.bending_weight, "bending weight");
  flags.String("bending", &bending, "bending form: length (DefSLAM) | vector | none");
  flags.Double("w-rest", &o.sft.rest_weight, "pull toward rest weight");
  flags.Double("w-drift", &o.sft.drift_weight,
               "pull of the free nodes' rigid placement toward rest");
  flags.Double("w-camera-rot", &w_rot, "camera motion prior, rotation (rad^-2)");
  flags.Double("w-camera-trans", &w_trans, "camera motion prior, translation (m^-2)");
  flags.Double("huber", &o.sft.huber_px, "Huber threshold, pixels");
  std::string thresholds;
  flags.String("thresholds", &thresholds,
               "outlier thresholds of the rounds, pixels, comma-separated (default 6,4,2.5)");
  flags.Int("rings", &o.sft.rings, "rings of free nodes around the observed faces");
  flags.Int("iterations", &o.sft.iterations_per_round, "LM iterations per outlier round");
  flags.Double("tolerance", &o.sft.function_tolerance,
               "stop a round below this relative cost decrease");
  bool banded_wide = false;
  flags.Bool("banded-wide", &banded_wide, "banded solver: the exact Gauss-Newton matrix in a band twice as wide (default: bending's wide couplings bounded on the diagonal)");
  flags.String("solver", &o.sft.solver,
               "ceres (reference) | banded (our LM with a banded Cholesky)");
  flags.String("linear-solver", &o.sft.linear_solver,
               "ceres: sparse-cholesky | cgnr | dense-cholesky");
  flags.Bool("quiet", &quiet, "no progress output");
  flags.Require("sequence");
  flags.Require("out");
  if (const int code = ParseCommandLine(&flags, argc, argv, "sft"); code >= 0) return code;
  o.sft.banded_narrow = !banded_wide;
  if (!thresholds.empty()) {
    o.sft.outlier_thresholds_px.clear();
    size_t start = 0;
    while (start <= thresholds.size()) {
      const size_t end = std::min(thresholds.find(',', start), thresholds.size());
      double v;
      if (!ParseDouble(std::string_view(thresholds).substr(start, end - start), &v))
        return ReportError("sft", "--thresholds: not a list of numbers: '" + thresholds + "'", 2);
      o.sft.outlier_thresholds_px.push_back(v);
      start = end + 1;
    }
  }
  if (bending == "length")
    o.sft.bending = BendingForm::kLength;
  else if (bending == "vector")
    o.sft.bending = BendingForm::kVector;
  else if (bending == "none")
    o.sft.bending = BendingForm::kNone;
  else
    return ReportError("sft", "bending must be length, vector or none, not '" + bending + "'", 2);
  o.sft.camera_prior << w_rot, w_rot, w_rot, w_trans, w_trans, w_trans;
  std::string why;
  if (!o.Check(&why)) return ReportError("sft", why, 2);
  SequenceReader seq;
  Status st = seq.Open(seq_dir);
  if (!st.ok()) return ReportError("sft", st.message(), 1);
  SftExperimentResult r;
  ProgressLine progress("sft", quiet);
  st = RunSftExperiment(seq, o, &r, [&](int d, int t) { progress.Update(d, t); });
  progress.Finish();
  if (!st.ok()) return ReportError("sft", st.message(), 1);

  YamlWriter y;
  y.Comment("sdslam run (shared/spec/FORMATS.md v1)");
  y.Value("format_version", kFormatVersion);
  y.Value("command", JoinCommandLine(argc + 1, argv - 1));
  y.Value("method", "sft: shape-from-template deformable tracking");
  y.Value("sequence", seq_dir);
  y.Value("correspondences", o.correspondences);
  y.Value("grid", o.grid);
  y.Value("noise_px", o.noise_px);
  y.Value("outliers", o.outliers);
  y.Value("seed", static_cast<long>(o.seed));
  y.Value("oracle_start", o.oracle_start);
  y.BeginMap("optimiser");
  y.Value("reprojection_weight", o.sft.reprojection_weight);
  y.Value("huber_px", o.sft.huber_px);
  y.Value("stretch_weight", o.sft.stretch_weight);
  y.Value("bending_weight", o.sft.bending_weight);
  y.Value("bending_form", bending);
  y.Value("rest_weight", o.sft.rest_weight);
  y.Value("camera_prior_rotation", w_rot);
  y.Value("camera_prior_translation", w_trans);
  y.Value("rings", o.sft.rings);
  y.Value("iterations_per_round", o.sft.iterations_per_round);
  y.Value("restart_blend", o.sft.restart_blend);
  y.Value("restart_iterations", o.sft.restart_iterations);
  y.Value("restart_score_cap_px", o.sft.restart_score_cap_px);
  y.Value("solver", o.sft.solver);
  y.Value("linear_solver", o.sft.linear_solver);
  std::vector<double> thr(o.sft.outlier_thresholds_px.begin(), o.sft.outlier_thresholds_px.end());
  y.Numbers("outlier_thresholds_px", thr);
  y.EndMap();
  y.BeginMap("result");
  y.Value("embedded_points", r.embedded_points);
  y.Value("lost_frames", r.lost_frames);
  y.Value("restarted_frames", r.restarted_frames);
  y.Value("mean_ms_per_frame", r.mean_ms_per_frame);
  y.Value("mean_inlier_fraction", r.mean_inlier_fraction);
  y.Value("true_path_length_m", r.path_length_m);
  y.Value("representation_rmse_mm", r.representation_rmse_mm);
  y.Value("representation_camera_rmse_mm", r.representation_camera_rmse_mm);
  y.Value("gauge_ate_mm", r.gauge_ate_mm);
  y.EndMap();
  StagedOutputDir staged;
  st = staged.Begin(out, "run.yaml", "# sdslam run");
  if (st.ok())
    st = WriteRunFolder(staged.staging_dir(), r.run, y.str(),
                        {{"template_rest", r.rest}, {"template_final", r.final_mesh}});
  if (st.ok()) st = staged.Commit();
  if (!st.ok()) return ReportError("sft", st.message(), 1);
  std::printf(
      "sft on %s: %d frames, %d embedded points, %d lost, %d kept the second start, inliers "
      "%.1f %%, %.2f ms per frame (max %.2f)\n",
      seq_dir.c_str(), static_cast<int>(r.run.frames.size()), r.embedded_points, r.lost_frames,
      r.restarted_frames,
      100 * r.mean_inlier_fraction, r.mean_ms_per_frame, r.max_ms_per_frame);
  std::printf(
      "  template floor (best nodes for the true points, per frame): %.2f mm RMS; the camera on "
      "those nodes: %.2f mm RMS\n",
      r.representation_rmse_mm, r.representation_camera_rmse_mm);
  std::printf(
      "  the ATE of a perfect estimator held near rest (the gauge the images cannot fix): %.2f mm "
      "(%.2f %% of the path)\n",
      r.gauge_ate_mm, r.path_length_m > 0 ? 0.1 * r.gauge_ate_mm / r.path_length_m : 0.0);
  std::printf(
      "  true camera path %.3f m; wrote %s (score it: sdslam evaluate --run %s --sequence %s)\n",
      r.path_length_m, out.c_str(), out.c_str(), seq_dir.c_str());
  return 0;
}

}  // namespace sdslam
