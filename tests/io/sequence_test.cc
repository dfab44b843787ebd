// A sequence written by FolderSequenceWriter and read back by SequenceReader is the same
// sequence: images and masks bit for bit, depth and vertices to float precision, poses and
// tracks to the files' printed precision; missing ground truth and bad frames are errors.
#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <filesystem>

#include "core/mesh.h"
#include "core/random.h"
#include "io/sequence.h"
#include "tests/matchers.h"
#include "tests/test_util.h"

namespace sdslam {
namespace {

SequenceInfo Info() {
  SequenceInfo info;
  info.camera = MakeDefaultCamera(64, 48, 30);
  info.rest_mesh = MakeGridMesh(3, 3, [](double u, double v) { return Eigen::Vector3d(u, v, 1); });
  info.sequence_yaml = "# sdslam synthetic sequence\nscene: test\n";
  info.num_frames = 3;
  return info;
}

FrameSample Frame(int i, Rng* rng) {
  FrameSample f;
  f.index = i;
  f.timestamp = i / 30.0;
  f.world_from_cam = Rigid3d(Eigen::Matrix3d(Eigen::AngleAxisd(0.1 * i, Eigen::Vector3d::UnitY())),
                             Eigen::Vector3d(0.01 * i, -0.02, 0.5));
  f.image = cv::Mat(48, 64, CV_8UC3);
  cv::randu(f.image, 0, 255);
  f.depth = cv::Mat(48, 64, CV_32FC1);
  cv::randu(f.depth, 0.5f, 2.0f);
  f.mask = cv::Mat::zeros(48, 64, CV_8UC1);
  f.mask(cv::Rect(0, 0, 5 + i, 5)).setTo(255);
  f.vertices = Info().rest_mesh.V;
  f.vertices(4, 2) += 0.001 * i;
  for (int t = 0; t < 4; ++t) {
    TrackRow r;
    r.frame = i;
    r.track_id = t;
    r.uv = Eigen::Vector2d(rng->Uniform(0, 64), rng->Uniform(0, 48));
    r.visible = t % 2 == 0;
    r.p_in_world = Eigen::Vector3d(rng->Uniform(), rng->Uniform(), 1);
    f.tracks.push_back(r);
  }
  f.light_in_cam = Eigen::Vector3d(0, 0, -0.01);
  f.light_intensity = 1;
  return f;
}

TEST(Sequence, WrittenAndReadBackIsTheSameSequence) {
  testing::TempDir dir;
  const std::string seq = dir / "seq";
  Rng rng(8);
  std::vector<FrameSample> frames;
  {
    FolderSequenceWriter w(seq);
    ASSERT_TRUE(w.Begin(Info()).ok());
    for (int i = 0; i < 3; ++i) {
      frames.push_back(Frame(i, &rng));
      FrameSample copy = frames.back();
      copy.image = frames.back().image.clone();
      ASSERT_TRUE(w.Add(std::move(copy)).ok());
    }
    ASSERT_TRUE(w.End().ok());
  }
  SequenceReader r;
  ASSERT_TRUE(r.Open(seq).ok());
  EXPECT_EQ(r.num_frames(), 3);
  EXPECT_TRUE(r.has_groundtruth());
  EXPECT_DOUBLE_EQ(r.camera().fx, Info().camera.fx);
  std::vector<StampedPose> poses;
  ASSERT_TRUE(r.LoadPoses(&poses).ok());
  std::vector<TrackRow> tracks;
  ASSERT_TRUE(r.LoadTracks(&tracks).ok());
  ASSERT_EQ(tracks.size(), 12u);
  std::vector<MatrixX3d> vertices;
  ASSERT_TRUE(r.LoadVertices(9, &vertices).ok());
  ASSERT_EQ(vertices.size(), 3u);
  // A frame at a time: the same, in any order; a frame it does not have or a wrong vertex count
  // is an error naming the file.
  VertexFrameReader one;
  ASSERT_TRUE(one.Open(r, 9).ok());
  for (int i : {2, 0, 1}) {
    MatrixX3d v;
    ASSERT_TRUE(one.Read(i, &v).ok());
    EXPECT_EQ(v, vertices[i]) << "frame " << i;
  }
  MatrixX3d none;
  EXPECT_NE(one.Read(3, &none).message().find("vertices.bin: no frame 3"), std::string::npos);
  VertexFrameReader wrong;
  EXPECT_NE(wrong.Open(r, 8).message().find("vertices.bin"), std::string::npos);
  for (int i = 0; i < 3; ++i) {
    EXPECT_NEAR(r.times()[i], frames[i].timestamp, 1e-6) << "times.txt: microseconds";
    EXPECT_THAT(poses[i].world_from_cam, testing::PoseNear(frames[i].world_from_cam, 1e-6, 1e-6));
    cv::Mat image, depth, mask;
    ASSERT_TRUE(r.LoadImage(i, &image).ok());
    ASSERT_TRUE(r.LoadDepth(i, &depth).ok());
    ASSERT_TRUE(r.LoadMask(i, &mask).ok());
    EXPECT_EQ(cv::norm(image, frames[i].image, cv::NORM_INF), 0) << "PNG is lossless";
    EXPECT_EQ(cv::norm(mask, frames[i].mask, cv::NORM_INF), 0);
    EXPECT_EQ(cv::norm(depth, frames[i].depth, cv::NORM_INF), 0) << "float32 TIFF";
    EXPECT_THAT(vertices[i], testing::VerticesNear(frames[i].vertices, 1e-7));
    for (int t = 0; t < 4; ++t) {
      const TrackRow& a = tracks[4 * i + t];
      const TrackRow& b = frames[i].tracks[t];
      EXPECT_EQ(a.frame, i);
      EXPECT_EQ(a.visible, b.visible);
      EXPECT_LT((a.uv - b.uv).norm(), 1e-3);
      EXPECT_LT((a.p_in_world - b.p_in_world).norm(), 1e-6);
    }
  }
  TriangleMesh rest;
  ASSERT_TRUE(r.LoadRestMesh(&rest).ok());
  EXPECT_THAT(rest.V, testing::VerticesNear(Info().rest_mesh.V, 1e-7));
  EXPECT_EQ(rest.F, Info().rest_mesh.F);
  // A frame past the end, and a folder with no ground truth.
  cv::Mat image;
  const Status st = r.LoadImage(7, &image);
  EXPECT_FALSE(st.ok());
  std::filesystem::remove_all(seq + "/groundtruth");
  SequenceReader bare;
  ASSERT_TRUE(bare.Open(seq).ok()) << "a video-like sequence: images and calibration only";
  EXPECT_FALSE(bare.has_groundtruth());
  EXPECT_FALSE(bare.RequireGroundTruth().ok());
  EXPECT_NE(bare.RequireGroundTruth().message().find(seq), std::string::npos);
}

}  // namespace
}  // namespace sdslam
