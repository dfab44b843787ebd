// sdslam run: the SD-DefSLAM system on a sequence folder, an image folder or a video.
#include <algorithm>
#include <cstdio>
#include <memory>
#include <string>
#include <vector>

#include "core/io/sequence.h"
#include "core/io/text_io.h"
#include "core/io/yaml_writer.h"
#include "experiments/commands.h"
#include "experiments/flags.h"
#include "experiments/frame_source.h"
#include "experiments/output_dir.h"
#include "experiments/progress.h"
#include "experiments/run_folder.h"
#include "slam/system/system.h"

namespace sdslam {

namespace {

double Percentile(std::vector<double> v, double q) {
  if (v.empty()) return 0;
  std::sort(v.begin(), v.end());
  const size_t i = std::min(v.size() - 1, static_cast<size_t>(q * (v.size() - 1) + 0.5));
  return v[i];
}

const char* kTimingHeader =
    "frame,pyramid_ms,lk_ms,opt1_ms,search_ms,opt2_ms,keyframe_ms,total_ms,local_map,found_step1,found_step2,"
    "matched_fraction,inlier_fraction,new_template,reason\n";

RunFrameRow FrameRow(const FrameResult& r) {
  RunFrameRow row;
  row.frame = r.frame;
  row.timestamp = r.timestamp;
  row.state = r.state;
  row.keyframe = r.keyframe;
  row.n_tracked = r.n_tracked;
  row.n_inliers = r.n_inliers;
  row.n_map_points = r.n_map_points;
  row.ms_total = r.ms.total;
  return row;
}

void AppendTiming(std::string* out, const FrameResult& r) {
  char line[256];
  std::snprintf(line, sizeof line, "%d,%.3f,%.3f,%.3f,%.3f,%.3f,%.3f,%.3f,%d,%d,%d,%.4f,%.4f,%d,", r.frame,
                r.ms.pyramid, r.ms.lk, r.ms.opt1, r.ms.search, r.ms.opt2, r.ms.keyframe, r.ms.total, r.local_map,
                r.found_step1, r.found_step2, r.matched_fraction, r.inlier_fraction, r.new_template ? 1 : 0);
  *out += line;
  std::string reason = r.reason;
  std::replace(reason.begin(), reason.end(), ',', ';');
  *out += reason + "\n";
}

}  // namespace

int RunCommand(int argc, char** argv) {
  SystemOptions o;
  std::string seq_dir, images, video, calib, out, policy = "adaptive", templ = "grid", local = "homography";
  bool gt_masks = false, sequential = false, quiet = false, no_ssim = false;
  int max_frames = 0;
  FlagSet flags(
      "sdslam run (--sequence SEQ | --images DIR --calib calib.yaml | --video FILE --calib calib.yaml) --out RUN [options]",
      "The SD-DefSLAM system: photometric deformable tracking at frame rate, NRSfM mapping on keyframes in\n"
      "its own thread (or, with --sequential, in the same thread, deterministically). Writes a run folder\n"
      "(docs/formats.md) plus timing.csv and mapping.log; score it with `sdslam evaluate`.");
  flags.String("sequence", &seq_dir, "sequence folder (docs/formats.md)");
  flags.String("images", &images, "folder of images (sorted by name), needs --calib");
  flags.String("video", &video, "video file, needs --calib");
  flags.String("calib", &calib, "ORB-SLAM / DefSLAM-style calibration YAML (Camera.fx, ...)");
  flags.String("out", &out, "run folder to write");
  flags.Bool("gt-masks", &gt_masks, "sequence: remove tool pixels with groundtruth/masks");
  flags.Bool("sequential", &sequential, "mapping in the tracking thread: deterministic, identical files every run");
  flags.Int("frames", &max_frames, "process at most N frames; 0 = all");
  flags.String("keyframes", &policy, "keyframe policy: adaptive (few tracked map points / much outside the template) | fixed (the original: every N frames, template every M)");
  flags.Int("keyframe-every", &o.keyframes.every, "fixed: a keyframe every N frames");
  flags.Int("template-every", &o.keyframes.template_every, "fixed: a new template every M frames");
  std::string init = "plane";
  flags.String("init", &init, "first template: plane (the original code's start, at the first frame) | nrsfm (over the first keyframes; a plane if it fails)");
  flags.Int("init-keyframes", &o.init.keyframes, "keyframes of the initial NRSfM");
  flags.Int("init-keyframe-every", &o.init.keyframe_every, "frames between the initial keyframes");
  flags.String("template", &templ, "template mesh: grid | delaunay");
  flags.Int("template-grid", &o.mapping.templ.grid, "grid template: nodes per side");
  flags.Int("max-points", &o.max_points, "tracked points the keyframes top up to");
  flags.Double("max-alignment-rms", &o.mapping.max_alignment_rms,
               "reject a new NRSfM surface whose scale alignment to the map leaves more RMS than this share of depth");
  std::string nrsfm_refine = "none";
  flags.String("nrsfm-refine", &nrsfm_refine,
               "mapping, after NRSfM: isometric (every keyframe's depths refined by edge-length preservation) | none (NRSfM's normals alone)");
  flags.Double("warp-smoothness", &o.mapping.warp.smoothness, "mapping: bending weight of the keyframe warps");
  flags.Double("nrsfm-max-uncertainty", &o.mapping.nrsfm.max_uncertainty,
               "mapping: NRSfM points whose k is less certain than this (normalised units) fail");
  flags.Double("iso-start-pull", &o.mapping.iso.start_pull,
               "mapping, isometric refinement: weight of a pull of each log-depth toward its start");
  flags.Int("min-inliers", &o.loss.min_inliers, "fewer inliers: LOST");
  flags.String("local-map", &local, "step-2 tracker: homography (paper eq. 3) | gain-bias | basic");
  flags.Int("local-map-levels", &o.step2.tracker.lk.levels, "step-2 tracker: pyramid levels (paper: 1)");
  flags.Double("local-map-max-px", &o.step2.max_px, "step 2: a re-found point further than this from its projection is dropped");
  std::string step1 = "homography";
  flags.String("step1", &step1, "step-1 tracker: homography (eq. 3, the patch warped by the last estimate's geometry) | gain-bias (translation, eq. 2)");
  flags.Int("reinit-after", &o.loss.reinit_after,
            "after N consecutive LOST frames start a new map from the current frame (a plane at the lost map's depth); 0 = stay LOST");
  flags.Int("max-templates", &o.keyframes.max_templates, "make at most N templates (the first included); 0 = no limit");
  bool defer_new = false;
  flags.Bool("defer-new-points", &defer_new, "new keypoints wait for the next template instead of joining the current one");
  flags.Int("embed-new-below", &o.join.embed_new_below,
            "new keypoints join the current template only while fewer than N of its points are tracked; 0 = always");
  flags.Double("map-fit-reach-px", &o.mapping.map_fit_reach_px,
               "a template fitted to the map (NRSfM failed) covers points within X px of the map's; 0 = all");
  flags.Double("plane-margin", &o.mapping.initial_plane_margin,
               "plane start: the grid reaches this share of the keypoints' box beyond it on every side (0..0.5)");
  bool no_mesh_fit = false;
  flags.Bool("map-fit-smooth", &no_mesh_fit,
             "a template fitted to the map (NRSfM failed) takes a smooth fit of its points' depths everywhere, not its mesh");
  flags.Int("join-widen-below", &o.join.widen_below,
            "new keypoints may join one ring further while fewer than N template points are tracked");
  flags.Int("join-support-rings", &o.join.support_rings,
            "new keypoints join only faces within N rings of the frame's inlier observations; -1 = anywhere");
  flags.Bool("no-ssim", &no_ssim, "disable the SSIM rejection of both steps");
  double ssim1 = -1, ssim2 = -1;
  flags.Double("ssim", &ssim1, "step 1: SSIM threshold (paper: 0.85); -1 = that default");
  flags.Double("ssim-local-map", &ssim2, "step 2: SSIM threshold (paper: 0.75); -1 = that default");
  flags.Double("w-stretch", &o.sft.stretch_weight, "deformable optimisation: stretching weight");
  flags.Double("w-bend", &o.sft.bending_weight, "deformable optimisation: bending weight");
  flags.Double("w-rest", &o.sft.rest_weight, "deformable optimisation: pull toward rest");
  flags.Double("sft-restart-blend", &o.sft.restart_blend,
               "deformable optimisation: also solve from the start moved this fraction back to "
               "rest, keep the better by consensus (0 = one start; `sdslam sft` uses 0.5)");
  bool banded_wide = false;
  flags.Bool("banded-wide", &banded_wide, "banded solver: the exact Gauss-Newton matrix in a band twice as wide (default: bending's wide couplings bounded on the diagonal)");
  flags.String("solver", &o.sft.solver, "deformable optimisation: ceres | banded");
  flags.String("linear-solver", &o.sft.linear_solver,
               "deformable optimisation, ceres: sparse-cholesky | cgnr | dense-cholesky");
  flags.Bool("quiet", &quiet, "no progress output");
  flags.Require("out");
  if (const int code = ParseCommandLine(&flags, argc, argv, "run"); code >= 0) return code;
  o.sft.banded_narrow = !banded_wide;
  const int inputs = !seq_dir.empty() + !images.empty() + !video.empty();
  if (inputs != 1) return ReportError("run", "give exactly one of --sequence, --images, --video", 2);
  if (!seq_dir.empty() && !calib.empty())
    return ReportError("run", "--calib is for --images and --video (a sequence has its calib.yaml)", 2);
  if (seq_dir.empty() && calib.empty()) return ReportError("run", "--images and --video need --calib", 2);
  if (gt_masks && seq_dir.empty()) return ReportError("run", "--gt-masks needs --sequence", 2);
  if (!ParseKeyframePolicy(policy, &o.keyframes.policy))
    return ReportError("run", "keyframes must be fixed or adaptive, not '" + policy + "'", 2);
  if (init != "nrsfm" && init != "plane") return ReportError("run", "init must be nrsfm or plane, not '" + init + "'", 2);
  o.mapping.initial_plane = init == "plane";
  if (nrsfm_refine != "isometric" && nrsfm_refine != "none")
    return ReportError("run", "nrsfm-refine must be isometric or none, not '" + nrsfm_refine + "'", 2);
  o.mapping.isometric_refine = nrsfm_refine == "isometric";
  o.mapping.map_fit_on_mesh = !no_mesh_fit;
  if (!ParseTemplateKind(templ, &o.mapping.templ.kind))
    return ReportError("run", "template must be grid or delaunay, not '" + templ + "'", 2);
  if (!ParseTrackerModel(local, &o.step2.tracker.model))
    return ReportError("run", "unknown local-map tracker '" + local + "'", 2);
  if (ssim1 != -1) o.step1.tracker.ssim.threshold = ssim1;
  if (ssim2 != -1) o.step2.tracker.ssim.threshold = ssim2;
  o.step1.tracker.ssim.enabled = o.step2.tracker.ssim.enabled = !no_ssim;
  if (step1 != "gain-bias" && step1 != "homography")
    return ReportError("run", "step1 must be gain-bias or homography, not '" + step1 + "'", 2);
  o.step1.homography = step1 == "homography";
  o.join.embed_new_points = !defer_new;
  o.sequential = sequential;
  if (max_frames < 0) return ReportError("run", "frames must be >= 0", 2);
  std::string why;
  if (!o.Check(&why)) return ReportError("run", why, 2);

  std::unique_ptr<FrameSource> source;
  Status st = !seq_dir.empty() ? OpenSequenceSource(seq_dir, gt_masks, &source)
              : !images.empty() ? OpenImageFolderSource(images, calib, &source)
                                : OpenVideoSource(video, calib, &source);
  if (!st.ok()) return ReportError("run", st.message(), 1);
  const int total = max_frames > 0 && source->num_frames() > 0 ? std::min(max_frames, source->num_frames())
                                                                : (max_frames > 0 ? max_frames : source->num_frames());
  StagedOutputDir staged;
  st = staged.Begin(out, "run.yaml", "# sdslam run");
  if (!st.ok()) return ReportError("run", st.message(), 1);

  System system(source->camera(), o);
  RunData run;
  std::string timing = kTimingHeader;
  std::vector<double> ms;
  ProgressLine progress("run", quiet);
  int done = 0, lost_streak_start = -1;
  while (max_frames == 0 || done < max_frames) {
    SourceFrame f;
    bool got = false;
    st = source->Next(&f, &got);
    if (!st.ok()) return ReportError("run", st.message(), 1);
    if (!got) break;
    FrameResult r;
    st = system.Track(f.index, f.timestamp, f.image, f.mask, &r);
    if (!st.ok()) return ReportError("run", f.name + ": " + st.message(), 1);
    run.frames.push_back(FrameRow(r));
    if (r.has_pose) run.trajectory.push_back({f.timestamp, r.world_from_cam});
    for (const PointEstimate& p : r.points) run.points.push_back({r.frame, p.point_id, p.uv, p.p_in_cam});
    AppendTiming(&timing, r);
    if (r.state != TrackingState::kNotInitialized) ms.push_back(r.ms.total);
    if (r.state == TrackingState::kLost) {
      if (lost_streak_start < 0) {
        lost_streak_start = f.index;
        if (!quiet) progress.Note("frame " + std::to_string(f.index) + ": LOST (" + r.reason + ")");
      }
    } else {
      lost_streak_start = -1;
    }
    ++done;
    progress.Update(done, total > 0 ? total : done);
  }
  system.Finish();
  progress.Finish();
  if (done == 0) return ReportError("run", source->description() + ": no frames", 1);
  const SystemStats& s = system.stats();
  int after_init = 0, tracked = 0;
  for (const RunFrameRow& f : run.frames)
    if (f.state != TrackingState::kNotInitialized || after_init > 0) {
      ++after_init;
      tracked += f.state == TrackingState::kOk || f.state == TrackingState::kRelocalized;
    }

  YamlWriter y;
  y.Comment("sdslam run (shared/spec/FORMATS.md v1)");
  y.Value("format_version", kFormatVersion);
  y.Value("command", JoinCommandLine(argc + 1, argv - 1));
  y.Value("method", "sd-defslam: photometric deformable tracking + NRSfM mapping");
  y.Value("input", source->description());
  if (!seq_dir.empty()) y.Value("sequence", seq_dir);
  y.Value("mode", sequential ? "sequential" : "parallel");
  y.Value("gt_masks", gt_masks);
  y.BeginMap("options");
  y.Value("keyframe_policy", KeyframePolicyName(o.keyframes.policy));
  y.Value("keyframe_every", o.keyframes.every);
  y.Value("template_every", o.keyframes.template_every);
  y.Value("init", init);
  y.Value("init_keyframes", o.init.keyframes);
  y.Value("init_keyframe_every", o.init.keyframe_every);
  y.Value("covisible_min_gap", o.covisible_min_gap);
  y.Value("template", TemplateKindName(o.mapping.templ.kind));
  y.Value("template_grid", o.mapping.templ.grid);
  y.Value("max_points", o.max_points);
  y.Value("embed_new_points", o.join.embed_new_points);
  y.Value("embed_new_below", o.join.embed_new_below);
  y.Value("join_support_rings", o.join.support_rings);
  y.Value("join_widen_below", o.join.widen_below);
  y.Value("map_fit_on_mesh", o.mapping.map_fit_on_mesh);
  y.Value("reinit_after_lost", o.loss.reinit_after);
  y.Value("map_fit_reach_px", o.mapping.map_fit_reach_px);
  y.Value("plane_margin", o.mapping.initial_plane_margin);
  y.Value("max_templates", o.keyframes.max_templates);
  y.Value("max_alignment_rms", o.mapping.max_alignment_rms);
  y.Value("nrsfm_refine", nrsfm_refine);
  y.Value("nrsfm_max_uncertainty", o.mapping.nrsfm.max_uncertainty);
  y.Value("warp_smoothness", o.mapping.warp.smoothness);
  y.Value("min_inliers", o.loss.min_inliers);
  y.Value("frame_tracker", o.step1.homography ? "homography (from the last estimate)" : TrackerModelName(o.step1.tracker.model));
  y.Value("local_map_tracker", TrackerModelName(o.step2.tracker.model));
  y.Value("local_map_levels", o.step2.tracker.lk.levels);
  y.Value("local_map_max_px", o.step2.max_px);
  y.Value("ssim", !no_ssim);
  y.Value("ssim_threshold", o.step1.tracker.ssim.threshold);
  y.Value("ssim_local_map_threshold", o.step2.tracker.ssim.threshold);
  y.Value("lk_window", o.step1.tracker.lk.window);
  y.Value("lk_levels", o.step1.tracker.lk.levels);
  y.Value("stretch_weight", o.sft.stretch_weight);
  y.Value("bending_weight", o.sft.bending_weight);
  y.Value("rest_weight", o.sft.rest_weight);
  y.Value("sft_restart_blend", o.sft.restart_blend);
  y.Value("solver", o.sft.solver);
  y.Value("linear_solver", o.sft.linear_solver);
  y.EndMap();
  y.BeginMap("result");
  y.Value("frames", done);
  y.Value("initialized_at_frame", s.initialized_at);
  y.Value("initialization", s.init_method.empty() ? "none" : s.init_method);
  y.Value("tracked_frames", tracked);
  y.Value("lost_frames", s.lost);
  y.Value("reinitialisations", s.reinitialisations);
  y.Value("keyframes", s.keyframes);
  y.Value("templates", s.templates);
  y.Value("templates_nrsfm", s.templates_nrsfm);
  y.Value("templates_map_fit", s.templates_map_fit);
  y.Value("templates_plane", s.templates_plane);
  y.Value("mapping_failed", s.mapping_failed);
  y.Value("mapping_skipped_busy", s.mapping_skipped_busy);
  y.Value("mapping_ms_mean", s.mapping_log.empty() ? 0.0 : s.mapping_ms_total / s.mapping_log.size());
  y.Value("mapping_ms_max", s.mapping_ms_max);
  y.Value("ms_per_frame_median", Percentile(ms, 0.5));
  y.Value("ms_per_frame_p95", Percentile(ms, 0.95));
  y.EndMap();
  std::string log;
  for (const std::string& line : s.mapping_log) log += line + "\n";
  st = WriteRunFolder(staged.staging_dir(), run, y.str(), system.MapMeshes(),
                      {{"timing.csv", timing}, {"mapping.log", log}});
  if (st.ok()) st = staged.Commit();
  if (!st.ok()) return ReportError("run", st.message(), 1);
  std::printf(
      "run: %d frames, initialised at frame %d (%s), tracked %d of %d after it (%.1f %%), %d keyframes, %d templates "
      "(%d nrsfm, %d map-fit), %d new maps after a loss, %.1f ms per frame (median; p95 %.1f)\n",
      done, s.initialized_at, s.init_method.empty() ? "not initialised" : s.init_method.c_str(), tracked, after_init,
      after_init ? 100.0 * tracked / after_init : 0.0, s.keyframes, s.templates, s.templates_nrsfm, s.templates_map_fit,
      s.reinitialisations, Percentile(ms, 0.5), Percentile(ms, 0.95));
  std::printf("  wrote %s%s\n", out.c_str(),
              seq_dir.empty() ? "" : (" (score it: sdslam evaluate --run " + out + " --sequence " + seq_dir + ")").c_str());
  return 0;
}

}  // namespace sdslam
