// sdslam sft: the shape-from-template bench of the deformable optimiser.
#include <cstdio>
#include <string>

#include <yaml-cpp/yaml.h>
#include "io/text_io.h"

#include "experiments/command_line.h"
#include "experiments/commands.h"
#include "experiments/option_fields.h"
#include "experiments/output_dir.h"
#include "experiments/progress.h"
#include "experiments/sft_experiment.h"
#include "io/yaml_writer.h"

namespace sdslam {

int SftCommand(int argc, char** argv) {
  SftExperimentOptions o;
  std::string seq_dir, out;
  bool quiet = false;
  CommandLine cl(
      "sft", "sdslam sft --sequence SEQ --out RUN [options]",
      "Shape-from-template on a synthetic sequence: a grid template from the ground-truth surface "
      "at frame\n"
      "0, the visible tracks embedded in it, then every frame's camera pose and deformation "
      "estimated from\n"
      "the previous one (paper eq. 4-5). Writes a run folder; score it with `sdslam evaluate`.");
  OptionTable& t = cl.table();
  t.String("sequence", &seq_dir, "sequence folder with groundtruth/");
  t.String("correspondences", &o.correspondences,
           "gt (ground-truth tracks) | lk (gain-bias LK from frame 0)");
  t.Int("grid", &o.grid, "template nodes per side");
  t.String("template", &o.template_kind,
           "truth (the grid on the true surface at frame 0) | plane (the same grid on the "
           "fronto-parallel plane at the tracks' mean depth: the system's plane start)");
  t.Double("plane_tilt_x_deg", &o.plane_tilt_x_deg,
           "plane: the plane turned about the camera's x axis, degrees");
  t.Double("plane_tilt_y_deg", &o.plane_tilt_y_deg,
           "plane: the plane turned about the camera's y axis, degrees");
  t.Double("noise_px", &o.noise_px, "gt: Gaussian noise on the observations, pixels");
  t.Double("outliers", &o.outliers, "gt: fraction of gross outliers (20-60 px off)");
  t.Double("outlier_min_px", &o.outlier_min_px, "gt: the outliers' least distance, pixels");
  t.Double("outlier_max_px", &o.outlier_max_px, "gt: the outliers' greatest distance, pixels");
  t.Uint64("seed", &o.seed, "seed of the noise and outliers");
  t.Int("frames", &o.max_frames, "use only the first N frames; 0 = all");
  t.Int("points", &o.max_points, "embed at most N of the visible tracks (an even subset); 0 = all");
  t.Bool("oracle_start", &o.oracle_start,
         "diagnostic: start every frame at the true pose and the template's best nodes for the "
         "true points (not tracking; shows where the energy's minimum lies)");
  t.Double("predict_nodes", &o.predict_nodes,
           "start each frame's nodes at the previous ones plus this fraction of their last "
           "frame-to-frame motion (0: the previous nodes)");
  AddFields(&t, "sft", &o.sft);
  AddFields(&t, "tracker", &o.tracker);
  cl.Flag("sequence", "sequence");
  cl.Plain("out", &out, "run folder to write");
  cl.Flag("correspondences", "correspondences");
  cl.Flag("grid", "grid");
  cl.Flag("template", "template");
  cl.Flag("noise-px", "noise_px");
  cl.Flag("outliers", "outliers");
  cl.Flag("outlier-min-px", "outlier_min_px");
  cl.Flag("outlier-max-px", "outlier_max_px");
  cl.Flag("seed", "seed");
  cl.Flag("frames", "frames");
  cl.Flag("points", "points");
  cl.Switch("oracle-start", {{"oracle_start", "true"}}, t.Find("oracle_start")->help);
  cl.Flag("predict-nodes", "predict_nodes");
  cl.Flag("restart-blend", "sft.restart_blend",
          "also solve each frame from the previous nodes moved this fraction back to rest; keep "
          "the better by consensus (0 = one start)");
  cl.Flag("restart-iterations", "sft.restart_iterations");
  cl.Flag("w-stretch", "sft.stretch_weight");
  cl.Flag("w-bend", "sft.bending_weight");
  cl.Flag("bending", "sft.bending");
  cl.Flag("w-rest", "sft.rest_weight");
  cl.Flag("w-drift", "sft.drift_weight");
  // The motion prior's rotation and translation weights, three each.
  auto prior = [&](int first) {
    return [&o, first](const std::string& text) {
      double w;
      if (!ParseNumber(text, &w)) return Status::Error("expected a number, not '" + text + "'");
      o.sft.camera_prior.segment<3>(first).setConstant(w);
      return Status::Ok();
    };
  };
  cl.Custom("w-camera-rot", {"sft.camera_prior"}, prior(0),
            "camera motion prior, rotation (rad^-2)", FormatNumber(o.sft.camera_prior[0]));
  cl.Custom("w-camera-trans", {"sft.camera_prior"}, prior(3),
            "camera motion prior, translation (m^-2)", FormatNumber(o.sft.camera_prior[3]));
  cl.Flag("huber", "sft.huber_px");
  cl.Flag("thresholds", "sft.outlier_thresholds_px",
          "outlier thresholds of the rounds, pixels, comma-separated");
  cl.Flag("rings", "sft.rings");
  cl.Flag("iterations", "sft.iterations_per_round");
  cl.Flag("tolerance", "sft.function_tolerance");
  cl.Switch("banded-wide", {{"sft.banded_narrow", "false"}},
            "banded solver: the exact Gauss-Newton matrix in a band twice as wide (default: "
            "bending's wide couplings bounded on the diagonal)");
  cl.Flag("solver", "sft.solver");
  cl.Flag("linear-solver", "sft.linear_solver");
  cl.PlainSwitch("quiet", &quiet, "no progress output");
  cl.Require("sequence");
  cl.Require("out");
  if (const int code = cl.Parse(argc, argv); code >= 0) return code;
  std::string why;
  if (!o.Check(&why)) return ReportError("sft", cl.Explain(why), 2);
  const double w_rot = o.sft.camera_prior[0], w_trans = o.sft.camera_prior[3];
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
  y.Value("sequence_fingerprint", seq.Fingerprint());  // CheckRunMadeOn (run_folder.h)
  y.Ints("image_size", {seq.camera().width, seq.camera().height});
  y.Value("correspondences", o.correspondences);
  y.Value("template", o.template_kind);
  y.Value("grid", o.grid);
  y.Value("noise_px", o.noise_px);
  y.Value("outliers", o.outliers);
  y.Value("outlier_min_px", o.outlier_min_px);
  y.Value("outlier_max_px", o.outlier_max_px);
  y.Value("seed", static_cast<long>(o.seed));
  y.Value("oracle_start", o.oracle_start);
  y.Value("predict_nodes", o.predict_nodes);
  y.BeginMap("optimiser");
  y.Value("reprojection_weight", o.sft.reprojection_weight);
  y.Value("huber_px", o.sft.huber_px);
  y.Value("stretch_weight", o.sft.stretch_weight);
  y.Value("bending_weight", o.sft.bending_weight);
  y.Value("bending_form", BendingFormName(o.sft.bending));
  y.Value("rest_weight", o.sft.rest_weight);
  y.Value("camera_prior_rotation", w_rot);
  y.Value("camera_prior_translation", w_trans);
  y.Value("rings", o.sft.rings);
  y.Value("iterations_per_round", o.sft.iterations_per_round);
  y.Value("final_round_iterations", o.sft.final_round_iterations);
  y.Value("final_round_tolerance", o.sft.final_round_tolerance);
  y.Value("restart_blend", o.sft.restart_blend);
  y.Value("restart_iterations", o.sft.restart_iterations);
  y.Value("restart_score_cap_px", o.sft.restart_score_cap_px);
  y.Value("solver", SftSolverName(o.sft.solver));
  y.Value("banded_factorisation", BandedFactorisationName(o.sft.banded_factorisation));
  y.Value("linear_solver", SftLinearSolverName(o.sft.linear_solver));
  std::vector<double> thr(o.sft.outlier_thresholds_px.begin(), o.sft.outlier_thresholds_px.end());
  y.Numbers("outlier_thresholds_px", thr);
  y.EndMap();
  y.BeginMap("result");
  y.Value("embedded_points", r.embedded_points);
  y.Value("lost_frames", r.lost_frames);
  y.Value("restarted_frames", r.restarted_frames);
  y.Value("cost_sum", r.cost_sum);
  y.Value("mean_ms_per_frame", r.mean_ms_per_frame);
  y.Value("mean_inlier_fraction", r.mean_inlier_fraction);
  y.Value("true_path_length_m", r.path_length_m);
  y.Value("representation_rmse_mm", r.representation_rmse_mm);
  y.Value("representation_camera_rmse_mm", r.representation_camera_rmse_mm);
  y.Value("gauge_ate_mm", r.gauge_ate_mm);
  y.EndMap();
  y.Node("config", cl.table().ToYaml());
  StagedOutputDir staged;
  st = staged.Begin(out, RunFolderKind());
  if (st.ok())
    st = WriteRunFolder(staged.staging_dir(), r.run, y.str(),
                        {{"template_rest", r.rest}, {"template_final", r.final_mesh}});
  if (st.ok()) st = staged.Commit();
  if (!st.ok()) return ReportError("sft", st.message(), 1);
  std::printf(
      "sft on %s: %d frames, %d embedded points, %d lost, %d kept the second start, inliers "
      "%.1f %%, %.2f ms per frame (max %.2f)\n",
      seq_dir.c_str(), static_cast<int>(r.run.frames.size()), r.embedded_points, r.lost_frames,
      r.restarted_frames, 100 * r.mean_inlier_fraction, r.mean_ms_per_frame, r.max_ms_per_frame);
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
