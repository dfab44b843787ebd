// sdslam run: the SD-DefSLAM system on a sequence folder, an image folder or a video.
#include <algorithm>
#include <chrono>
#include <cstdio>
#include <memory>
#include <string>
#include <vector>

#include <yaml-cpp/yaml.h>
#include "io/sequence.h"
#include "io/text_io.h"

#include "experiments/assets.h"
#include "experiments/command_line.h"
#include "experiments/commands.h"
#include "experiments/frame_source.h"
#include "experiments/masking.h"
#include "experiments/option_fields.h"
#include "experiments/output_dir.h"
#include "experiments/progress.h"
#include "experiments/run_folder.h"
#include "io/run_detail_io.h"
#include "io/yaml_writer.h"
#include "slam/system/system.h"

namespace sdslam {

namespace {

// The nearest-rank percentile (0 when empty), as timing.csv's summaries have always used.
double NearestRankPercentile(std::vector<double> v, double q) {
  if (v.empty()) return 0;
  std::sort(v.begin(), v.end());
  const size_t i = std::min(v.size() - 1, static_cast<size_t>(q * (v.size() - 1) + 0.5));
  return v[i];
}

const char* kTimingHeader =
    "frame,pyramid_ms,lk_ms,opt1_ms,search_ms,opt2_ms,keyframe_ms,total_ms,local_map,found_step1,"
    "found_step2,"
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
  std::snprintf(line, sizeof line, "%d,%.3f,%.3f,%.3f,%.3f,%.3f,%.3f,%.3f,%d,%d,%d,%.4f,%.4f,%d,",
                r.frame, r.ms.pyramid, r.ms.lk, r.ms.opt1, r.ms.search, r.ms.opt2, r.ms.keyframe,
                r.ms.total, r.local_map, r.found_step1, r.found_step2, r.matched_fraction,
                r.inlier_fraction, r.new_template ? 1 : 0);
  *out += line;
  std::string reason = r.reason;
  std::replace(reason.begin(), reason.end(), ',', ';');
  *out += reason + "\n";
}

// What `sdslam run` reads besides the system's options.
struct RunInput {
  std::string sequence, images, video, calib;
  bool gt_masks = false;
  int frames = 0;  // at most this many; 0: all
  MaskingInput masking;
};

// The run's command line: every flag onto a field of one table (input.*, system.*), which
// --config reads and run.yaml's `config:` writes.
void DefineRunFlags(CommandLine* cl, RunInput* in, SystemOptions* o) {
  OptionTable& t = cl->table();
  t.String("input.sequence", &in->sequence, "sequence folder (docs/formats.md)");
  t.String("input.images", &in->images, "folder of images (sorted by name), needs --calib");
  t.String("input.video", &in->video, "video file, needs --calib");
  t.String("input.calib", &in->calib, "ORB-SLAM / DefSLAM-style calibration YAML (Camera.fx, ...)");
  t.Bool("input.gt_masks", &in->gt_masks, "sequence: remove tool pixels with groundtruth/masks");
  t.Int("input.frames", &in->frames, "process at most N frames; 0 = all");
  AddMaskingFields(&t, "input", &in->masking);
  cl->Flag("mask", "input.mask");
  cl->Flag("cnn-model", "input.cnn.model");
  AddFields(&t, "system", o);
  cl->Flag(
      "mode", "system.mode",
      "data association: sd (the paper's photometric tracking) | defslam (the original "
      "DefSLAM's ORB features matched by projection; same template, optimisation and mapping)");
  cl->Flag("sequence", "input.sequence");
  cl->Flag("images", "input.images");
  cl->Flag("video", "input.video");
  cl->Flag("calib", "input.calib");
  cl->Switch("gt-masks", {{"input.gt_masks", "true"}},
             "sequence: remove tool pixels with groundtruth/masks");
  cl->Switch("sequential", {{"system.sequential", "true"}},
             "mapping in the tracking thread: deterministic, identical files every run");
  cl->Flag("frames", "input.frames");
  cl->Flag("keyframes", "system.keyframes.policy");
  cl->Flag("keyframe-every", "system.keyframes.every");
  cl->Flag("template-every", "system.keyframes.template_every");
  cl->Choice("init", "system.mapping.initial_plane", {{"plane", "true"}, {"nrsfm", "false"}},
             "first template: plane (the original code's start, at the first frame) | nrsfm (over "
             "the first keyframes; a plane if it fails)");
  cl->Flag("init-keyframes", "system.init.keyframes");
  cl->Flag("init-keyframe-every", "system.init.keyframe_every");
  cl->Flag("template", "system.mapping.templ.kind");
  cl->Flag("template-grid", "system.mapping.templ.grid");
  cl->Flag("max-points", "system.max_points");
  cl->Flag("max-alignment-rms", "system.mapping.max_alignment_rms");
  cl->Choice("nrsfm-refine", "system.mapping.isometric_refine",
             {{"isometric", "true"}, {"none", "false"}},
             "mapping, after NRSfM: isometric (every keyframe's depths refined by edge-length "
             "preservation) | none (NRSfM's normals alone)");
  cl->Flag("warp-smoothness", "system.mapping.warp.smoothness");
  cl->Flag("nrsfm-max-uncertainty", "system.mapping.nrsfm.max_uncertainty");
  cl->Flag("iso-start-pull", "system.mapping.iso.start_pull");
  cl->Flag("min-inliers", "system.loss.min_inliers");
  cl->Flag("local-map", "system.step2.tracker.model",
           "step-2 tracker: homography (paper eq. 3) | gain-bias | basic");
  cl->Flag("local-map-levels", "system.step2.tracker.lk.levels",
           "step-2 tracker: pyramid levels (paper: 1)");
  cl->Flag("local-map-max-px", "system.step2.max_px");
  cl->Choice(
      "step1", "system.step1.homography", {{"homography", "true"}, {"gain-bias", "false"}},
      "step-1 tracker: homography (eq. 3, the patch warped by the last estimate's geometry) | "
      "gain-bias (translation, eq. 2)");
  cl->Flag("reinit-after", "system.loss.reinit_after");
  cl->Switch("no-relocalisation", {{"system.relocalisation.enabled", "false"}},
             "after a loss, no relocalisation: only a new map after --reinit-after frames");
  cl->Flag("vocabulary", "system.relocalisation.vocabulary");
  cl->Flag("max-templates", "system.keyframes.max_templates");
  cl->Switch("defer-new-points", {{"system.join.embed_new_points", "false"}},
             "new keypoints wait for the next template instead of joining the current one");
  cl->Switch("lasting-tracks",
             {{"system.step1.flow_prior", "true"},
              {"system.step1.prior_fallback", "true"},
              {"system.step1.keep_rejected", "30"},
              {"system.mapping.carry_rest", "true"},
              {"system.mapping.carry_untracked", "true"},
              {"system.mapping.join_outside_old", "true"},
              {"system.mapping.reanchor_new_template", "false"},
              {"system.mapping.tri_ref_from_estimate", "false"}},
             "tracks that last (docs/system.md): step 1 seeded by the previous image's flow, "
             "rejected points followed on (both the defaults since session 33), new templates "
             "keep the old rest shape and points and take new points only beyond the old "
             "template");
  cl->Switch(
      "window-on-plane-start",
      {{"system.mapping.window.enabled", "true"},
       {"system.mapping.window.first_keyframes", "6"},
       {"system.mapping.window.plane_only", "true"}},
      "the window adjustment at the first 6 keyframes of a plane start, which it corrects "
      "(docs/results.md: with --lasting-tracks, mandala level 4 14.4 mm median over 8 seeds)");
  cl->Flag("embed-new-below", "system.join.embed_new_below");
  cl->Flag("map-fit-reach-px", "system.mapping.map_fit_reach_px");
  cl->Flag("plane-margin", "system.mapping.initial_plane_margin");
  cl->Switch("map-fit-smooth", {{"system.mapping.map_fit_on_mesh", "false"}},
             "a template fitted to the map (NRSfM failed) takes a smooth fit of its points' depths "
             "everywhere, not its mesh");
  cl->Flag("join-widen-below", "system.join.widen_below");
  cl->Flag("join-support-rings", "system.join.support_rings");
  cl->Switch("no-ssim",
             {{"system.step1.tracker.ssim.enabled", "false"},
              {"system.step2.tracker.ssim.enabled", "false"}},
             "disable the SSIM rejection of both steps");
  cl->Flag("ssim", "system.step1.tracker.ssim.threshold", "step 1: SSIM threshold (paper: 0.85)");
  cl->Flag("ssim-local-map", "system.step2.tracker.ssim.threshold",
           "step 2: SSIM threshold (paper: 0.75)");
  cl->Flag("w-stretch", "system.sft.stretch_weight");
  cl->Flag("w-bend", "system.sft.bending_weight");
  cl->Flag("w-rest", "system.sft.rest_weight");
  cl->Flag("sft-restart-blend", "system.sft.restart_blend",
           "deformable optimisation: also solve from the start moved this fraction back to rest, "
           "keep the better by consensus (0 = one start; `sdslam sft` uses 0.5)");
  cl->Switch("banded-wide", {{"system.sft.banded_narrow", "false"}},
             "banded solver: the exact Gauss-Newton matrix in a band twice as wide (default: "
             "bending's wide couplings bounded on the diagonal)");
  cl->Flag("solver", "system.sft.solver");
  cl->Flag("linear-solver", "system.sft.linear_solver");
}

// The legacy flat summary of run.yaml's `options:` (the main options at a glance; `config:`
// holds them all).
void WriteOptionsSummary(const SystemOptions& o, YamlWriter* y) {
  y->BeginMap("options");
  y->Value("tracking", TrackingModeName(o.mode));
  y->Value("keyframe_policy", KeyframePolicyName(o.keyframes.policy));
  y->Value("keyframe_every", o.keyframes.every);
  y->Value("template_every", o.keyframes.template_every);
  y->Value("init", o.mapping.initial_plane ? "plane" : "nrsfm");
  y->Value("init_keyframes", o.init.keyframes);
  y->Value("init_keyframe_every", o.init.keyframe_every);
  y->Value("covisible_min_gap", o.covisible_min_gap);
  y->Value("template", TemplateKindName(o.mapping.templ.kind));
  y->Value("template_grid", o.mapping.templ.grid);
  y->Value("max_points", o.max_points);
  y->Value("embed_new_points", o.join.embed_new_points);
  y->Value("embed_new_below", o.join.embed_new_below);
  y->Value("join_support_rings", o.join.support_rings);
  y->Value("join_widen_below", o.join.widen_below);
  y->Value("map_fit_on_mesh", o.mapping.map_fit_on_mesh);
  y->Value("reinit_after_lost", o.reinit_after());
  y->Value("map_fit_reach_px", o.mapping.map_fit_reach_px);
  y->Value("plane_margin", o.mapping.initial_plane_margin);
  y->Value("max_templates", o.keyframes.max_templates);
  y->Value("max_alignment_rms", o.mapping.max_alignment_rms);
  y->Value("nrsfm_refine", o.mapping.isometric_refine ? "isometric" : "none");
  y->Value("nrsfm_max_uncertainty", o.mapping.nrsfm.max_uncertainty);
  y->Value("warp_smoothness", o.mapping.warp.smoothness);
  y->Value("min_inliers", o.loss.min_inliers);
  y->Value("frame_tracker", o.step1.homography ? "homography (from the last estimate)"
                                               : TrackerModelName(o.step1.tracker.model));
  y->Value("local_map_tracker", TrackerModelName(o.step2.tracker.model));
  y->Value("local_map_levels", o.step2.tracker.lk.levels);
  y->Value("local_map_max_px", o.step2.max_px);
  y->Value("ssim", o.step1.tracker.ssim.enabled);
  y->Value("ssim_threshold", o.step1.tracker.ssim.threshold);
  y->Value("ssim_local_map_threshold", o.step2.tracker.ssim.threshold);
  y->Value("lk_window", o.step1.tracker.lk.window);
  y->Value("lk_levels", o.step1.tracker.lk.levels);
  y->Value("stretch_weight", o.sft.stretch_weight);
  y->Value("bending_weight", o.sft.bending_weight);
  y->Value("rest_weight", o.sft.rest_weight);
  y->Value("sft_restart_blend", o.sft.restart_blend);
  y->Value("solver", SftSolverName(o.sft.solver));
  y->Value("linear_solver", SftLinearSolverName(o.sft.linear_solver));
  y->EndMap();
}

// The frames, one by one through the system: what the run folder gets and the figures of
// run.yaml's result map.
struct RunLoop {
  RunData run;
  std::string timing = kTimingHeader;
  std::string associations = kAssociationsHeader;  // associations.csv
  std::vector<RunFrameNodes> nodes;                // map/nodes.bin and map/nodes.csv
  std::vector<double> ms, mask_ms;                 // per tracked frame; per masked frame
  int done = 0;
  std::string not_initialised_reason;  // the last frame's, while the system never initialised
  std::string input_warning;           // the source ended before what it announced
};

Status RunFrames(FrameSource* source, const MaskingSetup& masking, int max_frames, int total,
                 bool quiet, System* system, RunLoop* out) {
  ProgressLine progress("run", quiet);
  int lost_streak_start = -1;
  while (max_frames == 0 || out->done < max_frames) {
    SourceFrame f;
    bool got = false;
    SDSLAM_RETURN_IF_ERROR(source->Next(&f, &got));
    if (!got) break;
    FrameResult r;
    // The providers' masks joined to the sequence's (when --mask gt / --gt-masks).
    cv::Mat mask = f.mask;
    if (!masking.providers.empty()) {
      const auto m0 = std::chrono::steady_clock::now();
      cv::Mat provided;
      SDSLAM_RETURN_IF_ERROR(CombinedMask(masking.providers, f.image, &provided)
                                 .WithContext(f.name + ": frame " + std::to_string(f.index)));
      mask = mask.empty() ? provided : (mask | provided);
      out->mask_ms.push_back(
          std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - m0).count());
    }
    SDSLAM_RETURN_IF_ERROR(
        system->Track(f.index, f.timestamp, f.image, mask, &r).WithContext(f.name));
    out->run.frames.push_back(FrameRow(r));
    if (r.has_pose) out->run.trajectory.push_back({f.timestamp, r.world_from_cam});
    for (const PointEstimate& p : r.points)
      out->run.points.push_back({r.frame, p.point_id, p.uv, p.p_in_cam});
    AppendTiming(&out->timing, r);
    for (const Association& a : r.associations)
      AppendAssociationRow(&out->associations, {r.frame, a.point_id, a.uv, a.step, a.inlier});
    if (r.template_number >= 0 && r.nodes_in_cam.rows() > 0)
      out->nodes.push_back({r.frame, r.template_number, std::move(r.nodes_in_cam)});
    if (r.state != TrackingState::kNotInitialized) out->ms.push_back(r.ms.total);
    if (r.state == TrackingState::kNotInitialized && system->stats().initialized_at < 0)
      out->not_initialised_reason = r.reason;
    if (r.state == TrackingState::kLost) {
      if (lost_streak_start < 0) {
        lost_streak_start = f.index;
        if (!quiet) progress.Note("frame " + std::to_string(f.index) + ": LOST (" + r.reason + ")");
      }
    } else {
      lost_streak_start = -1;
    }
    ++out->done;
    progress.Update(out->done, total > 0 ? total : out->done);
  }
  system->Finish();
  progress.Finish();
  if (out->done == 0) return Status::Error(source->description() + ": no frames");
  // A video whose header announced more frames than could be decoded: say so, do not end as if
  // the whole file had been read.
  if (source->num_frames() > 0 && out->done < total)
    out->input_warning = source->description() + ": announced " +
                         std::to_string(source->num_frames()) + " frames, only " +
                         std::to_string(out->done) +
                         " could be read (the rest is missing or cannot be decoded)";
  return Status::Ok();
}

// Frames tracked (OK or RELOCALIZED) and frames from the first initialisation on.
void CountTracked(const RunData& run, int* tracked, int* after_init) {
  *tracked = *after_init = 0;
  for (const RunFrameRow& f : run.frames)
    if (f.state != TrackingState::kNotInitialized || *after_init > 0) {
      ++*after_init;
      *tracked += f.state == TrackingState::kOk || f.state == TrackingState::kRelocalized;
    }
}

struct RunDescription {
  std::string command, input, sequence, vocabulary_path;
  std::string sequence_fingerprint;  // SequenceReader::Fingerprint, with --sequence
  int width = 0, height = 0;         // the input's image size
  bool gt_masks = false;
  const MaskingSetup* masking = nullptr;
  const Vocabulary* vocabulary = nullptr;
  YAML::Node config;
};

std::string RunYaml(const RunDescription& d, const SystemOptions& o, const SystemStats& s,
                    const RunLoop& loop) {
  int tracked = 0, after_init = 0;
  CountTracked(loop.run, &tracked, &after_init);
  YamlWriter y;
  y.Comment("sdslam run (shared/spec/FORMATS.md v1)");
  y.Value("format_version", kFormatVersion);
  y.Value("command", d.command);
  y.Value("method", o.mode == TrackingMode::kDefslam
                        ? "defslam: ORB features matched by projection + NRSfM mapping"
                        : "sd-defslam: photometric deformable tracking + NRSfM mapping");
  y.Value("tracking", TrackingModeName(o.mode));
  y.Value("input", d.input);
  if (!d.sequence.empty()) y.Value("sequence", d.sequence);
  // What `sdslam evaluate` and `sdslam report` check against the sequence they are given.
  if (!d.sequence_fingerprint.empty()) y.Value("sequence_fingerprint", d.sequence_fingerprint);
  y.Ints("image_size", {d.width, d.height});
  y.Value("mode", o.sequential ? "sequential" : "parallel");
  y.Value("gt_masks", d.gt_masks);
  y.BeginMap("masking");
  {
    std::string names;
    for (const std::string& n : d.masking->names) names += (names.empty() ? "" : ",") + n;
    if (d.gt_masks && names.find("gt") == std::string::npos)
      names = names.empty() ? "gt" : "gt," + names;
    y.Value("providers", names.empty() ? "none" : names);
    if (!d.masking->cnn_model.empty()) y.Value("cnn_model", d.masking->cnn_model);
    y.Value("ms_per_frame_median", NearestRankPercentile(loop.mask_ms, 0.5));
  }
  y.EndMap();
  WriteOptionsSummary(o, &y);
  y.BeginMap("relocalisation");
  y.Value("enabled", o.relocalisation.enabled);
  if (d.vocabulary) {
    y.Value("vocabulary", d.vocabulary_path);
    y.Value("words", d.vocabulary->num_words());
  }
  y.EndMap();
  y.BeginMap("result");
  y.Value("frames", loop.done);
  y.Value("initialized_at_frame", s.initialized_at);
  if (s.initialized_at < 0) y.Value("not_initialised_because", loop.not_initialised_reason);
  if (!loop.input_warning.empty()) y.Value("input_warning", loop.input_warning);
  y.Value("initialization", s.init_method.empty() ? "none" : s.init_method);
  y.Numbers("initial_plane_tilt_deg", {s.plane_tilt_deg[0], s.plane_tilt_deg[1]});
  y.Value("tracked_frames", tracked);
  y.Value("lost_frames", s.lost);
  y.Value("reinitialisations", s.reinitialisations);
  y.Value("relocalisations", s.relocalisations);
  y.Value("relocalisation_attempts", s.relocalisation_attempts);
  y.Value("relocalisations_in_earlier_maps", s.earlier_map_relocalisations);
  y.Value("rigid_rescues", s.rescues);
  y.Value("rigid_rescues_tried", s.rescues_tried);
  y.Value("step2_rescues", s.step2_rescues);
  y.Value("relocalisation_ms_mean",
          s.relocalisation_attempts ? s.relocalisation_ms_total / s.relocalisation_attempts : 0.0);
  y.Value("keyframes", s.keyframes);
  y.Value("templates", s.templates);
  y.Value("templates_nrsfm", s.templates_nrsfm);
  y.Value("templates_map_fit", s.templates_map_fit);
  y.Value("templates_plane", s.templates_plane);
  y.Value("mapping_failed", s.mapping_failed);
  y.Value("map_fit_not_applied", s.map_fit_not_applied);
  y.Value("map_fit_gate_lifted", s.map_fit_gate_lifted);
  y.Value("join_gate_closed", s.join_gate_closed);
  y.Value("join_gate_lifted", s.join_gate_lifted);
  y.Value("mapping_skipped_busy", s.mapping_skipped_busy);
  y.Value("window_adjustments", s.window_adjustments);
  y.Value("mapping_ms_mean",
          s.mapping_log.empty() ? 0.0 : s.mapping_ms_total / s.mapping_log.size());
  y.Value("mapping_ms_max", s.mapping_ms_max);
  y.Value("ms_per_frame_median", NearestRankPercentile(loop.ms, 0.5));
  y.Value("ms_per_frame_p95", NearestRankPercentile(loop.ms, 0.95));
  y.EndMap();
  // Every option, as --config reads it: `sdslam run --config RUN/run.yaml` runs this again.
  y.Node("config", d.config);
  return y.str();
}

// Checks the input flags against each other; 0 when they are usable, else the exit code (an
// error already reported).
int CheckRunInput(const CommandLine& cl, RunInput* in, MaskingSetup* masking) {
  // An input given on the command line replaces the config's.
  if (cl.given("sequence") || cl.given("images") || cl.given("video")) {
    if (!cl.given("sequence")) in->sequence.clear();
    if (!cl.given("images")) in->images.clear();
    if (!cl.given("video")) in->video.clear();
  }
  const int inputs = !in->sequence.empty() + !in->images.empty() + !in->video.empty();
  if (inputs != 1)
    return ReportError("run", "give exactly one of --sequence, --images, --video", 2);
  if (!in->sequence.empty() && !in->calib.empty())
    return ReportError("run", "--calib is for --images and --video (a sequence has its calib.yaml)",
                       2);
  if (in->sequence.empty() && in->calib.empty())
    return ReportError("run", "--images and --video need --calib", 2);
  if (Status mst = MakeMasking(in->masking, masking); !mst.ok())
    return ReportError("run", cl.Explain(mst.message(), "input."), 2);
  if (masking->gt) in->gt_masks = true;
  if (in->gt_masks && in->sequence.empty())
    return ReportError("run", "--gt-masks needs --sequence (so does --mask gt)", 2);
  if (in->frames < 0) return ReportError("run", "frames must be >= 0 (--frames)", 2);
  return 0;
}

}  // namespace

int RunCommand(int argc, char** argv) {
  SystemOptions o;
  o.sequential = false;  // the command's default: mapping in its own thread
  RunInput in;
  std::string out;
  bool quiet = false;
  CommandLine cl(
      "run",
      "sdslam run (--sequence SEQ | --images DIR --calib calib.yaml | --video FILE --calib "
      "calib.yaml) --out RUN [options]",
      "The SD-DefSLAM system: photometric deformable tracking at frame rate, NRSfM mapping "
      "on keyframes in\nits own thread (or, with --sequential, in the same thread, "
      "deterministically). Writes a run folder\n(docs/formats.md) plus timing.csv and "
      "mapping.log; score it with `sdslam evaluate`.\n`sdslam run --config RUN/run.yaml "
      "--out RUN2` runs RUN again with every option it used.");
  DefineRunFlags(&cl, &in, &o);
  cl.Plain("out", &out, "run folder to write");
  cl.PlainSwitch("quiet", &quiet, "no progress output");
  cl.Require("out");
  if (const int code = cl.Parse(argc, argv); code >= 0) return code;
  MaskingSetup masking;
  if (const int code = CheckRunInput(cl, &in, &masking); code != 0) return code;
  std::string why;
  if (!o.Check(&why)) return ReportError("run", cl.Explain(why, "system."), 2);
  // The options as the mode uses them, so that run.yaml records what ran (ForMode).
  o = ForMode(o);
  auto fail = [](const Status& st) { return ReportError("run", st.message(), 1); };

  std::unique_ptr<FrameSource> source;
  Status st = !in.sequence.empty() ? OpenSequenceSource(in.sequence, in.gt_masks, &source)
              : !in.images.empty() ? OpenImageFolderSource(in.images, in.calib, &source)
                                   : OpenVideoSource(in.video, in.calib, &source);
  if (!st.ok()) return fail(st);
  RunDescription d;
  if (!in.sequence.empty()) d.sequence_fingerprint = SequenceFingerprint(in.sequence);
  d.width = source->camera().width;
  d.height = source->camera().height;
  const int total = in.frames > 0 && source->num_frames() > 0
                        ? std::min(in.frames, source->num_frames())
                        : (in.frames > 0 ? in.frames : source->num_frames());
  StagedOutputDir staged;
  if (st = staged.Begin(out, RunFolderKind()); !st.ok()) return fail(st);
  std::shared_ptr<const Vocabulary> vocabulary;
  if (o.relocalisation.enabled) {
    if (st = LoadRelocalisationVocabulary(o.relocalisation, &vocabulary, &d.vocabulary_path);
        !st.ok())
      return fail(st);
    d.vocabulary = vocabulary.get();
  }
  System system(source->camera(), o, vocabulary);
  RunLoop loop;
  if (st = RunFrames(source.get(), masking, in.frames, total, quiet, &system, &loop); !st.ok())
    return fail(st);

  const SystemStats& s = system.stats();
  d.command = JoinCommandLine(argc + 1, argv - 1);
  d.input = source->description();
  d.sequence = in.sequence;
  d.gt_masks = in.gt_masks;
  d.masking = &masking;
  d.config = cl.table().ToYaml();
  std::string log;
  for (const std::string& line : s.mapping_log) log += line + "\n";
  std::string nodes_bin, nodes_index;
  FormatNodes(loop.nodes, &nodes_bin, &nodes_index);
  st = WriteRunFolder(staged.staging_dir(), loop.run, RunYaml(d, o, s, loop), system.MapMeshes(),
                      {{"timing.csv", loop.timing},
                       {"mapping.log", log},
                       {"associations.csv", loop.associations},
                       {"map/nodes.bin", nodes_bin},
                       {"map/nodes.csv", nodes_index}});
  if (st.ok()) st = staged.Commit();
  if (!st.ok()) return fail(st);
  int tracked = 0, after_init = 0;
  CountTracked(loop.run, &tracked, &after_init);
  std::printf(
      "run: %d frames, initialised at frame %d (%s), tracked %d of %d after it (%.1f %%), %d "
      "keyframes, %d templates "
      "(%d nrsfm, %d map-fit), %d relocalised (%d in an earlier map), %d new maps after a loss, "
      "%.1f ms per frame (median; p95 %.1f)\n",
      loop.done, s.initialized_at,
      s.init_method.empty() ? "not initialised" : s.init_method.c_str(), tracked, after_init,
      after_init ? 100.0 * tracked / after_init : 0.0, s.keyframes, s.templates, s.templates_nrsfm,
      s.templates_map_fit, s.relocalisations, s.earlier_map_relocalisations, s.reinitialisations,
      NearestRankPercentile(loop.ms, 0.5), NearestRankPercentile(loop.ms, 0.95));
  if (s.initialized_at < 0)
    std::fprintf(stderr, "run: warning: the system never initialised (last frame: %s)\n",
                 loop.not_initialised_reason.c_str());
  if (!loop.input_warning.empty())
    std::fprintf(stderr, "run: warning: %s\n", loop.input_warning.c_str());
  std::printf("  wrote %s%s\n", out.c_str(),
              in.sequence.empty() ? ""
                                  : (" (score it: sdslam evaluate --run " + out + " --sequence " +
                                     in.sequence + ")")
                                        .c_str());
  return 0;
}

}  // namespace sdslam
