// Regression tests for the defects hostile input found in the readers (issue 18): each input here
// crashed a reader, or passed through it into a silently wrong number, before the fix.
#include <gtest/gtest.h>

#include <cmath>
#include <string>

#include "core/camera.h"
#include "core/mesh.h"
#include "io/calib_io.h"
#include "io/csv.h"
#include "io/ply_io.h"
#include "io/run_io.h"
#include "io/text_io.h"
#include "io/tracks_io.h"
#include "tests/test_util.h"

namespace sdslam {
namespace {

using testing::TempDir;
using testing::WriteAll;

bool Contains(const Status& st, const std::string& text) {
  return st.message().find(text) != std::string::npos;
}

// Defect 1: a header that claims two billion vertices sized the mesh before reading (bad_alloc).
TEST(HostilePly, HugeCountsInTheHeaderAreAnErrorNotAnAllocation) {
  TempDir dir;
  const std::string ascii = dir / "huge.ply", binary = dir / "huge_bin.ply";
  WriteAll(ascii,
           "ply\nformat ascii 1.0\nelement vertex 2000000000\nproperty float x\nproperty float "
           "y\nproperty float z\nelement face 1\nproperty list uchar int vertex_indices\n"
           "end_header\n0 0 0\n");
  WriteAll(binary,
           "ply\nformat binary_little_endian 1.0\nelement vertex 3\nproperty float x\nproperty "
           "float y\nproperty float z\nelement face 4000000000\nproperty list uchar int "
           "vertex_indices\nend_header\n" +
               std::string(36, '\0'));
  for (const std::string& path : {ascii, binary}) {
    TriangleMesh m;
    const Status st = ReadPly(path, &m);
    ASSERT_FALSE(st.ok()) << path;
    EXPECT_TRUE(Contains(st, path)) << st.message();
    EXPECT_TRUE(Contains(st, "the header announces")) << st.message();
  }
}

TEST(HostilePly, NegativeCountsUnknownTypesAndBadIndicesAreErrors) {
  TempDir dir;
  const std::string head =
      "ply\nformat ascii 1.0\nelement vertex 3\nproperty float x\nproperty float y\nproperty "
      "float z\n";
  const std::string tri = "0 0 0\n1 0 0\n0 1 0\n";
  struct Case {
    std::string text, expect;
  } cases[] = {
      {"ply\nformat ascii 1.0\nelement vertex -3\nproperty float x\nend_header\n", "malformed"},
      {head + "element face 1\nproperty list uchar int vertex_indices\nend_header\n" + tri +
           "3 0 1 4294967296\n",
       "out of range"},
      {head + "element face 1\nproperty list uchar int vertex_indices\nend_header\n" + tri +
           "3 0 1 -1\n",
       "out of range"},
      {"ply\nformat ascii 1.0\nelement vertex 3\nproperty quaternion x\nend_header\n",
       "unknown property type"},
      {head + "element face 1\nproperty list uchar int vertex_indices\nend_header\n0 0 0\n1 0 "
              "0\n0 1e999 0\n3 0 1 2\n",
       "malformed vertex"},
  };
  for (const Case& c : cases) {
    WriteAll(dir / "m.ply", c.text);
    TriangleMesh m;
    const Status st = ReadPly(dir / "m.ply", &m);
    ASSERT_FALSE(st.ok()) << c.text;
    EXPECT_TRUE(Contains(st, c.expect)) << st.message();
  }
}

// Defect 5: a value too long for the formatter's buffer appended the raw buffer (NULs).
TEST(HostileNumbers, HugeValuesAreFormattedCompletely) {
  for (double v : {1e57, -1e57, 1e300, 1.7976931348623157e308}) {
    const std::string s = FormatFixed(v, 6);
    EXPECT_EQ(s.find('\0'), std::string::npos);
    double back = 0;
    ASSERT_TRUE(ParseDouble(s, &back)) << s;
    EXPECT_NEAR(back / v, 1.0, 1e-12) << s;
  }
  EXPECT_EQ(FormatFixed(1.25, 2), "1.25");
}

TEST(HostileNumbers, TimestampsMustBeFiniteBoundedAndIncreasing) {
  TempDir dir;
  struct Case {
    std::string text, expect;
  } cases[] = {{"0\n1e57\n", ":2: timestamp 1e+57 is out of range"},
               {"0\n0.1\n0.1\n", ":3: timestamp 0.1 does not increase"},
               {"0\n0.2\n0.1\n", ":3: timestamp 0.1 does not increase"},
               {"0\nnan\n", ":2: not a timestamp"}};
  for (const Case& c : cases) {
    WriteAll(dir / "times.txt", c.text);
    std::vector<double> t;
    const Status st = ReadTimes(dir / "times.txt", &t);
    ASSERT_FALSE(st.ok()) << c.text;
    EXPECT_TRUE(Contains(st, c.expect)) << st.message();
  }
}

// Defect 7: absurd calibrations passed the check and the run then never initialised.
TEST(HostileCalibration, AbsurdValuesAreRejectedWithTheReason) {
  TempDir dir;
  const std::string base =
      "%YAML:1.0\n---\nCamera.width: 640\nCamera.height: 480\nCamera.fps: 30\n";
  struct Case {
    std::string keys, expect;
  } cases[] = {
      {"Camera.fx: .inf\nCamera.fy: 500\nCamera.cx: 320\nCamera.cy: 240\n", "focal lengths"},
      {"Camera.fx: 1e308\nCamera.fy: 1e308\nCamera.cx: 320\nCamera.cy: 240\n", "focal lengths"},
      {"Camera.fx: 500\nCamera.fy: 500\nCamera.cx: 1e20\nCamera.cy: 240\n", "principal point"},
      {"Camera.fx: 500\nCamera.fy: 500\nCamera.cx: 320\nCamera.cy: 240\nCamera.k1: .nan\n",
       "distortion"},
      {"Camera.fx: 500\nCamera.fy: 500\nCamera.cx: 320\nCamera.cy: 240\nCamera.k2: -.inf\n",
       "distortion"},
  };
  for (const Case& c : cases) {
    WriteAll(dir / "calib.yaml", base + c.keys);
    Camera cam;
    const Status st = ReadCalib(dir / "calib.yaml", &cam);
    ASSERT_FALSE(st.ok()) << c.keys;
    EXPECT_TRUE(Contains(st, c.expect)) << st.message();
    EXPECT_TRUE(Contains(st, dir / "calib.yaml")) << st.message();
  }
  for (const char* fps : {".inf", "1e-300", "0"}) {
    WriteAll(dir / "calib.yaml",
             std::string("%YAML:1.0\n---\nCamera.width: 640\nCamera.height: 480\nCamera.fx: "
                         "500\nCamera.fy: 500\nCamera.cx: 320\nCamera.cy: 240\nCamera.fps: ") +
                 fps + "\n");
    Camera cam;
    const Status st = ReadCalib(dir / "calib.yaml", &cam);
    EXPECT_FALSE(st.ok()) << fps;
    EXPECT_TRUE(Contains(st, "fps must be within")) << st.message();
  }
  // Documents on which OpenCV 4.6's FileStorage never returns (found by libFuzzer; the reader
  // now parses with yaml-cpp): an error naming the file, at once.
  for (const std::string& text :
       {std::string("%YAML:1.0\n---%YAML:1.0\n%-%-\n\n# C# Cameraam iGen"),
        std::string("%YAML:1.0\n---\n#36\n Camera intri\x92\x8c\x96\x9c\x8c\x9e\xd1\x66\xce"
                    "\xc5\xdf\xcf\xd1\xcf\xf6\x43%YAML:1.\n0---\n#36\n Carinsicsa.p1: 0.0\n"
                    "Camera.p2: 0.0\nCWmeAML:1.0\n---\n#36\n Cameraame2a--\n#am.p-: 0.0\n"
                    "CameAML:1.0\n---\nera.fx: 38.4\nps: 3-\n\n\n\n\n\n\n\n\ninsic")}) {
    WriteAll(dir / "calib.yaml", text);
    Camera cam;
    const Status st = ReadCalib(dir / "calib.yaml", &cam);
    ASSERT_FALSE(st.ok());
    EXPECT_TRUE(Contains(st, dir / "calib.yaml")) << st.message();
  }
  // A real camera passes: the bounds are generous.
  Camera ok = MakeDefaultCamera(640, 480, 30);
  ok.k1 = -0.3;
  ok.cx = 700;  // far off-centre, still plausible
  std::string why;
  EXPECT_TRUE(ok.Check(&why)) << why;
}

// Defect 8: 4294967296 became frame 0.
TEST(HostileCsv, IndicesThatOverflowAnIntAreErrors) {
  TempDir dir;
  WriteAll(dir / "frames.csv",
           "frame,timestamp,state,keyframe,n_tracked,n_inliers,n_map_points,ms_total\n"
           "4294967296,0.0,OK,1,10,10,10,1.0\n");
  std::vector<RunFrameRow> frames;
  Status st = ReadFramesCsv(dir / "frames.csv", &frames);
  ASSERT_FALSE(st.ok());
  EXPECT_TRUE(Contains(st, "frames.csv:2: column 'frame' value 4294967296 out of range"))
      << st.message();
  WriteAll(dir / "points.csv", "frame,point_id,u,v,x,y,z\n-1,0,1,1,0,0,1\n");
  std::vector<RunPointRow> points;
  st = ReadPointsCsv(dir / "points.csv", &points);
  ASSERT_FALSE(st.ok());
  EXPECT_TRUE(Contains(st, "out of range")) << st.message();
  WriteAll(dir / "tracks.csv",
           "frame,track_id,u,v,visible,x,y,z\n4294967296,0,1.0,1.0,1,0.0,0.0,1.0\n");
  std::vector<TrackRow> tracks;
  st = ReadTracksCsv(dir / "tracks.csv", &tracks);
  ASSERT_FALSE(st.ok());
  EXPECT_TRUE(Contains(st, "tracks.csv:2")) << st.message();
}

}  // namespace
}  // namespace sdslam
