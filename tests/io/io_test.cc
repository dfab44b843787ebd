// Tests of the text and binary formats: TUM poses, tracks.csv, PLY, times, YAML, atomic writes.
#include <filesystem>

#include <gtest/gtest.h>

#include <limits>

#include "core/random.h"
#include "io/atomic_file.h"
#include "io/ply_io.h"
#include "io/text_io.h"
#include "io/tracks_io.h"
#include "io/tum_io.h"
#include "io/yaml_writer.h"
#include "tests/test_util.h"

namespace sdslam {
namespace {

using testing::ReadAll;
using testing::TempDir;
using testing::WriteAll;

TEST(TumIo, RoundTripsPosesToNanometres) {
  TempDir dir;
  Rng rng(5);
  std::string text = "# comment\n";
  std::vector<Rigid3d> poses;
  for (int i = 0; i < 20; ++i) {
    Eigen::Quaterniond q(rng.Gaussian(), rng.Gaussian(), rng.Gaussian(), rng.Gaussian());
    poses.push_back(
        Rigid3d(q.normalized(), Eigen::Vector3d(rng.Gaussian(), rng.Gaussian(), rng.Gaussian())));
    text += FormatTumLine(i / 30.0, poses.back());
  }
  WriteAll(dir / "poses.txt", text);
  std::vector<StampedPose> read;
  ASSERT_TRUE(ReadTumTrajectory(dir / "poses.txt", &read).ok());
  ASSERT_EQ(read.size(), poses.size());
  for (size_t i = 0; i < poses.size(); ++i) {
    EXPECT_NEAR(read[i].timestamp, i / 30.0, 1e-6);
    EXPECT_LT((read[i].world_from_cam.translation - poses[i].translation).norm(), 1e-8);
    EXPECT_LT(read[i].world_from_cam.rotation.angularDistance(poses[i].rotation), 1e-8);
  }
}

TEST(TumIo, MalformedLinesNameFileAndLine) {
  TempDir dir;
  WriteAll(dir / "bad.txt", "0 0 0 0 0 0 0 1\n0.1 0 0 x 0 0 0 1\n");
  std::vector<StampedPose> read;
  Status st = ReadTumTrajectory(dir / "bad.txt", &read);
  ASSERT_FALSE(st.ok());
  EXPECT_NE(st.message().find("bad.txt:2"), std::string::npos) << st.message();
  WriteAll(dir / "short.txt", "0 0 0 0 0 0 1\n");
  st = ReadTumTrajectory(dir / "short.txt", &read);
  ASSERT_FALSE(st.ok());
  EXPECT_NE(st.message().find("expected 8"), std::string::npos);
}

TEST(TracksIo, RoundTripsAndRejectsBadFiles) {
  TempDir dir;
  std::string text = kTracksHeader;
  TrackRow r;
  r.frame = 3;
  r.track_id = 17;
  r.uv = {123.4567891, 45.25};
  r.visible = true;
  r.p_in_world = {0.123456789, -0.5, 0.75};
  AppendTrackRow(&text, r);
  WriteAll(dir / "tracks.csv", text);
  std::vector<TrackRow> rows;
  ASSERT_TRUE(ReadTracksCsv(dir / "tracks.csv", &rows).ok());
  ASSERT_EQ(rows.size(), 1u);
  EXPECT_EQ(rows[0].frame, 3);
  EXPECT_EQ(rows[0].track_id, 17);
  EXPECT_NEAR(rows[0].uv.x(), 123.4567891, 1e-6);
  EXPECT_TRUE(rows[0].visible);
  EXPECT_NEAR(rows[0].p_in_world.x(), 0.123456789, 1e-9);

  WriteAll(dir / "hdr.csv", "frame,track,u,v,visible,x,y,z\n0,0,1,1,1,0,0,1\n");
  Status st = ReadTracksCsv(dir / "hdr.csv", &rows);
  ASSERT_FALSE(st.ok());
  EXPECT_NE(st.message().find("hdr.csv"), std::string::npos);
  EXPECT_NE(st.message().find("track_id"), std::string::npos);
  WriteAll(dir / "cols.csv", std::string(kTracksHeader) + "0,0,1,1,1,0,0\n");
  st = ReadTracksCsv(dir / "cols.csv", &rows);
  ASSERT_FALSE(st.ok());
  EXPECT_NE(st.message().find("cols.csv:2"), std::string::npos);
}

TEST(PlyIo, RoundTripsAMeshWithTextureCoordinates) {
  TempDir dir;
  const TriangleMesh m =
      MakeGridMesh(4, 3, [](double u, double v) { return Eigen::Vector3d(u, v, 0.5 * u * v); });
  ASSERT_TRUE(WritePly(dir / "m.ply", m).ok());
  TriangleMesh r;
  ASSERT_TRUE(ReadPly(dir / "m.ply", &r).ok());
  ASSERT_EQ(r.num_vertices(), m.num_vertices());
  ASSERT_EQ(r.num_faces(), m.num_faces());
  EXPECT_LT((r.V - m.V).cwiseAbs().maxCoeff(), 1e-6);
  EXPECT_LT((r.UV - m.UV).cwiseAbs().maxCoeff(), 1e-6);
  EXPECT_EQ(r.F, m.F);
  // Truncated body.
  const std::string text = ReadAll(dir / "m.ply");
  WriteAll(dir / "t.ply", text.substr(0, text.size() - 20));
  Status st = ReadPly(dir / "t.ply", &r);
  ASSERT_FALSE(st.ok());
  EXPECT_NE(st.message().find("t.ply"), std::string::npos);
  WriteAll(dir / "x.ply", "not a ply\n");
  EXPECT_FALSE(ReadPly(dir / "x.ply", &r).ok());
}

TEST(TextIo, TimesAndNumbers) {
  TempDir dir;
  WriteAll(dir / "times.txt", FormatTimes({0, 1.0 / 30, 2.0 / 30}));
  std::vector<double> t;
  ASSERT_TRUE(ReadTimes(dir / "times.txt", &t).ok());
  ASSERT_EQ(t.size(), 3u);
  EXPECT_NEAR(t[2], 2.0 / 30, 1e-6);
  WriteAll(dir / "bad.txt", "0.0\nabc\n");
  Status st = ReadTimes(dir / "bad.txt", &t);
  ASSERT_FALSE(st.ok());
  EXPECT_NE(st.message().find("bad.txt:2"), std::string::npos);
  double d;
  EXPECT_TRUE(ParseDouble(" 1.5e-3 ", &d));
  EXPECT_DOUBLE_EQ(d, 1.5e-3);
  EXPECT_FALSE(ParseDouble("1.5x", &d));
  EXPECT_FALSE(ParseDouble("nan", &d));
  EXPECT_EQ(FormatFixed(-0.0000001, 6), "0.000000");
  EXPECT_EQ(FormatDouble(512, 10), "512.0");
}

TEST(YamlWriter, QuotesWhatWouldBeAmbiguous) {
  YamlWriter q;
  q.Comment("marker");
  q.Value("plain", "mandala");
  q.Value("word", "yes");
  q.Value("number", "1.5");
  q.Value("colon", "a: b");
  q.Value("quote", "say \"hi\"");
  q.Value("empty", "");
  EXPECT_EQ(q.str(),
            "# marker\nplain: mandala\nword: \"yes\"\nnumber: \"1.5\"\ncolon: \"a: b\"\n"
            "quote: \"say \\\"hi\\\"\"\nempty: \"\"\n");
  YamlWriter y;
  y.Value("a", 1);
  y.BeginMap("m");
  y.Value("b", 2.5);
  y.EndMap();
  y.BeginList("l");
  y.BeginItem();
  y.Value("c", "x");
  y.Value("d", true);
  y.EndItem();
  y.EndList();
  EXPECT_EQ(y.str(), "a: 1\nm:\n  b: 2.5\nl:\n  - c: x\n    d: true\n");
  YamlWriter nf;  // non-finite numbers in YAML's spelling, not printf's
  nf.Value("p", std::numeric_limits<double>::infinity());
  nf.Value("n", -std::numeric_limits<double>::infinity());
  nf.Value("q", std::numeric_limits<double>::quiet_NaN());
  nf.Numbers("v", {1.0, std::numeric_limits<double>::infinity()});
  EXPECT_EQ(nf.str(), "p: .inf\nn: -.inf\nq: .nan\nv: [1.0, .inf]\n");
}

TEST(AtomicFile, LeavesNothingBehindWithoutCommit) {
  TempDir dir;
  {
    AtomicFile f;
    ASSERT_TRUE(f.Open(dir / "out.txt").ok());
    f.Write("partial");
  }
  EXPECT_FALSE(std::filesystem::exists(dir / "out.txt"));
  EXPECT_FALSE(std::filesystem::exists(dir / "out.txt.tmp"));
  ASSERT_TRUE(WriteFileAtomic(dir / "out.txt", "whole").ok());
  EXPECT_EQ(ReadAll(dir / "out.txt"), "whole");
  EXPECT_FALSE(std::filesystem::exists(dir / "out.txt.tmp"));
  // A folder that cannot exist (its parent is a file) is reported by name.
  Status st = WriteFileAtomic(dir / "out.txt/inner.txt", "x");
  ASSERT_FALSE(st.ok());
  EXPECT_NE(st.message().find("inner.txt"), std::string::npos);
  st = MakeDirectories(dir / "out.txt/sub");
  ASSERT_FALSE(st.ok());
  EXPECT_NE(st.message().find("sub"), std::string::npos);
}

}  // namespace
}  // namespace sdslam
