// sdslam track: the point-tracking bench of the photometric trackers against ground truth.
#include <cstdio>
#include <string>

#include "experiments/command_line.h"
#include "experiments/commands.h"
#include "experiments/output_dir.h"
#include "experiments/progress.h"
#include "experiments/track_experiment.h"
#include "io/atomic_file.h"
#include "io/json_writer.h"

namespace sdslam {

int TrackCommand(int argc, char** argv) {
  TrackExperimentOptions o;
  std::string seq_dir, out, model = "gain-bias";
  bool no_ssim = false, quiet = false;
  CommandLine cl(
      "track",
      "sdslam track --sequence SEQ --out DIR --tracker basic|gain-bias|homography|opencv [options]",
      "Seeds tracks at the ground-truth positions of the tracks visible in frame 0 (and every K "
      "frames with\n"
      "--reseed-every), tracks them through the sequence with patches from their seed frame, and "
      "scores\n"
      "them against groundtruth/tracks.csv (docs/metrics.md). The homography tracker takes "
      "its\n"
      "geometry (surface normal, distance, local motion) from the ground truth. Writes "
      "DIR/tracks.csv\n"
      "(frame,track_id,u,v,status) and DIR/metrics.json.");
  cl.String("sequence", "sequence", &seq_dir, "sequence folder with groundtruth/");
  cl.Plain("out", &out, "output folder");
  cl.String("tracker", "tracker", &model, "basic | gain-bias | homography | opencv");
  cl.Int("window", "lk.window", &o.tracker.lk.window, "patch side, pixels (odd)");
  cl.Int("levels", "lk.levels", &o.tracker.lk.levels, "pyramid levels including full resolution");
  cl.Int("iterations", "lk.iterations", &o.tracker.lk.iterations,
         "Gauss-Newton iterations per level");
  cl.Double("epsilon", "lk.epsilon", &o.tracker.lk.epsilon, "convergence: step below this, pixels");
  cl.Double("min-eigenvalue", "lk.min_eigenvalue", &o.tracker.lk.min_eigenvalue,
            "untrackable below this gradient eigenvalue per pixel");
  cl.Double("ssim", "ssim.threshold", &o.tracker.ssim.threshold,
            "reject tracks whose SSIM is below this");
  cl.PlainSwitch("no-ssim", &no_ssim, "no SSIM rejection");
  cl.Int("reseed-every", "reseed_every", &o.reseed_every,
         "reseed the visible tracks not alive every K frames; 0 = never");
  cl.Int("frames", "frames", &o.max_frames, "use only the first N frames; 0 = all");
  cl.PlainSwitch("quiet", &quiet, "no progress output");
  cl.Require("sequence");
  cl.Require("out");
  if (const int code = cl.Parse(argc, argv); code >= 0) return code;
  if (!ParseTrackerModel(model, &o.tracker.model))
    return ReportError("track",
                       "unknown tracker '" + model + "' (basic, gain-bias, homography, opencv)", 2);
  o.tracker.ssim.enabled = !no_ssim;
  std::string why;
  if (!o.Check(&why)) return ReportError("track", cl.Explain(why), 2);
  auto fail = [](const Status& st) { return ReportError("track", st.message(), 1); };
  SequenceReader seq;
  Status st = seq.Open(seq_dir);
  if (!st.ok()) return fail(st);
  StagedOutputDir staged;
  st = staged.Begin(out, MetricsFolderKind("track"));
  if (!st.ok()) return fail(st);
  TrackExperimentResult r;
  ProgressLine progress("track " + model, quiet);
  st = RunTrackExperiment(seq, o, &r, [&](int d, int t) { progress.Update(d, t); });
  progress.Finish();
  if (!st.ok()) return fail(st);

  const PointTrackingMetrics& m = r.metrics;
  JsonWriter j;
  j.Value("written_by", WrittenByText("track"));
  j.Value("sequence", seq_dir);
  j.Value("tracker", model);
  j.Value("frames", r.frames);
  j.Value("median_error_px", m.median_error_px);
  j.Value("pts_within_0.5", m.pts_within[0]);
  j.Value("pts_within_1px", m.pts_within[1]);
  j.Value("pts_within_2", m.pts_within[2]);
  j.Value("pts_within_4", m.pts_within[3]);
  j.Value("pts_within_8", m.pts_within[4]);
  j.Value("pts_within_avg", m.pts_within_avg);
  j.Value("survival", m.survival);
  j.Value("false_track_rate", m.false_track_rate);
  j.Value("us_per_track", r.us_per_track);
  j.Value("ms_pyramid_per_frame", r.ms_pyramid_per_frame);
  j.Value("track_instances", m.instances);
  j.Value("track_calls", r.track_calls);
  j.Value("visible_pairs", m.visible_pairs);
  j.Value("reported_pairs", m.reported_pairs);
  j.BeginObject("statuses");
  for (const auto& [k, v] : r.statuses) j.Value(k, v);
  j.EndObject();
  j.BeginObject("options");
  j.Value("window", o.tracker.lk.window);
  j.Value("levels", o.tracker.lk.levels);
  j.Value("iterations", o.tracker.lk.iterations);
  j.Value("epsilon", o.tracker.lk.epsilon);
  j.Value("min_eigenvalue", o.tracker.lk.min_eigenvalue);
  j.Value("ssim_enabled", o.tracker.ssim.enabled);
  j.Value("ssim_threshold", o.tracker.ssim.threshold);
  j.Value("reseed_every", o.reseed_every);
  j.EndObject();
  st = WriteFileAtomic(staged.staging_dir() + "/tracks.csv", r.tracks_csv);
  if (st.ok()) st = WriteFileAtomic(staged.staging_dir() + "/metrics.json", j.str());
  if (st.ok()) st = staged.Commit();
  if (!st.ok()) return fail(st);
  std::printf("track %s on %s: %d frames, %d track instances\n", model.c_str(), seq_dir.c_str(),
              r.frames, m.instances);
  std::printf("  median_error_px %.3f  pts_within_1px %.3f  pts_within_avg %.3f\n",
              m.median_error_px, m.pts_within[1], m.pts_within_avg);
  std::printf("  survival %.3f  false_track_rate %.4f  us_per_track %.2f\n", m.survival,
              m.false_track_rate, r.us_per_track);
  std::printf("  wrote %s/tracks.csv and %s/metrics.json\n", out.c_str(), out.c_str());
  return 0;
}

}  // namespace sdslam
