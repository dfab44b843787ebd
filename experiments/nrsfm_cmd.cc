// sdslam nrsfm: the mapping bench (warps, isometric NRSfM, shape-from-normals) against ground
// truth.
#include <cstdio>
#include <string>

#include "experiments/command_line.h"
#include "experiments/commands.h"
#include "experiments/nrsfm_experiment.h"
#include "experiments/output_dir.h"
#include "io/atomic_file.h"
#include "io/json_writer.h"
#include "io/ply_io.h"
#include "io/text_io.h"

namespace sdslam {

int NrsfmCommand(int argc, char** argv) {
  NrsfmExperimentOptions o;
  std::string seq_dir, out, keyframes = "0,5,10,15,20";
  CommandLine cl("nrsfm",
                 "sdslam nrsfm --sequence SEQ --keyframes 0,5,10,15,20 --out DIR [--noise-px S]",
                 "Isometric NRSfM for the first keyframe from the ground-truth tracks visible in "
                 "all the keyframes:\n"
                 "warps to the others, normals, shape-from-normals; writes DIR/metrics.json "
                 "(median_normal_error_deg,\n"
                 "depth_rmse_percent) and DIR/template.ply.");
  cl.String("sequence", "sequence", &seq_dir, "sequence folder with groundtruth/");
  cl.String("keyframes", "keyframes", &keyframes,
            "comma-separated frame indices; the first is the reference");
  cl.Plain("out", &out, "output folder");
  cl.String(
      "correspondences", "correspondences", &o.correspondences,
      "gt (the ground-truth tracks) | lk (tracked from the first keyframe by the gain-bias LK)");
  cl.Double("noise-px", "noise_px", &o.noise_px,
            "gt: Gaussian noise on the correspondences, pixels");
  cl.Uint64("seed", "seed", &o.seed, "seed of the noise");
  cl.Int("warp-grid", "warp.grid", &o.steps.warp.grid, "B-spline cells per side of the warps");
  cl.Double("warp-smoothness", "warp.smoothness", &o.steps.warp.smoothness,
            "bending weight of the warps");
  cl.Int("template-grid", "template_grid", &o.template_grid, "nodes per side of the template");
  cl.Double("max-residual", "nrsfm.max_residual", &o.steps.nrsfm.max_residual,
            "NRSfM: points above this residual fail");
  cl.Double("max-uncertainty", "nrsfm.max_uncertainty", &o.steps.nrsfm.max_uncertainty,
            "NRSfM: points whose k is less certain than this (normalised units) fail");
  std::string refine = "isometric", refine_init = "nrsfm";
  cl.String("refine", "refine", &refine,
            "after NRSfM: isometric (edge-length refinement of every keyframe's depths) | none");
  cl.String("refine-init", "refine_init", &refine_init,
            "starts of the refinement: nrsfm (planes and the NRSfM surface, the better kept) | "
            "plane (planes only)");
  cl.Int("refine-tilt-starts", "refine_tilt_starts", &o.steps.refine_tilt_starts,
         "refinement: also start from planes tilted in this many directions (0: none)");
  cl.Double("refine-tilt-deg", "refine_tilt_deg", &o.steps.refine_tilt_deg,
            "refinement: the tilted planes' angle, degrees");
  cl.Double("refine-tilt-min-gain", "refine_tilt_min_gain", &o.steps.refine_tilt_min_gain,
            "refinement: a tilted start is kept only when its edge RMS is this share below the "
            "untilted starts' best");
  cl.Double("refine-tilt-max-spread", "refine_tilt_max_spread", &o.steps.refine_tilt_max_spread,
            "refinement: ... and its reference depths span at most this ratio (p95 / p5)");
  cl.Int("iso-neighbours", "iso.neighbours", &o.steps.iso.neighbours,
         "refinement: k of the nearest-neighbour edges");
  cl.Int("iso-iterations", "iso.iterations", &o.steps.iso.iterations,
         "refinement: Levenberg-Marquardt iterations at most");
  cl.Int("iso-max-points", "iso.max_points", &o.steps.iso.max_points,
         "refinement: solved on an even subset of at most this many points");
  cl.Double("iso-start-pull", "iso.start_pull", &o.steps.iso.start_pull,
            "refinement: weight of a pull of each log-depth toward its start");
  cl.Double("iso-huber", "iso.huber", &o.steps.iso.huber,
            "refinement: Huber threshold, relative edge change");
  cl.Double("iso-max-point-rms", "iso.max_point_rms", &o.steps.iso.max_point_rms,
            "refinement: points whose edges change more (RMS, relative) fail");
  cl.Require("sequence");
  cl.Require("out");
  if (const int code = cl.Parse(argc, argv); code >= 0) return code;
  o.keyframes.clear();
  for (auto f : SplitFields(keyframes, ',')) {
    long k;
    if (!ParseInt(f, &k))
      return ReportError("nrsfm", "--keyframes: not a list of frame numbers: '" + keyframes + "'",
                         2);
    o.keyframes.push_back(static_cast<int>(k));
  }
  if (refine != "isometric" && refine != "none")
    return ReportError("nrsfm", "--refine must be isometric or none, not '" + refine + "'", 2);
  if (refine_init != "nrsfm" && refine_init != "plane")
    return ReportError("nrsfm", "--refine-init must be nrsfm or plane, not '" + refine_init + "'",
                       2);
  o.steps.refine = refine == "isometric";
  o.steps.refine_from_nrsfm = refine_init == "nrsfm";
  std::string why;
  if (!o.Check(&why)) return ReportError("nrsfm", cl.Explain(why), 2);
  SequenceReader seq;
  Status st = seq.Open(seq_dir);
  if (!st.ok()) return ReportError("nrsfm", st.message(), 1);
  StagedOutputDir staged;
  st = staged.Begin(out, MetricsFolderKind("nrsfm"));
  if (!st.ok()) return ReportError("nrsfm", st.message(), 1);
  NrsfmExperimentResult r;
  st = RunNrsfmExperiment(seq, o, &r);
  if (!st.ok()) return ReportError("nrsfm", st.message(), 1);
  // The refinement's start that was kept: plane, nrsfm, or tilt1..tiltK.
  const std::string start_name = r.refine_start == 1 ? std::string("nrsfm")
                                 : r.refine_start == 0
                                     ? std::string("plane")
                                     : "tilt" + std::to_string(r.refine_start - 1);
  JsonWriter j;
  j.Value("written_by", WrittenByText("nrsfm"));
  j.Value("sequence", seq_dir);
  j.Value("keyframes", keyframes);
  j.Value("correspondences", o.correspondences);
  j.Value("noise_px", o.noise_px);
  j.Value("ok", r.ok);
  j.Value("message", r.message);
  j.Value("points", r.points);
  j.Value("solved", r.solved);
  j.Value("median_normal_error_deg",
          r.ok ? std::optional<double>(r.median_normal_error_deg) : std::nullopt);
  j.Value("p90_normal_error_deg",
          r.ok ? std::optional<double>(r.p90_normal_error_deg) : std::nullopt);
  j.Value("depth_rmse_percent", r.ok ? std::optional<double>(r.depth_rmse_percent) : std::nullopt);
  if (o.correspondences == "lk") j.Value("correspondence_rms_px", r.correspondence_rms_px);
  {
    std::string w;
    for (double v : r.warp_rms_px) {
      if (!w.empty()) w += ',';
      w += FormatDouble(v, 4);
    }
    j.Value("warp_rms_px", w);
  }
  j.Value("refine", refine);
  j.Value("nrsfm_solved", r.nrsfm_solved);
  j.Value("nrsfm_median_normal_error_deg",
          r.nrsfm_median_normal_error_deg >= 0
              ? std::optional<double>(r.nrsfm_median_normal_error_deg)
              : std::nullopt);
  if (o.steps.refine) {
    j.Value("refine_edges", r.iso.edges);
    j.Value("refine_iterations", r.iso.iterations);
    j.Value("refine_initial_rms", r.iso.initial_rms);
    j.Value("refine_final_rms", r.iso.final_rms);
    j.Value("refine_ms", r.refine_ms);
    j.Value("refine_start", start_name);
  }
  st = WriteFileAtomic(staged.staging_dir() + "/metrics.json", j.str());
  if (st.ok() && r.ok) st = WritePly(staged.staging_dir() + "/template.ply", r.template_mesh);
  if (st.ok()) st = staged.Commit();
  if (!st.ok()) return ReportError("nrsfm", st.message(), 1);
  if (!r.ok) {
    std::printf("nrsfm on %s: FAILED: %s (wrote %s/metrics.json)\n", seq_dir.c_str(),
                r.message.c_str(), out.c_str());
    return 1;
  }
  std::printf("nrsfm on %s, keyframes %s: %d points, %d solved\n", seq_dir.c_str(),
              keyframes.c_str(), r.points, r.solved);
  std::printf("  median_normal_error_deg %.2f (p90 %.2f)  depth_rmse_percent %.2f\n",
              r.median_normal_error_deg, r.p90_normal_error_deg, r.depth_rmse_percent);
  if (r.nrsfm_median_normal_error_deg >= 0)
    std::printf("  infinitesimal planarity alone: %d solved, median normal error %.2f deg\n",
                r.nrsfm_solved, r.nrsfm_median_normal_error_deg);
  if (o.steps.refine)
    std::printf(
        "  isometric refinement (start kept: %s): %d edges, %d iterations, edge change rms "
        "%.4f -> %.4f, %.1f ms\n",
        start_name.c_str(), r.iso.edges, r.iso.iterations, r.iso.initial_rms, r.iso.final_rms,
        r.refine_ms);
  return 0;
}

}  // namespace sdslam
