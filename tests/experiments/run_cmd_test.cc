// `sdslam run` end to end: a short small mandala sequence, run then evaluate, with thresholds
// a broken pipeline fails; determinism of the sequential mode; the parallel mode close to it;
// image-folder and video inputs; bad input.
#include <gtest/gtest.h>

#include <nlohmann/json.hpp>

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <limits>
#include <map>
#include <set>
#include <sstream>

#include <opencv2/imgcodecs.hpp>
#include <opencv2/videoio.hpp>

#include "io/ply_io.h"
#include "io/run_detail_io.h"
#include "io/run_io.h"
#include "tests/experiments/run_sdslam.h"
#include "tests/sequence_cache.h"
#include "tests/test_util.h"

namespace sdslam {
namespace {

namespace fs = std::filesystem;
using testing::JsonNumber;
using testing::ReadAll;
using testing::Result;
using testing::RunSdslam;
using testing::TempDir;

// frames.csv without its timing column (ms_total, the last one).
std::string FramesWithoutTiming(const std::string& path) {
  std::istringstream in(ReadAll(path));
  std::string line, out;
  while (std::getline(in, line)) out += line.substr(0, line.rfind(',')) + "\n";
  return out;
}

class RunCommandTest : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    dir_ = new TempDir();
    // The suite's sequence, generated once for all its test processes (tests/sequence_cache.h).
    seq_ = testing::CachedSequence("run_cmd_mandala1", SDSLAM_BIN, [](const std::string& out) {
      const Result r = RunSdslam(
          "simulate --scene mandala --level 1 --frames 70 --width 320 --height 240 --quiet "
          "--out " +
          out);
      EXPECT_EQ(r.code, 0) << r.output;
      return r.code == 0;
    });
    ASSERT_FALSE(seq_.empty());
  }
  static void TearDownTestSuite() { delete dir_; }
  static std::string seq() { return seq_; }
  static std::string path(const std::string& name) { return *dir_ / name; }
  static inline TempDir* dir_ = nullptr;
  static inline std::string seq_;
};

// run.yaml holds every option: given back as --config it reproduces the run, byte for byte
// (but for the timing columns), and an option changed on the command line changes it.
TEST_F(RunCommandTest, RunYamlAsConfigReproducesTheRun) {
  Result r = RunSdslam("run --sequence " + seq() +
                       " --frames 40 --sequential --quiet --w-bend 25 "
                       "--keyframes fixed --set system.sft.huber_px=2.5 --out " +
                       path("cfg_a"));
  ASSERT_EQ(r.code, 0) << r.output;
  r = RunSdslam("run --config " + path("cfg_a/run.yaml") + " --quiet --out " + path("cfg_b"));
  ASSERT_EQ(r.code, 0) << r.output;
  for (const char* f :
       {"trajectory.txt", "points.csv", "map/template_000_rest.ply", "map/template_000_last.ply"})
    EXPECT_EQ(ReadAll(path("cfg_a/") + f), ReadAll(path("cfg_b/") + f)) << f;
  EXPECT_EQ(FramesWithoutTiming(path("cfg_a/frames.csv")),
            FramesWithoutTiming(path("cfg_b/frames.csv")));
  const std::string yaml = ReadAll(path("cfg_b/run.yaml"));
  EXPECT_NE(yaml.find("huber_px: 2.5"), std::string::npos) << yaml;
  EXPECT_NE(yaml.find("keyframe_policy: fixed"), std::string::npos) << yaml;
  // The config's options, one overridden: a different run.
  r = RunSdslam("run --config " + path("cfg_a/run.yaml") + " --w-bend 20 --quiet --out " +
                path("cfg_c"));
  ASSERT_EQ(r.code, 0) << r.output;
  EXPECT_NE(ReadAll(path("cfg_a/points.csv")), ReadAll(path("cfg_c/points.csv")));
  // A config with an unknown or malformed option names the file and the key.
  testing::WriteAll(path("bad.yaml"), "system:\n  sft:\n    huber: 3\n");
  r = RunSdslam("run --config " + path("bad.yaml") + " --sequence " + seq() + " --out " +
                path("x"));
  EXPECT_EQ(r.code, 2);
  EXPECT_NE(r.output.find("bad.yaml: unknown option 'system.sft.huber'"), std::string::npos)
      << r.output;
  testing::WriteAll(path("bad2.yaml"), "config:\n  system:\n    max_points: many\n");
  r = RunSdslam("run --config " + path("bad2.yaml") + " --sequence " + seq() + " --out " +
                path("x"));
  EXPECT_EQ(r.code, 2);
  EXPECT_NE(r.output.find("system.max_points: expected an integer, not 'many'"), std::string::npos)
      << r.output;
  EXPECT_FALSE(fs::exists(path("x")));
}

// The DefSLAM baseline holds the continued last solve at 0 (five iterations a round, ForMode)
// whatever it is set to; its run.yaml says so (it said 15, mode sd's default, until session
// 40), given back as --config it reproduces the run, and setting the option changes nothing.
TEST_F(RunCommandTest, TheBaselinesRunYamlRecordsTheSolveItRan) {
  const std::string common = " --sequence " + seq() + " --frames 30 --sequential --quiet";
  Result r = RunSdslam("run --mode defslam" + common + " --out " + path("dfs_a"));
  ASSERT_EQ(r.code, 0) << r.output;
  const std::string yaml = ReadAll(path("dfs_a/run.yaml"));
  EXPECT_NE(yaml.find("final_round_iterations: 0"), std::string::npos) << yaml;
  EXPECT_EQ(yaml.find("final_round_iterations: 15"), std::string::npos) << yaml;
  r = RunSdslam("run --config " + path("dfs_a/run.yaml") + " --quiet --out " + path("dfs_b"));
  ASSERT_EQ(r.code, 0) << r.output;
  r = RunSdslam("run --mode defslam" + common + " --set system.sft.final_round_iterations=15" +
                " --out " + path("dfs_c"));
  ASSERT_EQ(r.code, 0) << r.output;
  for (const char* f : {"trajectory.txt", "points.csv"}) {
    EXPECT_EQ(ReadAll(path("dfs_a/") + f), ReadAll(path("dfs_b/") + f)) << f;
    EXPECT_EQ(ReadAll(path("dfs_a/") + f), ReadAll(path("dfs_c/") + f)) << f;
  }
  // Mode sd keeps its default.
  r = RunSdslam("run" + common + " --out " + path("sd_a"));
  ASSERT_EQ(r.code, 0) << r.output;
  EXPECT_NE(ReadAll(path("sd_a/run.yaml")).find("final_round_iterations: 15"), std::string::npos);
}

// experiments/run_configs/defaults_session32.yaml (the defaults the older tables of
// docs/results.md were measured with) reads and sets what it says, and a run with it is not
// today's: every option it names differs from today's default.
TEST_F(RunCommandTest, TheShippedPreviousDefaultsConfigSetsThem) {
  const std::string cfg =
      std::string(SDSLAM_SOURCE_DIR) + "/experiments/run_configs/defaults_session32.yaml";
  Result now = RunSdslam("run --help-options");
  Result then = RunSdslam("run --config " + cfg + " --help-options");
  ASSERT_EQ(now.code, 0) << now.output;
  ASSERT_EQ(then.code, 0) << then.output;
  auto value = [](const std::string& out, const std::string& key) {
    const size_t at = out.find("  " + key + " = ");
    if (at == std::string::npos) return std::string("(missing)");
    const size_t from = at + key.size() + 5;
    return out.substr(from, out.find(' ', from) - from);
  };
  const std::vector<std::pair<std::string, std::string>> previous = {
      {"system.step1.flow_prior", "false"},       {"system.step1.prior_fallback", "false"},
      {"system.step1.keep_rejected", "0"},        {"system.step2.refine", "true"},
      {"system.step2.rescue_shape_weight", "0"},  {"system.sft.solver", "ceres"},
      {"system.init.plane_tilt_search", "false"}, {"system.sft.final_round_iterations", "0"},
      {"system.mapping.map_fit_reach_px", "40"}};
  for (const auto& [key, v] : previous) {
    EXPECT_EQ(value(then.output, key), v) << key;
    EXPECT_NE(value(now.output, key), v) << key << ": today's default";
  }
  Result a = RunSdslam("run --sequence " + seq() + " --frames 40 --sequential --quiet --out " +
                       path("prev_a"));
  Result b = RunSdslam("run --config " + cfg + " --sequence " + seq() +
                       " --frames 40 --sequential --quiet --out " + path("prev_b"));
  ASSERT_EQ(a.code, 0) << a.output;
  ASSERT_EQ(b.code, 0) << b.output;
  EXPECT_NE(ReadAll(path("prev_a/points.csv")), ReadAll(path("prev_b/points.csv")));
  EXPECT_NE(ReadAll(path("prev_b/run.yaml")).find("solver: ceres"), std::string::npos);
}

// What the report reads beyond FORMATS.md agrees with the files it extends: a node set per
// tracked frame of its template's size, and every inlier of points.csv among the associations.
TEST_F(RunCommandTest, NodesAndAssociationsAgreeWithTheRun) {
  const Result r = RunSdslam("run --sequence " + seq() +
                             " --frames 40 --sequential --quiet --out " + path("detail"));
  ASSERT_EQ(r.code, 0) << r.output;
  RunData run;
  ASSERT_TRUE(ReadRun(path("detail"), &run).ok());
  std::vector<RunFrameNodes> nodes;
  ASSERT_TRUE(ReadNodes(path("detail/map/nodes.bin"), path("detail/map/nodes.csv"), &nodes).ok());
  std::vector<RunAssociationRow> assoc;
  ASSERT_TRUE(ReadAssociationsCsv(path("detail/associations.csv"), &assoc).ok());
  int tracked = 0;
  for (const RunFrameRow& f : run.frames) tracked += f.state == TrackingState::kOk;
  EXPECT_EQ(static_cast<int>(nodes.size()), tracked);
  ASSERT_FALSE(nodes.empty());
  TriangleMesh tmpl;
  char name[64];
  std::snprintf(name, sizeof name, "detail/map/template_%03d_rest.ply", nodes[0].template_number);
  ASSERT_TRUE(ReadPly(path(name), &tmpl).ok());
  EXPECT_EQ(nodes[0].nodes.rows(), tmpl.num_vertices());
  // The nodes are in the camera frame: in front of it.
  for (const RunFrameNodes& f : nodes) EXPECT_GT(f.nodes.col(2).minCoeff(), 0) << f.frame;
  std::map<int, int> inliers_of;
  std::set<std::pair<int, long>> inlier_ids;
  int step2 = 0;
  for (const RunAssociationRow& a : assoc) {
    if (a.inlier) {
      ++inliers_of[a.frame];
      inlier_ids.insert({a.frame, a.point_id});
    }
    step2 += a.step == 2;
  }
  for (const RunFrameRow& f : run.frames) {
    if (f.state == TrackingState::kOk) {
      EXPECT_EQ(inliers_of[f.frame], f.n_inliers) << f.frame;
    }
  }
  for (const RunPointRow& p : run.points)
    EXPECT_TRUE(inlier_ids.count({p.frame, p.point_id})) << p.frame << " " << p.point_id;
  EXPECT_GT(step2, 0);  // step 2 re-finds points on this sequence
}

TEST_F(RunCommandTest, DefaultRunIsAccurate) {
  Result r =
      RunSdslam("run --sequence " + seq() + " --sequential --quiet --out " + path("default"));
  ASSERT_EQ(r.code, 0) << r.output;
  EXPECT_NE(r.output.find("tracked"), std::string::npos) << r.output;
  for (const char* f : {"run.yaml", "trajectory.txt", "frames.csv", "points.csv", "timing.csv",
                        "mapping.log", "map/template_000_rest.ply", "map/template_000_last.ply"})
    EXPECT_TRUE(fs::is_regular_file(path("default/") + f)) << f;
  r = RunSdslam("evaluate --quiet --run " + path("default") + " --sequence " + seq());
  ASSERT_EQ(r.code, 0) << r.output;
  const std::string m = ReadAll(path("default/metrics.json"));
  // Measured 5.3 mm, ATE 2.9 mm (of a 0.2 m path), scale drift 0.998: a frozen pose, a
  // template that does not deform or a wrong scale are several times off.
  EXPECT_GE(JsonNumber(m, "tracked_fraction"), 0.95) << m;
  EXPECT_LT(JsonNumber(m, "rmse_mm"), 12.0) << m;
  EXPECT_LT(JsonNumber(m, "ate_rmse_mm"), 5.0) << m;
  EXPECT_GT(JsonNumber(m, "scale_drift"), 0.9) << m;
  EXPECT_LT(JsonNumber(m, "scale_drift"), 1.1) << m;
  EXPECT_GE(JsonNumber(m, "frames_evaluated"), 65) << m;
}

// The fixed keyframe rule makes a new template every 25 frames: the mapping (NRSfM) runs.
TEST_F(RunCommandTest, SequentialIsDeterministicAndParallelIsClose) {
  const std::string common = "run --sequence " + seq() + " --keyframes fixed --quiet --out ";
  Result r = RunSdslam(common + path("a") + " --sequential");
  ASSERT_EQ(r.code, 0) << r.output;
  EXPECT_NE(ReadAll(path("a/mapping.log")).find("template by nrsfm"), std::string::npos)
      << ReadAll(path("a/mapping.log"));
  r = RunSdslam(common + path("b") + " --sequential");
  ASSERT_EQ(r.code, 0) << r.output;
  EXPECT_EQ(ReadAll(path("a/points.csv")), ReadAll(path("b/points.csv")));
  EXPECT_EQ(ReadAll(path("a/trajectory.txt")), ReadAll(path("b/trajectory.txt")));
  EXPECT_EQ(FramesWithoutTiming(path("a/frames.csv")), FramesWithoutTiming(path("b/frames.csv")));
  for (const char* f :
       {"map/template_000_rest.ply", "map/template_001_rest.ply", "map/template_002_last.ply"})
    EXPECT_EQ(ReadAll(path("a/") + f), ReadAll(path("b/") + f)) << f;

  r = RunSdslam(common + path("par"));
  ASSERT_EQ(r.code, 0) << r.output;
  EXPECT_NE(ReadAll(path("par/run.yaml")).find("mode: parallel"), std::string::npos);
  double rmse[2];
  for (int k = 0; k < 2; ++k) {
    const std::string run = path(k == 0 ? "a" : "par");
    r = RunSdslam("evaluate --quiet --run " + run + " --sequence " + seq());
    ASSERT_EQ(r.code, 0) << r.output;
    const std::string m = ReadAll(run + "/metrics.json");
    EXPECT_GE(JsonNumber(m, "tracked_fraction"), 0.95) << m;
    rmse[k] = JsonNumber(m, "rmse_mm");
  }
  // Measured 14.5 (sequential) and 14.4 mm (parallel).
  EXPECT_LT(rmse[0], 25.0);
  EXPECT_LT(rmse[1], 1.5 * rmse[0] + 3.0);
}

TEST_F(RunCommandTest, ImageFolderAndVideoInputs) {
  // The sequence's images as a user's folder, and as an MJPEG video.
  fs::create_directories(path("imgs"));
  cv::VideoWriter video(path("v.avi"), cv::VideoWriter::fourcc('M', 'J', 'P', 'G'), 30,
                        cv::Size(320, 240));
  ASSERT_TRUE(video.isOpened());
  for (int i = 0; i < 45; ++i) {
    char name[32];
    std::snprintf(name, sizeof name, "/images/%06d.png", i);
    const cv::Mat img = cv::imread(seq() + name);
    ASSERT_FALSE(img.empty());
    std::snprintf(name, sizeof name, "/frame_%03d.jpg", i);
    cv::imwrite(path("imgs") + name, img);
    video.write(img);
  }
  video.release();
  Result r = RunSdslam("run --images " + path("imgs") + " --calib " + seq() +
                       "/calib.yaml --sequential --quiet --out " + path("from_images"));
  ASSERT_EQ(r.code, 0) << r.output;
  EXPECT_NE(r.output.find("45 frames"), std::string::npos) << r.output;
  EXPECT_NE(ReadAll(path("from_images/frames.csv")).find(",OK,"), std::string::npos);
  r = RunSdslam("run --video " + path("v.avi") + " --calib " + seq() +
                "/calib.yaml --sequential --quiet --out " + path("from_video"));
  ASSERT_EQ(r.code, 0) << r.output;
  EXPECT_NE(r.output.find("45 frames"), std::string::npos) << r.output;
  EXPECT_NE(ReadAll(path("from_video/frames.csv")).find(",OK,"), std::string::npos);
}

TEST_F(RunCommandTest, BlackStretchIsLostNotACrash) {
  // A copy of the sequence whose frames 32-41 are black (a covered lens).
  fs::copy(seq(), path("black"), fs::copy_options::recursive);
  const cv::Mat black = cv::Mat::zeros(240, 320, CV_8UC3);
  for (int i = 32; i < 42; ++i) {
    char name[32];
    std::snprintf(name, sizeof name, "/images/%06d.png", i);
    ASSERT_TRUE(cv::imwrite(path("black") + name, black));
  }
  Result r = RunSdslam("run --sequence " + path("black") + " --sequential --quiet --out " +
                       path("black_run"));
  ASSERT_EQ(r.code, 0) << r.output;
  const std::string frames = ReadAll(path("black_run/frames.csv"));
  EXPECT_NE(frames.find("\n35,"), std::string::npos);
  const size_t row = frames.find("\n35,");
  EXPECT_NE(frames.substr(row, frames.find('\n', row + 1) - row).find("LOST"), std::string::npos)
      << frames;
  // No point is reported while the image is black.
  EXPECT_EQ(ReadAll(path("black_run/points.csv")).find("\n36,"), std::string::npos);
}

TEST_F(RunCommandTest, GroundTruthMasksKeepPointsOffTheTools) {
  Result r = RunSdslam(
      "simulate --scene heart --frames 30 --width 320 --height 240 --quiet --out " + path("heart"));
  ASSERT_EQ(r.code, 0) << r.output;
  r = RunSdslam("run --sequence " + path("heart") + " --gt-masks --sequential --quiet --out " +
                path("heart_run"));
  ASSERT_EQ(r.code, 0) << r.output;
  EXPECT_NE(ReadAll(path("heart_run/run.yaml")).find("gt_masks: true"), std::string::npos);
  // No reported point lies on a tool pixel of its frame.
  std::istringstream in(ReadAll(path("heart_run/points.csv")));
  std::string line;
  std::getline(in, line);
  int points = 0, on_tool = 0, masked_pixels = 0;
  int loaded = -1;
  cv::Mat mask;
  while (std::getline(in, line)) {
    int frame;
    long id;
    double u, v;
    ASSERT_EQ(std::sscanf(line.c_str(), "%d,%ld,%lf,%lf", &frame, &id, &u, &v), 4) << line;
    if (frame != loaded) {
      char name[64];
      std::snprintf(name, sizeof name, "/groundtruth/masks/%06d.png", frame);
      mask = cv::imread(path("heart") + name, cv::IMREAD_GRAYSCALE);
      ASSERT_FALSE(mask.empty());
      masked_pixels += cv::countNonZero(mask);
      loaded = frame;
    }
    ++points;
    on_tool +=
        mask.at<uint8_t>(static_cast<int>(std::lround(v)), static_cast<int>(std::lround(u))) != 0;
  }
  EXPECT_GT(points, 1000);
  EXPECT_GT(masked_pixels, 0) << "the tool must be in view for this test to mean anything";
  EXPECT_EQ(on_tool, 0);
  r = RunSdslam("run --images " + path("heart/images") + " --calib " + path("heart/calib.yaml") +
                " --gt-masks --out " + path("x"));
  EXPECT_EQ(r.code, 2);
  EXPECT_NE(r.output.find("--gt-masks needs --sequence"), std::string::npos) << r.output;
}

TEST_F(RunCommandTest, CoveredLensIsLostAndTheReturnIsTracked) {
  Result r = RunSdslam(
      "simulate --scene exploration --frames 120 --width 320 --height 240 --quiet --out " +
      path("expl"));
  ASSERT_EQ(r.code, 0) << r.output;
  const std::string yaml = ReadAll(path("expl/sequence.yaml"));
  const size_t at = yaml.find("lost_frames: [");
  ASSERT_NE(at, std::string::npos);
  int first = 0, end = 0;
  ASSERT_EQ(std::sscanf(yaml.c_str() + at, "lost_frames: [%d, %d]", &first, &end), 2);
  // Without relocalisation (the behaviour before it): the covered frames show a smooth dark
  // image whose gradients low-texture patches would happily match: none of them may be
  // tracked or report a point. The first 10 are LOST; then the lost map is closed
  // (--reinit-after 10) and the rest wait, NOT_INITIALIZED, for an image a new map can start
  // from; the return is tracked by a new map.
  r = RunSdslam("run --sequence " + path("expl") +
                " --sequential --quiet --no-relocalisation --reinit-after 10 --out " +
                path("expl_run"));
  ASSERT_EQ(r.code, 0) << r.output;
  std::istringstream frames(ReadAll(path("expl_run/frames.csv")));
  std::string line;
  std::getline(frames, line);
  int lost_in_cover = 0, waiting_in_cover = 0, ok_after = 0, lost_before = 0;
  while (std::getline(frames, line)) {
    const int f = std::stoi(line);
    const bool lost = line.find(",LOST,") != std::string::npos;
    // The LOST frames just before the lens is covered count toward the 10. This short, small
    // sequence moves 2.5x as fast as a 300-frame one (the path is set in normalised time) and
    // is lost now and then before the cover too (frames 6-10, 12-21, 30-39 with either banded
    // factorisation), so the streak that runs into the cover depends on rounding: 0 frames
    // with the row-by-row factorisation, 3 with the right-looking one (the default since
    // session 39), 1 under AddressSanitizer before that.
    if (f < first) lost_before = lost ? lost_before + 1 : 0;
    if (f >= first && f < end) {
      lost_in_cover += lost;
      waiting_in_cover += line.find(",NOT_INITIALIZED,") != std::string::npos;
    }
    if (f >= end) ok_after += line.find(",OK,") != std::string::npos;
  }
  EXPECT_LE(lost_before, 5) << "the view just before the cover is tracked, most of it";
  EXPECT_EQ(lost_in_cover, std::min(10 - lost_before, end - first));
  EXPECT_EQ(lost_in_cover + waiting_in_cover, end - first);
  EXPECT_GT(ok_after, (120 - end) / 2) << "the view returns over seen tissue near the last pose";
  const std::string points = ReadAll(path("expl_run/points.csv"));
  for (int f = first; f < end; ++f)
    EXPECT_EQ(points.find("\n" + std::to_string(f) + ","), std::string::npos) << f;
  if (end - first > 10) {
    const std::string run_yaml = ReadAll(path("expl_run/run.yaml"));
    const size_t k = run_yaml.find("reinitialisations: ");
    ASSERT_NE(k, std::string::npos);
    EXPECT_GE(std::atoi(run_yaml.c_str() + k + 19), 1) << "the lost map is closed during the cover";
    // The new map's points have ids of their own: none repeats one of the closed map.
    std::istringstream rows(points);
    std::getline(rows, line);
    long max_before = -1, min_after = std::numeric_limits<long>::max();
    while (std::getline(rows, line)) {
      int f;
      long id;
      ASSERT_EQ(std::sscanf(line.c_str(), "%d,%ld", &f, &id), 2) << line;
      if (f < first) max_before = std::max(max_before, id);
      if (f >= end) min_after = std::min(min_after, id);
    }
    EXPECT_GT(min_after, max_before);
  }
  EXPECT_NE(ReadAll(path("expl_run/timing.csv")).find("abrupt image change"), std::string::npos);

  // With relocalisation (the default): every covered frame is LOST and none counts toward a
  // new map (nothing to relocalise with), so the old map is still there when the view returns
  // and tracking goes on in it; metrics.json says how soon.
  r = RunSdslam("run --sequence " + path("expl") + " --sequential --quiet --out " +
                path("expl_reloc"));
  ASSERT_EQ(r.code, 0) << r.output;
  std::istringstream reloc_frames(ReadAll(path("expl_reloc/frames.csv")));
  std::getline(reloc_frames, line);
  int lost = 0, tracked_after = 0;
  while (std::getline(reloc_frames, line)) {
    const int f = std::stoi(line);
    if (f >= first && f < end) lost += line.find(",LOST,") != std::string::npos;
    if (f >= end)
      tracked_after +=
          line.find(",OK,") != std::string::npos || line.find(",RELOCALIZED,") != std::string::npos;
  }
  EXPECT_EQ(lost, end - first);
  EXPECT_GT(tracked_after, (120 - end) / 2);
  const std::string reloc_points = ReadAll(path("expl_reloc/points.csv"));
  for (int f = first; f < end; ++f)
    EXPECT_EQ(reloc_points.find("\n" + std::to_string(f) + ","), std::string::npos) << f;
  r = RunSdslam("evaluate --quiet --run " + path("expl_reloc") + " --sequence " + path("expl"));
  ASSERT_EQ(r.code, 0) << r.output;
  const nlohmann::json m = nlohmann::json::parse(ReadAll(path("expl_reloc/metrics.json")));
  EXPECT_EQ(m["lost_frame_begin"], first);
  EXPECT_EQ(m["lost_frame_end"], end);
  ASSERT_TRUE(m["recovered_after_frames"].is_number()) << m.dump();
  EXPECT_LE(m["recovered_after_frames"].get<double>(), 10);
  EXPECT_GT(m["tracked_fraction_after_return"].get<double>(), 0.5);
  EXPECT_TRUE(m["rmse_mm_before_loss"].is_number());
  EXPECT_TRUE(m["rmse_mm_after_return"].is_number());
}

TEST_F(RunCommandTest, BadInputGivesClearErrors) {
  fs::create_directories(path("empty"));
  Result r = RunSdslam("run --images " + path("empty") + " --calib " + seq() +
                       "/calib.yaml --out " + path("x"));
  EXPECT_EQ(r.code, 1);
  EXPECT_NE(r.output.find("no images"), std::string::npos) << r.output;

  // A calibration without Camera.fx.
  std::string calib = ReadAll(seq() + "/calib.yaml");
  const size_t fx = calib.find("Camera.fx");
  ASSERT_NE(fx, std::string::npos);
  calib.erase(fx, calib.find('\n', fx) - fx + 1);
  testing::WriteAll(path("nofx.yaml"), calib);
  fs::create_directories(path("one"));
  fs::copy_file(seq() + "/images/000000.png", path("one/000000.png"));
  r = RunSdslam("run --images " + path("one") + " --calib " + path("nofx.yaml") + " --out " +
                path("x"));
  EXPECT_EQ(r.code, 1);
  EXPECT_NE(r.output.find("Camera.fx"), std::string::npos) << r.output;

  // A video that cannot be opened.
  testing::WriteAll(path("bad.avi"), "this is not a video");
  r = RunSdslam("run --video " + path("bad.avi") + " --calib " + seq() + "/calib.yaml --out " +
                path("x"));
  EXPECT_EQ(r.code, 1);
  EXPECT_NE(r.output.find("cannot open the video"), std::string::npos) << r.output;
  r = RunSdslam("run --video " + path("missing.avi") + " --calib " + seq() + "/calib.yaml --out " +
                path("x"));
  EXPECT_EQ(r.code, 1);
  EXPECT_NE(r.output.find("no such video"), std::string::npos) << r.output;

  // Frames of the wrong size.
  fs::create_directories(path("big"));
  cv::imwrite(path("big/000000.png"), cv::Mat::zeros(480, 640, CV_8UC3));
  r = RunSdslam("run --images " + path("big") + " --calib " + seq() + "/calib.yaml --out " +
                path("x"));
  EXPECT_EQ(r.code, 1);
  EXPECT_NE(r.output.find("640x480 but the calibration says 320x240"), std::string::npos)
      << r.output;
  EXPECT_NE(r.output.find("big/000000.png"), std::string::npos) << r.output;

  // Usage errors.
  r = RunSdslam("run --out " + path("x"));
  EXPECT_EQ(r.code, 2);
  EXPECT_NE(r.output.find("exactly one of"), std::string::npos) << r.output;
  r = RunSdslam("run --images " + path("one") + " --out " + path("x"));
  EXPECT_EQ(r.code, 2);
  EXPECT_NE(r.output.find("need --calib"), std::string::npos) << r.output;
  r = RunSdslam("run --sequence " + seq() + " --reinit-after -1 --out " + path("x"));
  EXPECT_EQ(r.code, 2);
  EXPECT_NE(r.output.find("loss.reinit_after must be >= 0"), std::string::npos) << r.output;
  r = RunSdslam("run --sequence " + seq() + " --join-support-rings -2 --out " + path("x"));
  EXPECT_EQ(r.code, 2);
  EXPECT_NE(r.output.find("join.support_rings must be >= -1"), std::string::npos) << r.output;
  EXPECT_FALSE(fs::exists(path("x")));
}

}  // namespace
}  // namespace sdslam
