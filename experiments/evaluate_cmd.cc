// sdslam evaluate: scores a run folder against a sequence's ground truth (docs/metrics.md).
#include <cstdio>
#include <string>

#include "eval/evaluate.h"
#include "experiments/command_line.h"
#include "experiments/commands.h"
#include "experiments/progress.h"
#include "experiments/run_folder.h"
#include "io/atomic_file.h"
#include "io/run_io.h"
#include "io/sequence.h"

namespace sdslam {

int EvaluateCommand(int argc, char** argv) {
  EvaluateOptions o;
  std::string run_dir, seq_dir;
  bool quiet = false, allow_empty = false, any_sequence = false;
  CommandLine cl(
      "evaluate", "sdslam evaluate --run RUN --sequence SEQ [options]",
      "Scores a run (trajectory.txt, frames.csv, points.csv) against a sequence's ground "
      "truth: per-frame\n"
      "scale fits and 3D errors under three protocols, scale drift, tracked fraction and "
      "the trajectory\n"
      "error after a Sim(3) alignment. Writes RUN/metrics.json and RUN/frames_eval.csv.");
  cl.Plain("run", &run_dir, "run folder");
  cl.Plain("sequence", &seq_dir, "sequence folder with groundtruth/");
  cl.table().Enum("protocol", &o.protocol, ScaleProtocolName, ParseScaleProtocol,
                  {ScaleProtocol::kRmse, ScaleProtocol::kSdDefSlam, ScaleProtocol::kNrSlam},
                  "scale fit for scale_drift (all errors are always reported)");
  cl.Flag("protocol", "protocol");
  cl.Int("min-points", "min_points", &o.min_points,
         "frames with fewer usable points are not evaluated (the SD-DefSLAM code used 50)");
  cl.Double("depth-agreement", "depth_agreement", &o.depth_agreement,
            "bilinear ground-truth depth only if the 4 neighbours agree within this fraction");
  cl.Double("inlier-sigmas", "sd_defslam.inlier_sigmas", &o.sd_defslam.inlier_sigmas,
            "sd-defslam: inlier threshold in robust standard deviations");
  cl.Double("keep-fraction", "nr_slam.keep_fraction", &o.nr_slam.keep_fraction,
            "nr-slam: fraction of the best points kept");
  cl.PlainSwitch("quiet", &quiet, "no progress output");
  cl.PlainSwitch("any-sequence", &any_sequence,
                 "score the run even when its run.yaml says it was made on another sequence "
                 "(another image size or sequence fingerprint)");
  cl.PlainSwitch("allow-empty", &allow_empty,
                 "exit 0 even when no frame could be evaluated (the scores are then null)");
  cl.Require("run");
  cl.Require("sequence");
  if (const int code = cl.Parse(argc, argv); code >= 0) return code;
  std::string why;
  if (!o.Check(&why)) return ReportError("evaluate", cl.Explain(why), 2);
  auto fail = [](const Status& st) { return ReportError("evaluate", st.message(), 1); };
  SequenceReader seq;
  Status st = seq.Open(seq_dir);
  if (!st.ok()) return fail(st);
  if (!any_sequence) {
    st = CheckRunMadeOn(run_dir, seq);
    if (!st.ok()) return fail(Status::Error(st.message() + "; --any-sequence scores it anyway"));
  }
  RunData run;
  st = ReadRun(run_dir, &run);
  if (!st.ok()) return fail(st);
  EvaluationResult r;
  ProgressLine progress("evaluate", quiet);
  st = EvaluateRun(seq, run, o, &r, [&](int done, int total) { progress.Update(done, total); });
  progress.Finish();
  if (!st.ok()) return fail(st);
  st = WriteFileAtomic(run_dir + "/frames_eval.csv", FormatFramesEvalCsv(r));
  if (st.ok())
    st = WriteFileAtomic(run_dir + "/metrics.json", FormatMetricsJson(r, o, run_dir, seq_dir));
  if (!st.ok()) return fail(st);

  std::printf("evaluate %s against %s (protocol %s, min %d points)\n", run_dir.c_str(),
              seq_dir.c_str(), ScaleProtocolName(o.protocol), o.min_points);
  std::printf("  %-22s %d / %d (%d with points; %d skipped: fewer than %d usable points)\n",
              "frames evaluated", r.frames_evaluated, r.frames_total, r.frames_with_points,
              r.frames_skipped_few_points, o.min_points);
  std::printf("  %-22s %.3f\n", "tracked_fraction", r.tracked_fraction);
  if (r.frames_evaluated == 0) {
    std::printf("  %-22s n/a    (no frame evaluated: nothing to score; metrics.json says null)\n",
                "rmse_mm, scale_drift");
  } else {
    std::printf("  %-22s %.2f   (rmse: per-frame least-squares scale, RMS 3D error)\n", "rmse_mm",
                r.rmse_mm);
    std::printf("  %-22s %.2f   (sd-defslam: LMedS scale, mean 3D error)\n", "mean_error_mm",
                r.mean_error_mm);
    std::printf("  %-22s %.2f   (nr-slam: IQR-trimmed depth scale, RMS 3D error)\n",
                "nr_slam_rmse_mm", r.nr_slam_rmse_mm);
    std::printf("  %-22s %.3f   (max/min scale %.3f)\n", "scale_drift", r.scale_drift,
                r.scale_max_over_min);
  }
  if (r.ate_rmse_mm && r.true_path_length_mm && *r.true_path_length_mm > 0)
    std::printf("  %-22s %.2f   (Sim(3)-aligned, %d poses; %.2f %% of the %.0f mm path)\n",
                "ate_rmse_mm", *r.ate_rmse_mm, r.ate_frames,
                100 * *r.ate_rmse_mm / *r.true_path_length_mm, *r.true_path_length_mm);
  else if (r.ate_rmse_mm)
    std::printf("  %-22s %.2f   (Sim(3)-aligned, %d poses)\n", "ate_rmse_mm", *r.ate_rmse_mm,
                r.ate_frames);
  else
    std::printf("  %-22s n/a    (fewer than 3 poses matched in trajectory.txt)\n", "ate_rmse_mm");
  if (r.camera_surface_rmse_mm)
    std::printf("  %-22s %.2f   (camera vs the surface it sees, per-frame similarity; %.2f deg)\n",
                "camera_surface_rmse_mm", *r.camera_surface_rmse_mm, *r.camera_surface_rot_deg);
  if (r.tracks.off_4px_fraction)
    std::printf(
        "  %-22s %.3f  (of %ld later observations of %ld points more than 4 px from "
        "their surface point; median %.2f px)\n",
        "track_off_4px_fraction", *r.tracks.off_4px_fraction, r.tracks.observations,
        r.tracks.points, *r.tracks.median_px);
  std::printf("  wrote %s/metrics.json and %s/frames_eval.csv\n", run_dir.c_str(), run_dir.c_str());
  if (r.frames_evaluated == 0 && !allow_empty)
    return ReportError("evaluate",
                       "no frame of " + run_dir + " could be evaluated (" +
                           std::to_string(r.frames_with_points) + " of " +
                           std::to_string(r.frames_total) + " frames have points, none with " +
                           std::to_string(o.min_points) +
                           " usable ones): the scores are null, not zero; pass --allow-empty "
                           "to accept that",
                       1);
  return 0;
}

}  // namespace sdslam
