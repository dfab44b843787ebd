// End-to-end tests of the generator: short, small sequences whose ground truth must agree
// with itself and with the images.
#include "sim/synthesize.h"

#include <filesystem>
#include <map>
#include <set>

#include <gtest/gtest.h>
#include <opencv2/imgproc.hpp>

#include "io/sequence.h"
#include "tests/test_util.h"

namespace sdslam {
namespace {

using testing::ReadAll;
using testing::TempDir;

SceneOptions Small(const std::string& scene, int level, int frames) {
  SceneOptions o;
  o.scene = scene;
  o.level = level;
  o.frames = frames;
  o.width = 320;
  o.height = 240;
  o.grid = 61;
  o.seed = 11;
  return o;
}

double Bilinear(const cv::Mat& d, const Eigen::Vector2d& uv, bool* ok) {
  const int x0 = static_cast<int>(std::floor(uv.x())), y0 = static_cast<int>(std::floor(uv.y()));
  *ok = x0 >= 0 && y0 >= 0 && x0 + 1 < d.cols && y0 + 1 < d.rows;
  if (!*ok) return 0;
  const double a = uv.x() - x0, b = uv.y() - y0;
  const float p00 = d.at<float>(y0, x0), p01 = d.at<float>(y0, x0 + 1),
              p10 = d.at<float>(y0 + 1, x0), p11 = d.at<float>(y0 + 1, x0 + 1);
  const float lo = std::min({p00, p01, p10, p11}), hi = std::max({p00, p01, p10, p11});
  *ok = lo > 0 && hi <= 1.02f * lo;  // skip depth edges
  return (1 - a) * (1 - b) * p00 + a * (1 - b) * p01 + (1 - a) * b * p10 + a * b * p11;
}

// Reads a written sequence back from disk and checks the ground truth against itself.
TEST(Synthesize, GroundTruthFilesAreSelfConsistent) {
  TempDir dir;
  const std::string seq = dir / "seq";
  FolderSequenceWriter writer(seq);
  SynthesisSummary summary;
  ASSERT_TRUE(SynthesizeSequence(Small("mandala", 3, 12), &writer, nullptr, &summary).ok());
  SequenceReader reader;
  ASSERT_TRUE(reader.Open(seq).ok());
  ASSERT_EQ(reader.num_frames(), 12);
  std::vector<StampedPose> poses;
  ASSERT_TRUE(reader.LoadPoses(&poses).ok());
  std::vector<TrackRow> tracks;
  ASSERT_TRUE(reader.LoadTracks(&tracks).ok());
  ASSERT_EQ(static_cast<int>(tracks.size()), 12 * 600);
  TriangleMesh rest;
  ASSERT_TRUE(reader.LoadRestMesh(&rest).ok());
  std::vector<MatrixX3d> verts;
  ASSERT_TRUE(reader.LoadVertices(rest.num_vertices(), &verts).ok());
  EXPECT_LT((verts[0] - rest.V).cwiseAbs().maxCoeff(), 1e-6);  // rest.ply is the surface at t = 0

  std::map<int, cv::Mat> depth;
  double worst_reproj = 0;
  std::vector<double> rel;
  int visible = 0;
  for (const TrackRow& r : tracks) {
    const Eigen::Vector3d pc = poses[r.frame].world_from_cam.Inverse() * r.p_in_world;
    if (pc.z() <= 0) continue;
    worst_reproj = std::max(worst_reproj, (reader.camera().Project(pc) - r.uv).norm());
    if (!r.visible) continue;
    ++visible;
    if (!depth.count(r.frame)) {
      ASSERT_TRUE(reader.LoadDepth(r.frame, &depth[r.frame]).ok());
    }
    bool ok;
    const double d = Bilinear(depth[r.frame], r.uv, &ok);
    if (ok) rel.push_back(std::abs(d - pc.z()) / pc.z());
  }
  EXPECT_LT(worst_reproj, 1e-3);
  ASSERT_GT(visible, 12 * 100);
  ASSERT_GT(rel.size(), visible * 0.8);
  std::nth_element(rel.begin(), rel.begin() + rel.size() / 2, rel.end());
  EXPECT_LT(rel[rel.size() / 2], 1e-3);
  // Every image is there, of the right size.
  cv::Mat img, mask;
  ASSERT_TRUE(reader.LoadImage(11, &img).ok());
  ASSERT_TRUE(reader.LoadMask(11, &mask).ok());
  EXPECT_GT(cv::mean(img)[0], 20);
}

TEST(Synthesize, SameOptionsWriteTheSameBytesAndAnotherSeedDiffers) {
  TempDir dir;
  auto write = [&](const std::string& name, uint64_t seed) {
    SceneOptions o = Small("heart", 2, 6);
    o.seed = seed;
    o.width = 160;
    o.height = 120;
    FolderSequenceWriter w(dir / name);
    EXPECT_TRUE(SynthesizeSequence(o, &w, nullptr, nullptr).ok());
  };
  write("a", 5);
  write("b", 5);
  write("c", 6);
  int files = 0;
  for (const auto& e : std::filesystem::recursive_directory_iterator(dir / "a")) {
    if (!e.is_regular_file()) continue;
    const std::string rel = std::filesystem::relative(e.path(), dir / "a").string();
    EXPECT_EQ(ReadAll(e.path().string()), ReadAll(dir / ("b/" + rel)))
        << rel << " differs between two identical runs";
    ++files;
  }
  EXPECT_EQ(
      files,
      8 + 6 * 3);  // yaml, calib, times, poses, tracks, lights, rest, vertices + 3 images a frame
  EXPECT_NE(ReadAll(dir / "a/images/000003.png"), ReadAll(dir / "c/images/000003.png"));
  EXPECT_NE(ReadAll(dir / "a/groundtruth/tracks.csv"), ReadAll(dir / "c/groundtruth/tracks.csv"));
}

TEST(Synthesize, ToolsAppearInImagesDepthAndMasksAndHideTracks) {
  MemorySequence sink;
  SceneOptions o = Small("heart", 2, 40);
  ASSERT_TRUE(SynthesizeSequence(o, &sink, nullptr, nullptr).ok());
  int tool_frames = 0, hidden_by_tool = 0;
  for (const FrameSample& f : sink.frames) {
    if (cv::countNonZero(f.mask) == 0) continue;
    ++tool_frames;
    // The tool is closer than the tissue behind it, and metallic grey in the image.
    cv::Mat tool_depth;
    f.depth.copyTo(tool_depth, f.mask);
    double dmin, dmax;
    cv::minMaxLoc(f.depth, &dmin, &dmax, nullptr, nullptr, f.mask);
    EXPECT_GT(dmin, 0);
    const Rigid3d cam_from_world = f.world_from_cam.Inverse();
    for (const TrackRow& r : f.tracks) {
      const Camera cam = sink.info.camera;
      if (!cam.InImage(r.uv)) continue;
      const int x = static_cast<int>(std::lround(r.uv.x())),
                y = static_cast<int>(std::lround(r.uv.y()));
      if (f.mask.at<uchar>(y, x)) {
        EXPECT_FALSE(r.visible) << "track " << r.track_id << " visible on a tool pixel, frame "
                                << f.index;
        if ((cam_from_world * r.p_in_world).z() > f.depth.at<float>(y, x) * 1.05) ++hidden_by_tool;
      }
    }
  }
  EXPECT_GE(tool_frames, 8);
  EXPECT_GT(hidden_by_tool, 10);
}

TEST(Synthesize, OrganBrightnessChangesAtLeastTwofoldWithTheCameraLight) {
  MemorySequence sink;
  SceneOptions o = Small("organ", 2, 60);
  o.noise_sigma = 0;
  o.fps = 10;  // 6 s: a full approach-retreat cycle of the camera
  ASSERT_TRUE(SynthesizeSequence(o, &sink, nullptr, nullptr).ok());
  std::map<int, std::pair<double, double>> range;  // track -> (min, max) of the red channel
  std::map<int, int> seen;
  for (const FrameSample& f : sink.frames) {
    cv::Mat blurred;
    cv::GaussianBlur(f.image, blurred, cv::Size(5, 5), 0);
    for (const TrackRow& r : f.tracks) {
      if (!r.visible) continue;
      const double v = blurred.at<cv::Vec3b>(static_cast<int>(std::lround(r.uv.y())),
                                             static_cast<int>(std::lround(r.uv.x())))[2];
      auto [it, fresh] = range.try_emplace(r.track_id, v, v);
      it->second.first = std::min(it->second.first, v);
      it->second.second = std::max(it->second.second, v);
      ++seen[r.track_id];
    }
  }
  std::vector<double> ratios;
  for (const auto& [id, mm] : range)
    if (seen[id] >= 30 && mm.second < 250) ratios.push_back(mm.second / std::max(1.0, mm.first));
  ASSERT_GT(ratios.size(), 10u);
  std::nth_element(ratios.begin(), ratios.begin() + ratios.size() / 2, ratios.end());
  EXPECT_GE(ratios[ratios.size() / 2], 2.0);
}

TEST(Synthesize, ExplorationLosesTheViewAndReturnsOverSeenTissue) {
  MemorySequence sink;
  SceneOptions o = Small("exploration", 1, 50);
  ASSERT_TRUE(SynthesizeSequence(o, &sink, nullptr, nullptr).ok());
  const int lost_begin = 21, lost_end = 26;  // round(0.42 * 50), round(0.52 * 50)
  std::set<int> before, after;
  for (const FrameSample& f : sink.frames) {
    int vis = 0;
    for (const TrackRow& r : f.tracks) {
      vis += r.visible;
      if (r.visible && f.index < lost_begin) before.insert(r.track_id);
      if (r.visible && f.index >= lost_end) after.insert(r.track_id);
    }
    if (f.index >= lost_begin && f.index < lost_end) {
      EXPECT_EQ(vis, 0) << "frame " << f.index;
      EXPECT_EQ(cv::countNonZero(f.depth), 0);
    } else {
      EXPECT_GT(vis, 20) << "frame " << f.index;
    }
  }
  int revisited = 0;
  for (int id : after) revisited += before.count(id);
  EXPECT_GT(revisited, 50);
}

TEST(Synthesize, RejectsBadOptions) {
  MemorySequence sink;
  SceneOptions o = Small("nowhere", 1, 5);
  Status st = SynthesizeSequence(o, &sink, nullptr, nullptr);
  ASSERT_FALSE(st.ok());
  EXPECT_NE(st.message().find("unknown scene 'nowhere'"), std::string::npos);
  o = Small("mandala", 5, 5);
  st = SynthesizeSequence(o, &sink, nullptr, nullptr);
  ASSERT_FALSE(st.ok());
  EXPECT_NE(st.message().find("level 5 out of range"), std::string::npos);
}

}  // namespace
}  // namespace sdslam
