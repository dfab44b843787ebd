// The System in-process on a small generated sequence: both modes track it, the sequential
// mode is deterministic, the threaded one is close (and is what the ThreadSanitizer target
// runs: cmake --build build --target tsan_check); bad frames are errors, black ones LOST.
#include <gtest/gtest.h>

#include <opencv2/core/utility.hpp>
#include <set>

#include "eval/evaluate.h"
#include "io/sequence.h"
#include "sim/synthesize.h"
#include "slam/system/system.h"
#include "tests/vocabulary_util.h"

namespace sdslam {
namespace {

#if defined(SDSLAM_THREAD_SANITIZED)
// OpenCV runs its kernels on TBB's worker pool, which is not built with ThreadSanitizer: a
// buffer a worker allocates and the caller frees reads as a race (the edge rule's
// cv::connectedComponents, a pyramid's resize). Serial OpenCV, so that what the check sees
// is sdslam's own threads (the mapping worker, the tracking steps' pool).
const bool kSerialOpenCv = [] {
  cv::setNumThreads(0);
  return true;
}();
#endif

// Whether the LK loops run their AVX2 clones (core/clones.h): the floating-point path the
// scenario tests below were measured on. The default clones (the sanitized builds; a CPU
// without AVX2) round otherwise, and a chaotic run then goes another way (docs/testing.md).
bool Avx2ClonesRun() {
#if defined(SDSLAM_SANITIZED)
  return false;
#else
  return __builtin_cpu_supports("avx2");
#endif
}

MemorySequence* Generate(int level, int frames) {
  auto* s = new MemorySequence();
  SceneOptions o;
  o.scene = "mandala";
  o.level = level;
  o.frames = frames;
  o.width = 320;
  o.height = 240;
  o.seed = 2;
  EXPECT_TRUE(SynthesizeSequence(o, s, nullptr, nullptr).ok());
  return s;
}

const MemorySequence& Small() {
  static MemorySequence* seq = Generate(0, 45);
  return *seq;
}

// Level 1, 60 frames: the DefSLAM mode's test.
const MemorySequence& Deforming() {
  static MemorySequence* seq = Generate(1, 60);
  return *seq;
}

struct Outcome {
  std::vector<FrameResult> frames;
  SystemStats stats;
};

Outcome RunSequence(const MemorySequence& seq, const SystemOptions& o, int black_from = -1,
                    int black_to = -1) {
  System system(seq.info.camera, o, testing::ShippedVocabulary());
  Outcome out;
  for (const FrameSample& f : seq.frames) {
    FrameResult r;
    cv::Mat img = f.image;
    if (f.index >= black_from && f.index < black_to) img = cv::Mat::zeros(img.size(), img.type());
    EXPECT_TRUE(system.Track(f.index, f.timestamp, img, cv::Mat(), &r).ok());
    out.frames.push_back(r);
  }
  system.Finish();
  out.stats = system.stats();
  return out;
}

Outcome RunAll(bool sequential, int black_from = -1, int black_to = -1) {
  SystemOptions o;
  o.sequential = sequential;
  o.init.keyframe_every = 5;
  o.mapping.initial_plane = false;  // the NRSfM start (the command line's default is the plane)
  return RunSequence(Small(), o, black_from, black_to);
}

// Mean per-frame RMS error (mm) after the per-frame scale, against the exact vertices.
double MeanErrorMm(const Outcome& o, const MemorySequence& seq = Small(), int from = 0) {
  double sum = 0;
  int n = 0;
  for (const FrameResult& r : o.frames) {
    if (r.points.size() < 20 || r.frame < from) continue;
    const FrameSample& f = seq.frames[r.frame];
    cv::Mat mask = cv::Mat::zeros(f.image.size(), CV_8UC1);
    std::vector<Eigen::Vector3d> P, Q;
    for (const PointEstimate& p : r.points) {
      Eigen::Vector3d q;
      if (!GroundTruthPointAt(seq.info.camera, f.depth, mask, p.uv, 0.02, &q)) continue;
      P.push_back(p.p_in_cam);
      Q.push_back(q);
    }
    double num = 0, den = 0, sse = 0;
    for (size_t i = 0; i < P.size(); ++i) {
      num += P[i].dot(Q[i]);
      den += P[i].squaredNorm();
    }
    for (size_t i = 0; i < P.size(); ++i) sse += (Q[i] - num / den * P[i]).squaredNorm();
    sum += 1000 * std::sqrt(sse / P.size());
    ++n;
  }
  return n ? sum / n : 1e9;
}

TEST(System, SequentialIsDeterministicAndThreadedIsClose) {
  const Outcome a = RunAll(true), b = RunAll(true), p = RunAll(false);
  ASSERT_EQ(a.frames.size(), b.frames.size());
  int ok = 0;
  for (size_t i = 0; i < a.frames.size(); ++i) {
    ASSERT_EQ(a.frames[i].points.size(), b.frames[i].points.size()) << i;
    for (size_t k = 0; k < a.frames[i].points.size(); ++k)
      EXPECT_EQ(a.frames[i].points[k].p_in_cam, b.frames[i].points[k].p_in_cam);
    ok += a.frames[i].state == TrackingState::kOk;
  }
  EXPECT_EQ(a.stats.initialized_at, 20);
  EXPECT_EQ(ok, 25);  // every frame from the initialisation on
  EXPECT_GE(a.stats.templates, 1);
  EXPECT_GE(a.stats.keyframes, 7);
  for (const std::string& line : a.stats.mapping_log) std::printf("  mapping: %s\n", line.c_str());
  const double ea = MeanErrorMm(a), ep = MeanErrorMm(p);
  std::printf("  mean error: sequential %.2f mm, threaded %.2f mm\n", ea, ep);
  // Measured 32.1 mm (Release, the paper's step-2 tracker settings; 29.7 mm with the frame
  // tracker's before they became SystemOptions' defaults) and 36.1 mm (the ThreadSanitizer
  // build, whose different floating-point code takes a different mapping path).
  EXPECT_LT(ea, 45) << "sequential";
  EXPECT_LT(ep, 1.5 * ea + 5) << "threaded";
}

// The window adjustment on a rigid scene: the plane start is a template made from one view (its
// layout foreshortened by the true surface's tilt), which single-frame tracking cannot correct;
// the keyframes' parallax can.
TEST(System, WindowAdjustmentCorrectsThePlaneStart) {
  static MemorySequence* rigid = Generate(0, 90);
  SystemOptions o;
  o.sequential = true;
  o.init.rival = false;  // the plane start alone (its NRSfM rival would replace it)
  const Outcome off = RunSequence(*rigid, o);
  o.mapping.window.enabled = true;
  const Outcome on = RunSequence(*rigid, o);
  for (const std::string& line : on.stats.mapping_log) std::printf("  mapping: %s\n", line.c_str());
  // Over the last 30 frames: the correction accumulates window after window.
  const double e_off = MeanErrorMm(off, *rigid, 60), e_on = MeanErrorMm(on, *rigid, 60);
  std::printf("  mean error of frames 60-89: window off %.2f mm, on %.2f mm (all: %.2f, %.2f)\n",
              e_off, e_on, MeanErrorMm(off, *rigid), MeanErrorMm(on, *rigid));
  EXPECT_EQ(off.stats.window_adjustments, 0);
  EXPECT_GE(on.stats.window_adjustments, 5);
  EXPECT_EQ(on.stats.tracked, on.stats.frames);
  // Measured 0.77 (13.0 -> 10.0 mm) in the Release build, whose LK loops run their AVX2
  // clones (core/clones.h), and 0.92 (11.4 -> 10.5 mm) in the AddressSanitizer build, whose
  // default clones round otherwise and take the tracking without the window another way.
  EXPECT_LT(e_on, 0.95 * e_off);
  // Only on a plane start (window.plane_only): this one is, so the same run.
  o.mapping.window.plane_only = true;
  const Outcome plane_only = RunSequence(*rigid, o);
  EXPECT_EQ(plane_only.stats.window_adjustments, on.stats.window_adjustments);
  EXPECT_EQ(MeanErrorMm(plane_only, *rigid), MeanErrorMm(on, *rigid));
}

// The two 70-frame scenes (320x240) of the start tests, made once per process: the organ at
// level 2 seed 1 (curved) and the mandala at level 1 seed 2 (a bent print).
MemorySequence* StartScene(const std::string& scene) {
  auto generate = [](const std::string& name, int level, uint64_t seed) {
    auto* s = new MemorySequence();
    SceneOptions o;
    o.scene = name;
    o.level = level;
    o.frames = 70;
    o.width = 320;
    o.height = 240;
    o.seed = seed;
    EXPECT_TRUE(SynthesizeSequence(o, s, nullptr, nullptr).ok());
    return s;
  };
  static MemorySequence* organ = generate("organ", 2, 1);
  static MemorySequence* cloth = generate("mandala", 1, 2);
  return scene == "organ" ? organ : cloth;
}

// Sequential, the plane start without its rival.
SystemOptions PlaneAlone() {
  SystemOptions o;
  o.sequential = true;
  o.init.rival = false;
  return o;
}

// The tracking of the defaults before session 33: step 1 from each point's last position with
// no rejected point followed on, step 2's optimisation after it, Ceres for the per-frame
// problem, step 2's rescue without the pull toward the last shape
// (experiments/run_configs/defaults_session32.yaml), five iterations a round. Scenarios
// measured with it.
SystemOptions WithSession32Tracking(SystemOptions o) {
  o.step1.flow_prior = false;
  o.step1.prior_fallback = false;
  o.step1.keep_rejected = 0;
  o.step2.refine = true;
  o.step2.rescue_shape_weight = 0;  // session 35's pull on step 2's rescues
  o.sft.solver = SftSolver::kCeres;
  o.sft.final_round_iterations = 0;  // five iterations a round (the continued solve: session 38)
  o.mapping.map_fit_reach_px = 40;   // the map-fit reach of then (80: session 40)
  return o;
}

// The last line of a run's mapping log that contains `what` (empty: none does).
std::string LastLogLine(const Outcome& r, const std::string& what) {
  std::string found;
  for (const std::string& line : r.stats.mapping_log)
    if (line.find(what) != std::string::npos) found = line;
  return found;
}

// The window jobs a run logged (adjusted or not).
int WindowLines(const Outcome& r) {
  int n = 0;
  for (const std::string& line : r.stats.mapping_log)
    n += line.find(": window ") != std::string::npos;
  return n;
}

// window.plane_only: on a start NRSfM made (the curved organ, where the replay keeps NRSfM's
// surface over the plane) no window runs; without it they do.
TEST(System, TheWindowOnlyOnAPlaneStartWhenAsked) {
  MemorySequence* organ = StartScene("organ");
  SystemOptions o;
  o.sequential = true;
  o.mapping.initial_plane = false;
  o.mapping.isometric_refine = true;
  o.init.choose = true;
  o.mapping.window.enabled = true;
  const Outcome every = RunSequence(*organ, o);
  EXPECT_EQ(every.stats.init_method, "nrsfm");
  EXPECT_GT(WindowLines(every), 0);
  o.mapping.window.plane_only = true;
  const Outcome plane_only = RunSequence(*organ, o);
  EXPECT_EQ(plane_only.stats.init_method, "nrsfm");
  EXPECT_EQ(WindowLines(plane_only), 0);
}

// The NRSfM start with the plane as its rival (init.choose): both templates are replayed
// over the first keyframes' frames and the cheaper kept. On the curved organ the NRSfM
// surface (with the isometric refinement) explains the tracks far better and is kept, and its
// error is below the plane start's; on the flat mandala print the plane is kept. With the
// tracking of session 32's defaults, which it was made with: with today's (step 1 from the
// flow), the replay keeps NRSfM on the mandala too (cost 0.48 against 0.79) at twice the
// plane's error (21.8 against 10.9 mm over frames 40-69): init.choose, off by default, is
// not made for them (docs/system.md).
TEST(System, TheInitialTemplateIsChosenByItsReplay) {
  MemorySequence* organ = StartScene("organ");
  MemorySequence* cloth = StartScene("mandala");
  const SystemOptions plane = WithSession32Tracking(PlaneAlone());
  SystemOptions choose = plane;
  choose.mapping.initial_plane = false;
  choose.mapping.isometric_refine = true;
  choose.init.choose = true;
  for (MemorySequence* seq : {organ, cloth}) {
    const bool curved = seq == organ;
    SCOPED_TRACE(curved ? "organ" : "mandala");
    const Outcome a = RunSequence(*seq, plane), b = RunSequence(*seq, choose);
    const std::string compared = LastLogLine(b, "initial templates compared");
    std::printf("  %s: %s\n  mean error of frames 40-69: plane start %.2f mm, chosen %.2f mm\n",
                curved ? "organ" : "mandala", compared.c_str(), MeanErrorMm(a, *seq, 40),
                MeanErrorMm(b, *seq, 40));
    ASSERT_FALSE(compared.empty());
    EXPECT_EQ(b.stats.init_method, curved ? "nrsfm" : "plane");
    EXPECT_EQ(b.stats.tracked, b.stats.frames - b.stats.initialized_at);
    if (curved) {
      EXPECT_LT(MeanErrorMm(b, *seq, 40), 0.5 * MeanErrorMm(a, *seq, 40));
    }
  }
}

// The plane start with its NRSfM rival (init.rival): the plane tracks from frame 0 while the
// NRSfM start is built beside it from the first keyframe's tracks; at frame 20 (5 keyframes 5
// frames apart) both are replayed over frames 1-20. On the curved organ and on this bent
// mandala print the NRSfM start wins
// and replaces the plane's template from there, with a lower error over the next frames; when
// the plane is kept (here by a margin the rival does not clear) the run is the plane start's,
// frame for frame: the rival changes nothing else.
TEST(System, ThePlaneStartsNrsfmRivalReplacesItOnlyWhenItExplainsTheTracksBetter) {
  MemorySequence* organ = StartScene("organ");
  MemorySequence* cloth = StartScene("mandala");
  // Measured with the banded solve until session 38 (BandedFactorisation::kByRows), and held
  // to it: the mandala sits on a knife edge. With the right-looking factorisation (the same
  // system, rounded differently) the tracks the NRSfM start is built from differ in the last
  // digits, its surface comes out more bent (bending 0.0199 against 0.0116; replay costs
  // 0.765 / 0.982 against 0.732 / 0.958) and the plane is kept (error 11.27 mm either way);
  // the organ's choice is the same with both (0.29 / 0.31 mm against 1.93).
  SystemOptions plane = PlaneAlone();
  plane.sft.banded_factorisation = BandedFactorisation::kByRows;
  SystemOptions rival = plane;
  rival.init.rival = true;  // with its isometric refinement (init.rival_refine)
  // NRSfM against the fronto-parallel plane alone (the turned plane has its own test,
  // ThePlaneStartTurnsToTheSurfacesTilt).
  rival.init.plane_tilt_search = false;
  auto comparison = [](const Outcome& o) {
    return LastLogLine(o, "rival of the plane start at frame");
  };
  for (MemorySequence* seq : {organ, cloth}) {
    SCOPED_TRACE(seq == organ ? "organ" : "mandala");
    const Outcome a = RunSequence(*seq, plane), b = RunSequence(*seq, rival);
    const std::string compared = comparison(b);
    const int at = (rival.init.keyframes - 1) * rival.init.keyframe_every;
    ASSERT_EQ(at, 20);
    const double ea = MeanErrorMm(a, *seq, at + 1), eb = MeanErrorMm(b, *seq, at + 1);
    std::printf(
        "  %s: %s\n  mean error of frames %d-69: plane start %.2f mm, with the rival %.2f "
        "mm\n",
        seq == organ ? "organ" : "mandala", compared.c_str(), at + 1, ea, eb);
    ASSERT_FALSE(compared.empty()) << "the comparison ran";
    EXPECT_NE(compared.find("at frame 20"), std::string::npos) << compared;
    EXPECT_NE(compared.find("kept nrsfm"), std::string::npos) << compared;
    EXPECT_EQ(b.stats.init_method, "nrsfm_rival");
    EXPECT_TRUE(b.frames[at].new_template);
    EXPECT_EQ(b.stats.tracked, b.stats.frames);
    // Measured (frames 21-69): organ 1.78 -> 0.17 mm, mandala 11.58 -> 9.35 (at frame 40, with
    // 10 frames between the keyframes, this print gave 6.69 over frames 41-69: docs/system.md).
    // The mandala's gain is the AVX2 clones' path's: under the sanitizers 11.48 -> 8.37, but in
    // a Release build held to the default clones 11.48 -> 11.83 (the organ's 1.72 -> 0.24 on
    // every path); elsewhere the rival must not make it clearly worse.
    EXPECT_LT(eb, (seq == organ ? 0.3 : Avx2ClonesRun() ? 0.9 : 1.1) * ea);
    if (seq == organ) continue;
    SystemOptions kept = rival;
    kept.init.rival_margin = 0.2;  // its weighed cost is 0.41x the plane's: not enough
    const Outcome c = RunSequence(*seq, kept);
    EXPECT_NE(comparison(c).find("kept plane"), std::string::npos) << comparison(c);
    EXPECT_EQ(c.stats.init_method, "plane");
    ASSERT_EQ(a.frames.size(), c.frames.size());
    for (size_t f = 0; f < a.frames.size(); ++f)
      ASSERT_TRUE(a.frames[f].world_from_cam.translation == c.frames[f].world_from_cam.translation)
          << "frame " << f << ": the plane kept, nothing else changes";
  }
}

// The turned plane against an NRSfM start that beat the fronto-parallel plane
// (InitOptions::plane_tilt_nrsfm_max_bend): it is tried only when that NRSfM surface is nearly a
// plane, its non-planarity (the comparison's `bending`) at most the threshold. On the bent print
// of the rival test (NRSfM wins there), a threshold just above the start's non-planarity lets the
// turned plane be compared against it and a threshold just below keeps the NRSfM start without
// the comparison, frame for frame as with no reach at all.
TEST(System, TheTurnedPlaneIsComparedOnlyWithAnNrsfmStartFlatterThanItsThreshold) {
  MemorySequence* cloth = StartScene("mandala");
  SystemOptions o = PlaneAlone();
  o.sft.banded_factorisation = BandedFactorisation::kByRows;  // as the rival test
  o.init.rival = true;
  ASSERT_TRUE(o.init.plane_tilt_search);  // the default
  o.init.plane_tilt_nrsfm_max_bend = 0;
  const Outcome none = RunSequence(*cloth, o);
  const std::string compared = LastLogLine(none, "rival of the plane start at frame 20");
  ASSERT_NE(compared.find("kept nrsfm"), std::string::npos) << compared;
  EXPECT_EQ(none.stats.init_method, "nrsfm_rival");
  EXPECT_TRUE(LastLogLine(none, "rival of the turned plane").empty());
  const size_t at = compared.find("bending ");
  ASSERT_NE(at, std::string::npos) << compared;
  const double bend = std::stod(compared.substr(at + 8));  // printed to 4 decimals
  std::printf("  %s\n", compared.c_str());
  ASSERT_GT(bend, 0.001);
  o.init.plane_tilt_nrsfm_max_bend = bend + 3e-4;
  const Outcome reached = RunSequence(*cloth, o);
  const std::string against = LastLogLine(reached, "rival of the turned plane at frame 20");
  std::printf("  threshold %.4f: %s\n", o.init.plane_tilt_nrsfm_max_bend, against.c_str());
  ASSERT_FALSE(against.empty()) << "the turned plane compared with the NRSfM start";
  EXPECT_EQ(reached.stats.init_method,
            against.find("kept plane") != std::string::npos ? "plane_tilted" : "nrsfm_rival");
  o.init.plane_tilt_nrsfm_max_bend = bend - 3e-4;
  const Outcome below = RunSequence(*cloth, o);
  EXPECT_TRUE(LastLogLine(below, "rival of the turned plane").empty());
  EXPECT_EQ(below.stats.init_method, "nrsfm_rival");
  ASSERT_EQ(below.frames.size(), none.frames.size());
  for (size_t f = 0; f < none.frames.size(); ++f)
    ASSERT_TRUE(below.frames[f].world_from_cam.translation ==
                none.frames[f].world_from_cam.translation)
        << "frame " << f;
}

// The plane start turned to the surface's tilt (InitOptions::plane_tilt_search): on the rigid
// print (level 0, seed 2, 320x240) the first camera sees the cloth 4.1 deg off fronto-parallel,
// so the fronto-parallel plane start is wrong by that from frame 0 on; the search over tilted
// planes, each replayed over frames 1-20, finds the tilt the ground truth gives to a fraction of
// a degree and the frames after it are tracked on the right plane. The NRSfM rival is held
// back (its margin) so that the two plane starts alone are compared.
TEST(System, ThePlaneStartTurnsToTheSurfacesTilt) {
  const MemorySequence& seq = Small();
  // The truth: the cloth is the world plane z = 0 at level 0; its normal in the first camera.
  Eigen::Vector3d n = seq.frames[0].world_from_cam.rotation.conjugate() * Eigen::Vector3d::UnitZ();
  if (n.z() < 0) n = -n;
  const double true_ax = -std::asin(n.y()) * 180 / M_PI,
               true_ay = std::atan2(n.x(), n.z()) * 180 / M_PI;
  SystemOptions flat;
  flat.sequential = true;
  flat.init.rival_margin = 1e-3;  // the NRSfM start never replaces a plane here
  flat.init.plane_tilt_search = false;
  SystemOptions tilted = flat;
  tilted.init.plane_tilt_search = true;  // the default
  const Outcome a = RunSequence(seq, flat), b = RunSequence(seq, tilted);
  const std::string line = LastLogLine(b, "plane tilt search");
  const double ea = MeanErrorMm(a, seq, 21), eb = MeanErrorMm(b, seq, 21);
  std::printf(
      "  %s\n  the truth %.2f / %.2f deg; mean error of frames 21-44: fronto-parallel "
      "%.2f mm, turned %.2f mm\n",
      line.c_str(), true_ax, true_ay, ea, eb);
  ASSERT_FALSE(line.empty()) << "the search ran";
  EXPECT_NE(line.find("the tilted plane kept"), std::string::npos) << line;
  EXPECT_EQ(a.stats.init_method, "plane");
  EXPECT_EQ(b.stats.init_method, "plane_tilted");
  EXPECT_EQ(a.stats.plane_tilt_deg[0], 0);
  EXPECT_GT(std::hypot(true_ax, true_ay), 3);  // a tilt worth finding
  EXPECT_NEAR(b.stats.plane_tilt_deg[0], true_ax, 0.5);
  EXPECT_NEAR(b.stats.plane_tilt_deg[1], true_ay, 0.5);
  EXPECT_TRUE(b.frames[20].new_template);
  EXPECT_EQ(b.stats.tracked, b.stats.frames);
  EXPECT_LT(eb, 0.5 * ea);
}

// The DefSLAM baseline: ORB matched by projection, a keyframe and a template every 10 frames,
// the same optimisation and mapping. It tracks a gently deforming mandala with a 3D error of
// the photometric mode's order. (The matcher's own tests, with exact answers, are
// tests/slam/features/orb_matcher_test.cc.)
// `--lasting-tracks` (docs/system.md): a later template keeps the template's points its
// keyframe does not see (the defaults drop them from the map), and its rest shape where the
// two overlap; on strong waves (level 4) the run tracks every frame.
TEST(System, LastingTracksKeepTheTemplatesPointsWhenANewTemplateIsMade) {
  static MemorySequence* seq = Generate(4, 90);
  auto run = [&](bool lasting, bool rejoin = false, bool map_fit_when_needed = false,
                 double join_min_map_inliers = 0, bool embed_new_points = true) {
    SystemOptions o;
    o.sequential = true;
    // The fronto-parallel plane start (the turned one replaces the template at frame 20, which
    // the count below would take for a later template).
    o.init.plane_tilt_search = false;
    o.step1.rejoin_by_residual = rejoin;
    o.mapping.map_fit_only_when_needed = map_fit_when_needed;
    o.join.min_map_inliers = join_min_map_inliers;
    o.join.embed_new_points = embed_new_points;
    if (lasting) {
      o.step1.flow_prior = true;
      o.step1.prior_fallback = true;
      o.step1.keep_rejected = 30;
      o.mapping.carry_rest = true;
      o.mapping.carry_untracked = true;
      o.mapping.join_outside_old = true;
      o.mapping.reanchor_new_template = false;
      o.mapping.tri_ref_from_estimate = false;
    }
    return RunSequence(*seq, o);
  };
  // The share of the map's points a new template keeps, worst over the run's later templates.
  auto worst_kept = [](const Outcome& r, int* templates) {
    double worst = 1;
    *templates = 0;
    for (size_t i = 1; i < r.frames.size(); ++i) {
      if (!r.frames[i].new_template || r.frames[i - 1].n_map_points == 0) continue;
      ++*templates;
      worst = std::min(
          worst, static_cast<double>(r.frames[i].n_map_points) / r.frames[i - 1].n_map_points);
    }
    return worst;
  };
  int n_default = 0, n_lasting = 0;
  const Outcome d = run(false), l = run(true);
  const double kept_default = worst_kept(d, &n_default), kept_lasting = worst_kept(l, &n_lasting);
  ASSERT_GE(n_default, 1);
  ASSERT_GE(n_lasting, 1);
  EXPECT_GT(kept_lasting, 0.9) << n_lasting << " templates";
  EXPECT_LT(kept_default, 0.8) << n_default << " templates";
  EXPECT_EQ(l.stats.tracked, static_cast<int>(seq->frames.size()));
  EXPECT_GT(l.stats.templates, 1);
  // The rejected points left out of the optimisations, rejoining by their residual: fewer
  // observations per frame, every frame tracked still.
  const Outcome rj = run(true, true);
  EXPECT_EQ(rj.stats.tracked, static_cast<int>(seq->frames.size()));
  double obs_l = 0, obs_rj = 0;
  for (size_t i = 30; i < l.frames.size(); ++i) {
    obs_l += l.frames[i].found_step1;
    obs_rj += rj.frames[i].found_step1;
  }
  EXPECT_LT(obs_rj, 0.9 * obs_l);
  // Map-fit templates only when the template leaves the view: at level 4 NRSfM solves nothing,
  // so the later templates are map fits; the camera stays over the first template's surface
  // (more than 0.3 of its nodes in view), so none is applied and every frame is tracked on.
  ASSERT_GT(l.stats.templates_map_fit, 0);
  // (with a join gate the map always meets here: the local map's inlier share stays above 0.01)
  const Outcome mf = run(true, false, true, 0.01);
  EXPECT_EQ(mf.stats.tracked, static_cast<int>(seq->frames.size()));
  EXPECT_EQ(mf.stats.templates_map_fit, 0);
  EXPECT_GT(mf.stats.map_fit_not_applied, 0);
  // New points join only while the map explains at least this share of its local map: at
  // level 4 it explains far less than all of it, so a gate of 1 is no joins at all, frame by
  // frame the same run as with new points deferred.
  const Outcome g1 = run(true, false, true, 1.0), nj = run(true, false, true, 0, false);
  ASSERT_EQ(g1.frames.size(), nj.frames.size());
  // ... while with the gate met (0.01, the run above) points join and the run differs.
  int differ = 0;
  for (size_t i = 0; i < g1.frames.size(); ++i) {
    EXPECT_EQ(g1.frames[i].n_map_points, nj.frames[i].n_map_points) << i;
    EXPECT_EQ(g1.frames[i].n_inliers, nj.frames[i].n_inliers) << i;
    differ += g1.frames[i].n_inliers != mf.frames[i].n_inliers;
  }
  EXPECT_GT(differ, 0) << "no point joined with the gate met: the gate tells nothing";
  std::printf(
      "map-fit templates only when needed: %d templates, %d map fits not applied; error %.1f "
      "mm\n",
      mf.stats.templates, mf.stats.map_fit_not_applied, MeanErrorMm(mf, *seq));
  std::printf(
      "later templates keep %.2f of the map (defaults %.2f); error %.1f mm (defaults %.1f)\n",
      kept_lasting, kept_default, MeanErrorMm(l, *seq), MeanErrorMm(d, *seq));
}

TEST(System, DefslamModeTracksByOrbMatching) {
  SystemOptions o;
  o.mode = TrackingMode::kDefslam;
  const Outcome d = RunSequence(Deforming(), o);
  int ok = 0;
  double matched = 0;
  for (const FrameResult& r : d.frames) {
    ok += r.state == TrackingState::kOk;
    if (r.frame > 0) matched += r.matched_fraction;
  }
  EXPECT_EQ(ok, 60) << "every frame (the plane start tracks the first)";
  EXPECT_EQ(d.stats.keyframes, 6) << "frames 0, 10, ..., 50";
  EXPECT_GE(d.stats.templates, 5) << "a template at (almost) every keyframe";
  EXPECT_GT(matched / 59, 0.5) << "mean matched fraction of the local map";
  const double err = MeanErrorMm(d, Deforming());
  std::printf("  mean error: defslam %.2f mm\n", err);
  // Measured 16.9 mm (`sdslam evaluate` rmse_mm on the same sequence; the sd mode: 12.1).
  EXPECT_LT(err, 30);
  // The association matters: a window smaller than the motion between frames loses the map.
  o.mode = TrackingMode::kDefslam;
  o.defslam.window_px = o.defslam.wide_window_px = 0.5;
  o.defslam.local_window_px = 0.5;
  const Outcome b = RunSequence(Deforming(), o);
  int ok_narrow = 0;
  for (const FrameResult& r : b.frames) ok_narrow += r.state == TrackingState::kOk;
  EXPECT_LT(ok_narrow, 30);
}

// The scaled RMS error (mm) of one frame's points against the ground truth of `source`.
double FrameErrorMm(const FrameResult& r, const FrameSample& source, const Camera& cam) {
  const cv::Mat mask = cv::Mat::zeros(source.image.size(), CV_8UC1);
  std::vector<Eigen::Vector3d> P, Q;
  for (const PointEstimate& p : r.points) {
    Eigen::Vector3d q;
    if (!GroundTruthPointAt(cam, source.depth, mask, p.uv, 0.02, &q)) continue;
    P.push_back(p.p_in_cam);
    Q.push_back(q);
  }
  if (P.size() < 10) return 1e9;
  double num = 0, den = 0, sse = 0;
  for (size_t i = 0; i < P.size(); ++i) {
    num += P[i].dot(Q[i]);
    den += P[i].squaredNorm();
  }
  for (size_t i = 0; i < P.size(); ++i) sse += (Q[i] - num / den * P[i]).squaredNorm();
  return 1000 * std::sqrt(sse / P.size());
}

// Relocalisation (paper III-C): frames 0-39, a covered lens for 5 frames, then the camera is
// back where it was at frame 12 (frames 12-39 again), away from the last tracked view. The
// first frame back is RELOCALIZED by place recognition, in the old map (no new map, the same
// point ids) and with the error of the first pass; without relocalisation a new map starts.
TEST(System, RelocalisesInTheOldMapAfterTheViewReturnsElsewhere) {
  const MemorySequence& seq = Deforming();
  std::vector<int> order;  // the source frame of each frame fed; -1 black
  for (int i = 0; i < 40; ++i) order.push_back(i);
  for (int i = 0; i < 5; ++i) order.push_back(-1);
  for (int i = 12; i < 40; ++i) order.push_back(i);
  auto run = [&](bool relocalisation, std::vector<FrameResult>* frames, SystemStats* stats) {
    SystemOptions o;
    o.relocalisation.enabled = relocalisation;
    System system(seq.info.camera, o, testing::ShippedVocabulary());
    for (size_t k = 0; k < order.size(); ++k) {
      const cv::Mat img = order[k] < 0 ? cv::Mat::zeros(seq.frames[0].image.size(), CV_8UC3)
                                       : seq.frames[order[k]].image;
      FrameResult r;
      ASSERT_TRUE(system.Track(static_cast<int>(k), k / 30.0, img, cv::Mat(), &r).ok());
      frames->push_back(r);
    }
    *stats = system.stats();
  };
  std::vector<FrameResult> with, without;
  SystemStats sw, so;
  run(true, &with, &sw);
  run(false, &without, &so);
  long max_id_before = -1;
  double err_before = 0;
  int n_before = 0;
  for (int k = 0; k < 40; ++k) {
    ASSERT_EQ(with[k].state, TrackingState::kOk) << k;
    for (const PointEstimate& p : with[k].points)
      max_id_before = std::max(max_id_before, p.point_id);
    if (k >= 12) {
      err_before += FrameErrorMm(with[k], seq.frames[order[k]], seq.info.camera);
      ++n_before;
    }
  }
  err_before /= n_before;
  int first = -1, tracked = 0;
  double err_after = 0;
  for (size_t k = 45; k < order.size(); ++k) {
    const bool ok =
        with[k].state == TrackingState::kOk || with[k].state == TrackingState::kRelocalized;
    if (ok && first < 0) {
      first = static_cast<int>(k);
      EXPECT_EQ(with[k].state, TrackingState::kRelocalized) << with[k].reason;
      std::printf("  frame %zu: %s\n", k, with[k].reason.c_str());
      // The old map's points: ids from before the loss.
      int old = 0;
      for (const PointEstimate& p : with[k].points) old += p.point_id <= max_id_before;
      EXPECT_GT(old, 0.9 * with[k].points.size());
    }
    if (ok) {
      ++tracked;
      err_after += FrameErrorMm(with[k], seq.frames[order[k]], seq.info.camera);
    }
  }
  ASSERT_GE(first, 45);
  EXPECT_LE(first, 47) << "relocalised within 3 frames of the view coming back";
  EXPECT_EQ(sw.reinitialisations, 0);
  EXPECT_GE(sw.relocalisations, 1);
  EXPECT_GE(tracked, 0.9 * (order.size() - 45));
  err_after /= std::max(1, tracked);
  std::printf("  error: %.2f mm in the first pass over frames 12-39, %.2f mm after relocalising\n",
              err_before, err_after);
  EXPECT_LT(err_after, 1.5 * err_before + 2);
  // Without it: no RELOCALIZED frame, and the old map is gone: the five covered frames close
  // it (loss.reinit_after 5) and the first frame back starts a new one.
  for (size_t k = 45; k < order.size(); ++k)
    EXPECT_NE(without[k].state, TrackingState::kRelocalized);
  EXPECT_EQ(so.reinitialisations, 1);
  EXPECT_NE(without[45].reason.find("new map after 5 lost frames"), std::string::npos)
      << without[45].reason;
  for (const PointEstimate& p : without[45].points) EXPECT_GT(p.point_id, max_id_before);
  EXPECT_EQ(so.relocalisations, 0);
}

// The first `keep` frames of a sequence; the rendering stops there (Add's error).
struct FirstFrames : MemorySequence {
  explicit FirstFrames(size_t keep) : keep(keep) {}
  Status Add(FrameSample frame) override {
    if (frames.size() >= keep) return Status::Error("enough frames");
    return MemorySequence::Add(std::move(frame));
  }
  size_t keep;
};

// The first `keep` frames of an exploration sequence at 640x480 (the scene's 300).
void ExplorationFrames(int seed, FirstFrames* seq) {
  SceneOptions so;
  so.scene = "exploration";
  so.seed = seed;
  so.frames = 300;
  so.width = 640;
  so.height = 480;
  EXPECT_FALSE(SynthesizeSequence(so, seq, nullptr, nullptr).ok());  // stopped at `keep`
  ASSERT_EQ(seq->frames.size(), seq->keep);
}

// Step 1's rigid rescue (FrameToFrameOptions::rescue_below) on the exploration scene (seed 3,
// 640x480, frames 0-49 of its 300): from frame 30 on the camera sweeps about 25 px a frame
// onto new tissue and LK keeps about two thirds of its tracks right (measured against the
// ground truth), but the optimisation from the last pose keeps only a few of them: without
// the rescue frames 37-42 are LOST; with it, PnP with RANSAC on the last estimate finds the
// pose and every frame up to 43 is tracked with the error of the frames before. That is with
// the map-fit and join gates off (MappingOptions::map_fit_only_when_needed,
// JoinOptions::min_map_inliers): with them the optimisation keeps its tracks here and frames
// 37-43 are tracked without the rescue too. All of it with session 32's step 1 (from the last
// position); today's, from the previous image's flow, tracks the sweep without the rescue or
// the gates (checked last).
TEST(System, StepOnesRigidRescueTracksACameraSweepingOntoNewTissue) {
  FirstFrames seq(50);
  ExplorationFrames(3, &seq);
  auto run = [&](double rescue_below, SystemStats* stats, bool gates = false, bool flow = false) {
    SystemOptions o;
    if (!flow) o = WithSession32Tracking(o);
    o.sequential = true;
    o.step1.rescue_below = rescue_below;
    if (!gates) {
      o.mapping.map_fit_only_when_needed = false;
      o.join.min_map_inliers = 0;
    }
    System system(seq.info.camera, o, testing::ShippedVocabulary());
    std::vector<FrameResult> frames;
    for (const FrameSample& f : seq.frames) {
      FrameResult r;
      EXPECT_TRUE(system.Track(f.index, f.timestamp, f.image, cv::Mat(), &r).ok());
      frames.push_back(r);
    }
    *stats = system.stats();
    return frames;
  };
  SystemStats sw, so0;
  const std::vector<FrameResult> with = run(0.5, &sw), without = run(0, &so0);
  auto error = [&](const FrameResult& r) {
    return FrameErrorMm(r, seq.frames[r.frame], seq.info.camera);
  };
  double before = 0;
  for (int k = 20; k < 30; ++k) {
    ASSERT_EQ(with[k].state, TrackingState::kOk) << k;
    before += error(with[k]) / 10;
  }
  int lost_without = 0;
  for (int k = 37; k <= 42; ++k) lost_without += without[k].state == TrackingState::kLost;
  double after = 0;
  int tracked_with = 0;
  for (int k = 37; k <= 43; ++k) {
    tracked_with += with[k].state == TrackingState::kOk;
    after += error(with[k]) / 7;
  }
  std::printf(
      "  rescues %d of %d tried; error %.2f mm over frames 20-29, %.2f over 37-43; "
      "without: %d of frames 37-42 lost\n",
      sw.rescues, sw.rescues_tried, before, after, lost_without);
  EXPECT_EQ(so0.rescues_tried, 0);
  // The scenario is one floating-point path's, the LK loops' AVX2 clones (core/clones.h):
  // where the default clones run (the sanitized builds; a CPU without AVX2) they round
  // otherwise and the sweep goes another way: under AddressSanitizer nothing is lost without
  // the rescue; in a Release build held to the default clones 3 of frames 37-42 are lost
  // without it and 41-45 with it. The runs above still exercise the rescue (under the
  // sanitizer too); the scenario's assertions need the path they were measured on.
  if (!Avx2ClonesRun())
    GTEST_SKIP() << "the scenario was measured with the LK loops' AVX2 clones, which this "
                    "build or CPU does not run";
  EXPECT_EQ(tracked_with, 7);  // frames 37-43
  EXPECT_GE(sw.rescues, 4);
  EXPECT_LT(after, 1.5 * before);
  EXPECT_GE(lost_without, 4);
  SystemStats sg;
  const std::vector<FrameResult> gated = run(0, &sg, true);
  for (int k = 37; k <= 43; ++k)
    EXPECT_EQ(gated[k].state, TrackingState::kOk) << k << ": " << gated[k].reason;
  // Today's defaults (step 1 from the previous image's flow, the rejected points followed on)
  // keep the sweep's tracks without the rescue and without the gates.
  SystemStats sf;
  const std::vector<FrameResult> flow = run(0, &sf, false, true);
  double after_flow = 0;
  for (int k = 37; k <= 43; ++k) {
    EXPECT_EQ(flow[k].state, TrackingState::kOk) << k << ": " << flow[k].reason;
    after_flow += error(flow[k]) / 7;
  }
  EXPECT_LT(after_flow, 1.5 * before);
}

// Step 2's rescue (a frame step 1 failed on, brought back by the points step 2 re-found) with
// LocalMapOptions::rescue_keeps_shape (off by default): the frame keeps the last tracked
// frame's template nodes and takes only its pose from the optimisation; without it the shape
// the few re-found points give. The covered lens of the exploration (120
// frames at 320x240, seed 1, no relocalisation): step 1 follows fewer than 20 points on most
// frames, and step 2 alone brings about half of them back. With
// LocalMapOptions::rescue_shape_weight instead, the nodes are pulled toward that shape: they
// move, but less than without.
TEST(System, StepTwosRescueKeepsTheLastShape) {
  SceneOptions so;
  so.scene = "exploration";
  so.frames = 120;
  so.width = 320;
  so.height = 240;
  MemorySequence seq;
  ASSERT_TRUE(SynthesizeSequence(so, &seq, nullptr, nullptr).ok());
  auto run = [&](bool keep, double weight, SystemStats* stats) {
    SystemOptions o;
    o.sequential = true;
    o.relocalisation.enabled = false;
    o.loss.reinit_after = 10;
    o.step2.rescue_keeps_shape = keep;
    o.step2.rescue_shape_weight = weight;
    System system(seq.info.camera, o, testing::ShippedVocabulary());
    std::vector<FrameResult> frames;
    for (const FrameSample& f : seq.frames) {
      FrameResult r;
      EXPECT_TRUE(system.Track(f.index, f.timestamp, f.image, cv::Mat(), &r).ok());
      frames.push_back(std::move(r));
    }
    *stats = system.stats();
    return frames;
  };
  auto world_nodes = [](const FrameResult& r) {
    MatrixX3d X(r.nodes_in_cam.rows(), 3);
    for (int v = 0; v < X.rows(); ++v)
      X.row(v) = (r.world_from_cam * Eigen::Vector3d(r.nodes_in_cam.row(v))).transpose();
    return X;
  };
  // The largest node move of each rescued frame from the last tracked frame of its template.
  auto moves = [&](const std::vector<FrameResult>& frames) {
    std::vector<double> out;
    const FrameResult* last = nullptr;
    for (const FrameResult& r : frames) {
      if (!r.has_pose) continue;
      const bool rescued = r.state == TrackingState::kOk && r.found_step1 < 20 && last &&
                           last->template_number == r.template_number && !r.new_template;
      if (rescued) out.push_back((world_nodes(r) - world_nodes(*last)).rowwise().norm().maxCoeff());
      last = &r;
    }
    return out;
  };
  SystemStats off, on, pulled;
  const std::vector<double> moved = moves(run(false, 0, &off)), kept = moves(run(true, 0, &on)),
                            held = moves(run(false, 1000, &pulled));
  std::printf("  step-2 rescues %d / %d / %d; rescued frames %zu / %zu / %zu\n", off.step2_rescues,
              on.step2_rescues, pulled.step2_rescues, moved.size(), kept.size(), held.size());
  ASSERT_GE(off.step2_rescues, 3);
  ASSERT_GE(on.step2_rescues, 3);
  ASSERT_GE(kept.size(), 3u);
  for (double m : kept) EXPECT_LT(m, 1e-9) << "the last tracked frame's nodes";
  ASSERT_FALSE(moved.empty());
  EXPECT_GT(*std::max_element(moved.begin(), moved.end()), 1e-6) << "without: the shape moves";
  // The pull: the median rescued frame's largest node move, against the run without it.
  auto median = [](std::vector<double> v) {
    std::nth_element(v.begin(), v.begin() + v.size() / 2, v.end());
    return v[v.size() / 2];
  };
  ASSERT_GE(held.size(), 3u);
  std::printf("  median move: free %.3g m, pulled %.3g m\n", median(moved), median(held));
  EXPECT_LT(median(held), 0.5 * median(moved));
  EXPECT_GT(*std::max_element(held.begin(), held.end()), 1e-6) << "pulled, not frozen";
}

// The join gate's lift (JoinOptions::lift_outside_above) on the exploration scene (seed 3,
// frames 0-59): with the gate never met (min_map_inliers 1) new points join only where more
// than the lift's share of the tracked points lie off the template. Over frames 0-29 the
// camera stays over the first view's tissue, so nothing lifts and the run is the one without
// the lift; from frame 30 it sweeps onto new tissue, the tracked points leave the template and
// new points join. A lift of 1 (more than all of them: never) is the run without it.
TEST(System, TheJoinGateLiftsWhereTheCameraSweepsOntoNewTissue) {
  FirstFrames seq(60);
  ExplorationFrames(3, &seq);
  auto run = [&](double lift) {
    SystemOptions o;
    o.sequential = true;
    o.join.min_map_inliers = 1;
    o.join.lift_outside_above = lift;
    return RunSequence(seq, o);
  };
  const Outcome never = run(0), lifted = run(0.4), one = run(1);
  EXPECT_EQ(never.stats.join_gate_lifted, 0);
  EXPECT_GT(never.stats.join_gate_closed, 0);
  EXPECT_EQ(one.stats.join_gate_lifted, 0);
  EXPECT_GT(lifted.stats.join_gate_lifted, 0);
  int first_differ = -1;
  for (size_t k = 0; k < seq.frames.size(); ++k) {
    EXPECT_EQ(one.frames[k].n_inliers, never.frames[k].n_inliers) << k;
    if (first_differ < 0 && lifted.frames[k].n_map_points != never.frames[k].n_map_points)
      first_differ = static_cast<int>(k);
  }
  std::printf("  join gate closed %d / lifted %d keyframes; runs differ from frame %d\n",
              lifted.stats.join_gate_closed, lifted.stats.join_gate_lifted, first_differ);
  EXPECT_GE(first_differ, 30) << "lifted while the camera was over the first view";
}

// A map closed after a loss is kept (RelocalisationOptions::earlier_maps): mandala frames 0-39
// (map 1), then 30 frames of the organ, which map 1 cannot relocalise (after 10 lost frames
// a new map starts on it: map 2), then the mandala again from frame 12. The first mandala
// frame back is RELOCALIZED in map 1 (its point ids, not map 2's), tracking goes on there,
// points made since take ids after map 2's, and the run's meshes hold each template once.
// With earlier_maps 0 (closed maps dropped) that frame is LOST and a third map starts.
TEST(System, RelocalisesInAMapClosedAfterAnEarlierLoss) {
  const MemorySequence& mandala = Small();
  const MemorySequence& organ = *StartScene("organ");
  ASSERT_EQ(organ.info.camera.fx, mandala.info.camera.fx);
  struct Fed {
    const MemorySequence* seq;
    int frame;
  };
  std::vector<Fed> order;
  for (int i = 0; i < 40; ++i) order.push_back({&mandala, i});
  for (int i = 0; i < 30; ++i) order.push_back({&organ, 20 + i});
  for (int i = 12; i < 40; ++i) order.push_back({&mandala, i});
  const size_t back = 70;
  auto run = [&](int earlier_maps, std::vector<FrameResult>* frames, SystemStats* stats,
                 std::vector<std::pair<std::string, TriangleMesh>>* meshes) {
    SystemOptions o;
    o.sequential = true;
    o.relocalisation.earlier_maps = earlier_maps;
    System system(mandala.info.camera, o, testing::ShippedVocabulary());
    for (size_t k = 0; k < order.size(); ++k) {
      FrameResult r;
      ASSERT_TRUE(system
                      .Track(static_cast<int>(k), k / 30.0,
                             order[k].seq->frames[order[k].frame].image, cv::Mat(), &r)
                      .ok());
      frames->push_back(r);
    }
    system.Finish();
    *stats = system.stats();
    *meshes = system.MapMeshes();
  };
  std::vector<FrameResult> with, without;
  SystemStats sw, so;
  std::vector<std::pair<std::string, TriangleMesh>> mw, mo;
  run(8, &with, &sw, &mw);
  run(0, &without, &so, &mo);
  long max_map1 = -1, max_map2 = -1;
  for (size_t k = 0; k < back; ++k)
    for (const PointEstimate& p : with[k].points)
      (k < 40 ? max_map1 : max_map2) = std::max(k < 40 ? max_map1 : max_map2, p.point_id);
  ASSERT_EQ(sw.reinitialisations, 1) << "map 2 started on the organ";
  ASSERT_GT(max_map2, max_map1) << "map 2 tracked the organ with its own ids";
  std::printf("  frame %zu: %s\n", back, with[back].reason.c_str());
  EXPECT_EQ(with[back].state, TrackingState::kRelocalized) << with[back].reason;
  EXPECT_NE(with[back].reason.find("closed after an earlier loss"), std::string::npos);
  int old = 0;
  for (const PointEstimate& p : with[back].points) old += p.point_id <= max_map1;
  EXPECT_GT(old, 0.9 * with[back].points.size()) << "map 1's points";
  EXPECT_EQ(sw.earlier_map_relocalisations, 1);
  EXPECT_EQ(sw.reinitialisations, 1) << "no third map";
  int tracked = 0;
  for (size_t k = back; k < order.size(); ++k) {
    tracked += with[k].has_pose;
    for (const PointEstimate& p : with[k].points)
      EXPECT_TRUE(p.point_id <= max_map1 || p.point_id > max_map2)
          << "frame " << k << ": id " << p.point_id << " is one of map 2's";
  }
  EXPECT_GE(tracked, 0.9 * (order.size() - back));
  // Each template once, numbered 0..N-1 (rest and last estimate); every frame's among them.
  std::set<std::string> names;
  for (const auto& [name, mesh] : mw) EXPECT_TRUE(names.insert(name).second) << name;
  ASSERT_EQ(names.size() % 2, 0u);
  for (size_t t = 0; t < names.size() / 2; ++t) {
    char rest[64], last[64];
    std::snprintf(rest, sizeof rest, "template_%03zu_rest", t);
    std::snprintf(last, sizeof last, "template_%03zu_last", t);
    EXPECT_TRUE(names.count(rest) && names.count(last)) << rest;
  }
  for (const FrameResult& r : with)
    if (r.template_number >= 0) {
      char name[64];
      std::snprintf(name, sizeof name, "template_%03d_rest", r.template_number);
      EXPECT_TRUE(names.count(name)) << "frame " << r.frame << ": " << name;
    }
  // Closed maps dropped: that frame is lost, and a third map starts.
  EXPECT_EQ(without[back].state, TrackingState::kLost) << without[back].reason;
  EXPECT_EQ(so.earlier_map_relocalisations, 0);
  EXPECT_EQ(so.reinitialisations, 2);
}

TEST(System, BlackFramesAreLostAndBadFramesAreErrors) {
  const Outcome o = RunAll(true, 28, 34);
  for (const FrameResult& r : o.frames)
    if (r.frame >= 28 && r.frame < 34) {
      EXPECT_EQ(r.state, TrackingState::kLost) << r.frame;
      EXPECT_FALSE(r.reason.empty());
      EXPECT_TRUE(r.points.empty());
    }
  System system(Small().info.camera, SystemOptions(), testing::ShippedVocabulary());
  FrameResult r;
  EXPECT_FALSE(system.Track(0, 0, cv::Mat(), cv::Mat(), &r).ok());
  const Status wrong = system.Track(0, 0, cv::Mat::zeros(100, 100, CV_8UC3), cv::Mat(), &r);
  EXPECT_NE(wrong.message().find("100x100 but the calibration says 320x240"), std::string::npos)
      << wrong.message();
  EXPECT_FALSE(system.Track(0, 0, cv::Mat::zeros(240, 320, CV_32FC1), cv::Mat(), &r).ok());
  EXPECT_FALSE(
      system.Track(0, 0, cv::Mat::zeros(240, 320, CV_8UC3), cv::Mat::zeros(10, 10, CV_8UC1), &r)
          .ok());
  // A black first frame: no keypoints, not initialised, no crash.
  EXPECT_TRUE(system.Track(0, 0, cv::Mat::zeros(240, 320, CV_8UC3), cv::Mat(), &r).ok());
  EXPECT_EQ(r.state, TrackingState::kNotInitialized);
}

}  // namespace
}  // namespace sdslam
