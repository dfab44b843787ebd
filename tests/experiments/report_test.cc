// sdslam report's data: on a run made from the ground truth itself (every point and node the
// true one at half scale, the trajectory a similarity of the true one), the page must place
// everything exactly on the truth with zero error; and the files it reads are checked.
#include "experiments/report.h"

#include <gtest/gtest.h>

#include <cmath>
#include <cstring>
#include <filesystem>
#include <map>

#include <Eigen/Geometry>

#include "core/metrics/sim3.h"
#include "experiments/report_encoding.h"
#include "io/atomic_file.h"
#include "io/ply_io.h"
#include "io/run_detail_io.h"
#include "io/run_io.h"
#include "io/sequence.h"
#include "io/tum_io.h"
#include "tests/experiments/run_sdslam.h"
#include "tests/sequence_cache.h"
#include "tests/test_util.h"

namespace sdslam {
namespace {

using testing::TempDir;

std::vector<unsigned char> FromBase64(const std::string& s) {
  auto value = [](char c) -> int {
    if (c >= 'A' && c <= 'Z') return c - 'A';
    if (c >= 'a' && c <= 'z') return c - 'a' + 26;
    if (c >= '0' && c <= '9') return c - '0' + 52;
    return c == '+' ? 62 : c == '/' ? 63 : -1;
  };
  std::vector<unsigned char> out;
  unsigned bits = 0;
  int n = 0;
  for (char c : s) {
    const int v = value(c);
    if (v < 0) break;
    bits = (bits << 6) | v;
    n += 6;
    if (n >= 8) {
      n -= 8;
      out.push_back(static_cast<unsigned char>((bits >> n) & 0xff));
    }
  }
  return out;
}

std::vector<float> Floats(const nlohmann::json& b64) {
  const auto bytes = FromBase64(b64.get<std::string>());
  std::vector<float> v(bytes.size() / 4);
  std::memcpy(v.data(), bytes.data(), v.size() * 4);
  return v;
}

TEST(ReportEncoding, Base64MatchesRfc4648) {
  // RFC 4648 section 10.
  const std::pair<const char*, const char*> cases[] = {{"", ""},
                                                       {"f", "Zg=="},
                                                       {"fo", "Zm8="},
                                                       {"foo", "Zm9v"},
                                                       {"foob", "Zm9vYg=="},
                                                       {"fooba", "Zm9vYmE="},
                                                       {"foobar", "Zm9vYmFy"}};
  for (const auto& [in, out] : cases) EXPECT_EQ(Base64(in, std::strlen(in)), out) << in;
  const std::vector<float> f = {1.5f, -2.25f, 1e-30f};
  EXPECT_EQ(Floats(Base64Floats(f)), f);
}

TEST(RunDetailIo, NodesRoundTripAndHostileIndexes) {
  TempDir dir;
  RunFrameNodes a{3, 0, MatrixX3d::Random(5, 3)}, b{4, 1, MatrixX3d::Random(2, 3)};
  std::string bin, index;
  FormatNodes({a, b}, &bin, &index);
  ASSERT_TRUE(WriteFileAtomic(dir / "n.bin", bin).ok());
  ASSERT_TRUE(WriteFileAtomic(dir / "n.csv", index).ok());
  std::vector<RunFrameNodes> back;
  ASSERT_TRUE(ReadNodes(dir / "n.bin", dir / "n.csv", &back).ok());
  ASSERT_EQ(back.size(), 2u);
  EXPECT_EQ(back[1].frame, 4);
  EXPECT_EQ(back[1].template_number, 1);
  EXPECT_LT((back[0].nodes - a.nodes).cwiseAbs().maxCoeff(), 1e-6);
  // Beyond the file, overlapping, and a file that is not whole vertices: errors naming them.
  const std::pair<std::string, std::string> bad[] = {
      {std::string(kNodesIndexHeader) + "0,0,0,8\n", "beyond"},
      {std::string(kNodesIndexHeader) + "0,0,0,5\n1,0,4,2\n", "overlaps"},
      {std::string(kNodesIndexHeader) + "1,0,0,2\n1,0,2,2\n", "frames must increase"}};
  for (const auto& [text, why] : bad) {
    ASSERT_TRUE(WriteFileAtomic(dir / "bad.csv", text).ok());
    const Status st = ReadNodes(dir / "n.bin", dir / "bad.csv", &back);
    ASSERT_FALSE(st.ok()) << text;
    EXPECT_NE(st.message().find(why), std::string::npos) << st.message();
    EXPECT_NE(st.message().find("bad.csv"), std::string::npos) << st.message();
  }
  ASSERT_TRUE(WriteFileAtomic(dir / "odd.bin", bin.substr(0, 13)).ok());
  EXPECT_FALSE(ReadNodes(dir / "odd.bin", dir / "n.csv", &back).ok());
  float nan = std::nanf("");
  std::string nan_bin = bin;
  std::memcpy(nan_bin.data(), &nan, 4);
  ASSERT_TRUE(WriteFileAtomic(dir / "nan.bin", nan_bin).ok());
  EXPECT_FALSE(ReadNodes(dir / "nan.bin", dir / "n.csv", &back).ok());
}

TEST(RunDetailIo, AssociationsRefuseBadSteps) {
  TempDir dir;
  std::string text = kAssociationsHeader;
  AppendAssociationRow(&text, {2, 7, {10.5, 20.25}, 2, true});
  ASSERT_TRUE(WriteFileAtomic(dir / "a.csv", text).ok());
  std::vector<RunAssociationRow> rows;
  ASSERT_TRUE(ReadAssociationsCsv(dir / "a.csv", &rows).ok());
  ASSERT_EQ(rows.size(), 1u);
  EXPECT_EQ(rows[0].point_id, 7);
  EXPECT_EQ(rows[0].step, 2);
  EXPECT_TRUE(rows[0].inlier);
  EXPECT_DOUBLE_EQ(rows[0].uv.y(), 20.25);
  ASSERT_TRUE(
      WriteFileAtomic(dir / "b.csv", std::string(kAssociationsHeader) + "0,1,2,3,3,1\n").ok());
  EXPECT_FALSE(ReadAssociationsCsv(dir / "b.csv", &rows).ok());
}

// A run folder made from the truth: the points are the visible tracks, the nodes one true
// triangle, both in the camera frame at half scale; the trajectory is the true one through a
// similarity (scale 0.5, a rotation, a shift), which the page's Sim(3) alignment must undo.
class ReportFromTruth : public ::testing::Test {
 protected:
  void SetUp() override {
    seq_ = testing::CachedSequence("report_mandala", SDSLAM_BIN, [](const std::string& out) {
      const auto r = testing::RunSdslam(
          "simulate --scene mandala --level 2 --frames 12 --width 320 --height 240 --quiet "
          "--out " +
          out);
      return r.code == 0;
    });
    ASSERT_FALSE(seq_.empty());
    ASSERT_TRUE(reader_.Open(seq_).ok());
    ASSERT_TRUE(reader_.LoadPoses(&poses_).ok());
    ASSERT_TRUE(reader_.LoadTracks(&tracks_).ok());
    ASSERT_TRUE(reader_.LoadRestMesh(&rest_).ok());
    ASSERT_TRUE(reader_.LoadVertices(rest_.num_vertices(), &vertices_).ok());
    const int n = reader_.num_frames();
    RunData run;
    std::string traj;
    const Sim3 gauge{0.5,
                     Eigen::AngleAxisd(0.3, Eigen::Vector3d(1, 2, 3).normalized()).matrix(),
                     {0.1, -0.2, 0.3}};
    for (int f = 0; f < n; ++f) {
      const Rigid3d& T = poses_[f].world_from_cam;
      RunFrameRow row;
      row.frame = f;
      row.timestamp = reader_.times()[f];
      row.state = TrackingState::kOk;
      run.frames.push_back(row);
      traj += FormatTumLine(row.timestamp, Rigid3d(gauge.R * T.R(), gauge * T.translation));
      const Rigid3d cam_from_world = T.Inverse();
      nodes_.push_back({f, 0, MatrixX3d(3, 3)});
      for (int k = 0; k < 3; ++k)
        nodes_.back().nodes.row(k) =
            (0.5 * (cam_from_world * Eigen::Vector3d(vertices_[f].row(rest_.F(0, k))))).transpose();
    }
    for (const TrackRow& t : tracks_)
      if (t.visible)
        run.points.push_back({t.frame, t.track_id, t.uv,
                              0.5 * (poses_[t.frame].world_from_cam.Inverse() * t.p_in_world)});
    std::string frames = kFramesHeader, points = kPointsHeader;
    for (const RunFrameRow& f : run.frames) AppendFrameRow(&frames, f);
    for (const RunPointRow& p : run.points) AppendPointRow(&points, p);
    std::filesystem::create_directories(dir_ / "run/map");
    ASSERT_TRUE(WriteFileAtomic(dir_ / "run/frames.csv", frames).ok());
    ASSERT_TRUE(WriteFileAtomic(dir_ / "run/points.csv", points).ok());
    ASSERT_TRUE(WriteFileAtomic(dir_ / "run/trajectory.txt", traj).ok());
    std::string bin, index;
    FormatNodes(nodes_, &bin, &index);
    ASSERT_TRUE(WriteFileAtomic(dir_ / "run/map/nodes.bin", bin).ok());
    ASSERT_TRUE(WriteFileAtomic(dir_ / "run/map/nodes.csv", index).ok());
    TriangleMesh tri;
    tri.V = MatrixX3d::Zero(3, 3);
    tri.F = MatrixX3i(1, 3);
    tri.F << 0, 1, 2;
    ASSERT_TRUE(WritePly(dir_ / "run/map/template_000_rest.ply", tri).ok());
  }

  // The page's data of this run, with or without the sequence.
  Status Build(bool with_truth, nlohmann::json* d) const {
    RunReportInput in;
    in.run = dir_ / "run";
    if (with_truth) in.sequence = seq_;
    in.quiet = true;
    return BuildRunReport(in, d);
  }

  TempDir dir_;
  std::string seq_;
  SequenceReader reader_;
  std::vector<StampedPose> poses_;
  std::vector<TrackRow> tracks_;
  TriangleMesh rest_;
  std::vector<MatrixX3d> vertices_;
  std::vector<RunFrameNodes> nodes_;
};

TEST_F(ReportFromTruth, PlacesEverythingOnTheTruthWithZeroError) {
  nlohmann::json d;
  const Status st = Build(true, &d);
  ASSERT_TRUE(st.ok()) << st.message();
  const RunReportInput in;
  const int n = reader_.num_frames();
  ASSERT_EQ(d["n"], n);
  EXPECT_TRUE(d["has_truth"]);
  // Per frame: the scale that undoes the half, and (almost) no error: the truth seen through
  // the depth maps is the tracks' exact point up to the depth's bilinear interpolation.
  for (int i = 0; i < n; ++i) {
    ASSERT_FALSE(d["scale"][i].is_null()) << i;
    EXPECT_NEAR(d["scale"][i].get<double>(), 2.0, 2e-3) << i;
    EXPECT_LT(d["error_mm"]["rmse"][i].get<double>(), 0.15) << i;
  }
  EXPECT_LT(d["metrics"]["ate_rmse_mm"].get<double>(), 1e-3);
  // Points: at the true world positions, each with its small error.
  const std::vector<float> xyz = Floats(d["points"]["xyz"]), err = Floats(d["points"]["error_mm"]);
  std::map<std::pair<int, int>, Eigen::Vector3d> truth;
  for (const TrackRow& t : tracks_)
    if (t.visible) truth[{t.frame, t.track_id}] = t.p_in_world;
  ASSERT_EQ(xyz.size(), 3 * truth.size());
  size_t k = 0, scored = 0;
  for (const auto& [key, p] : truth) {  // points.csv is in (frame, track) order too
    const Eigen::Vector3d got(xyz[3 * k], xyz[3 * k + 1], xyz[3 * k + 2]);
    EXPECT_LT((got - p).norm(), 2e-4) << "frame " << key.first << " track " << key.second;
    if (std::isfinite(err[k])) {
      ++scored;
      EXPECT_LT(err[k], 1.0) << "frame " << key.first << " track " << key.second;
    }
    ++k;
  }
  EXPECT_GT(scored, truth.size() * 9 / 10);
  // The surface: the true triangle's vertices, exactly (a rigid placement and a scale).
  const std::vector<float> sxyz = Floats(d["surface"]["xyz"]);
  ASSERT_EQ(sxyz.size(), static_cast<size_t>(9 * n));
  for (int i = 0; i < n; ++i) {
    ASSERT_EQ(d["surface"]["template"][i], 0);
    const int off = d["surface"]["offset"][i];
    for (int v = 0; v < 3; ++v) {
      const Eigen::Vector3d got(sxyz[3 * (off + v)], sxyz[3 * (off + v) + 1],
                                sxyz[3 * (off + v) + 2]);
      EXPECT_LT((got - vertices_[i].row(rest_.F(0, v)).transpose()).norm(), 2e-4) << i;
    }
  }
  // The trajectories: the estimate aligned onto the truth.
  const std::vector<float> tc = Floats(d["trajectory"]["true"]),
                           ec = Floats(d["trajectory"]["estimated"]);
  for (int i = 0; i < n; ++i)
    for (int a = 0; a < 3; ++a) {
      EXPECT_NEAR(tc[3 * i + a], poses_[i].world_from_cam.translation[a], 1e-6);
      EXPECT_NEAR(ec[3 * i + a], tc[3 * i + a], 1e-5);
    }
  // The true surface's wireframe: coarsened, its edges within its vertices, one set per frame.
  const int nv = d["truth_mesh"]["vertices"];
  EXPECT_GT(nv, in.truth_wireframe_vertices / 4);
  EXPECT_LT(nv, in.truth_wireframe_vertices * 2);
  EXPECT_LT(nv, rest_.num_vertices());
  EXPECT_EQ(Floats(d["truth_mesh"]["xyz"]).size(), static_cast<size_t>(3 * nv * n));
  // Thumbnails from the sequence, one per frame.
  ASSERT_EQ(d["thumbnails"].size(), static_cast<size_t>(n));
  EXPECT_TRUE(d["thumbnails"][0].is_string());
}

TEST_F(ReportFromTruth, WithoutTheSequenceTheEstimateStaysInItsOwnFrame) {
  nlohmann::json d;
  ASSERT_TRUE(Build(false, &d).ok());
  EXPECT_FALSE(d["has_truth"]);
  EXPECT_FALSE(d.contains("truth_mesh"));
  EXPECT_TRUE(d["error_mm"]["rmse"][0].is_null());
  // No run.yaml here: no frames to show, and the page says so.
  EXPECT_FALSE(d["notes"].empty());
  // The estimated camera centres are the run's own (the similarity of the truth).
  const std::vector<float> ec = Floats(d["trajectory"]["estimated"]);
  const Sim3 gauge{0.5,
                   Eigen::AngleAxisd(0.3, Eigen::Vector3d(1, 2, 3).normalized()).matrix(),
                   {0.1, -0.2, 0.3}};
  const Eigen::Vector3d c = gauge * poses_[3].world_from_cam.translation;
  for (int a = 0; a < 3; ++a) EXPECT_NEAR(ec[9 + a], c[a], 1e-5);
}

TEST_F(ReportFromTruth, ANodeCountThatIsNotTheTemplatesIsAnError) {
  nodes_[2].nodes = MatrixX3d::Zero(4, 3);
  std::string bin, index;
  FormatNodes(nodes_, &bin, &index);
  ASSERT_TRUE(WriteFileAtomic(dir_ / "run/map/nodes.bin", bin).ok());
  ASSERT_TRUE(WriteFileAtomic(dir_ / "run/map/nodes.csv", index).ok());
  nlohmann::json d;
  const Status st = Build(true, &d);
  ASSERT_FALSE(st.ok());
  EXPECT_NE(st.message().find("nodes.csv: frame 2 has 4 nodes"), std::string::npos) << st.message();
}

TEST(ReportCommand, RefusesToOverwriteAFileItDidNotWrite) {
  TempDir dir;
  ASSERT_TRUE(WriteFileAtomic(dir / "mine.html", "<html>my notes</html>").ok());
  nlohmann::json d = {{"format", "sdslam sweep report 1"}};
  const Status st = WriteReportPage(d, dir / "mine.html");
  ASSERT_FALSE(st.ok());
  EXPECT_NE(st.message().find("not an sdslam report"), std::string::npos) << st.message();
  EXPECT_EQ(testing::ReadAll(dir / "mine.html"), "<html>my notes</html>");
  // Its own page it replaces.
  ASSERT_TRUE(WriteReportPage(d, dir / "page.html").ok());
  EXPECT_TRUE(WriteReportPage(d, dir / "page.html").ok());
}

TEST(ReportCommand, NamesWhatIsWrong) {
  TempDir dir;
  auto r = testing::RunSdslam("report --run " + (dir / "nothing"));
  EXPECT_EQ(r.code, 1);
  EXPECT_NE(r.output.find("no such run folder"), std::string::npos) << r.output;
  r = testing::RunSdslam("report --sweep " + dir.path());
  EXPECT_EQ(r.code, 1);
  EXPECT_NE(r.output.find("not a sweep folder"), std::string::npos) << r.output;
  r = testing::RunSdslam("report --run a --sweep b");
  EXPECT_EQ(r.code, 2);
}

}  // namespace
}  // namespace sdslam
