#include "io/calib_io.h"

#include <gtest/gtest.h>

#include "tests/test_util.h"

namespace sdslam {
namespace {

using testing::TempDir;
using testing::WriteAll;

TEST(CalibIo, RoundTripsAndReadsOrbSlamStyleFiles) {
  TempDir dir;
  Camera c = MakeDefaultCamera(320, 240, 25);
  c.k1 = -0.1;
  ASSERT_TRUE(WriteCalib(dir / "calib.yaml", c).ok());
  Camera r;
  ASSERT_TRUE(ReadCalib(dir / "calib.yaml", &r).ok());
  EXPECT_DOUBLE_EQ(r.fx, c.fx);
  EXPECT_DOUBLE_EQ(r.cy, c.cy);
  EXPECT_DOUBLE_EQ(r.k1, -0.1);
  EXPECT_EQ(r.width, 320);
  EXPECT_DOUBLE_EQ(r.fps, 25);
  // A DefSLAM-style settings file with extra keys and no distortion keys.
  WriteAll(dir / "user.yaml",
           "%YAML:1.0\nCamera.fx: 400.5\nCamera.fy: 401\nCamera.cx: 320\nCamera.cy: 240\n"
           "Camera.width: 640\nCamera.height: 480\nORBextractor.nFeatures: "
           "1000\nViewer.KeyFrameSize: 0.05\n");
  ASSERT_TRUE(ReadCalib(dir / "user.yaml", &r).ok());
  EXPECT_DOUBLE_EQ(r.fx, 400.5);
  EXPECT_DOUBLE_EQ(r.k2, 0);
  EXPECT_DOUBLE_EQ(r.fps, 30);
}

TEST(CalibIo, ErrorsNameTheFileAndTheKey) {
  TempDir dir;
  WriteAll(dir / "nofx.yaml",
           "%YAML:1.0\nCamera.fy: 401\nCamera.cx: 320\nCamera.cy: 240\nCamera.width: "
           "640\nCamera.height: 480\n");
  Camera r;
  Status st = ReadCalib(dir / "nofx.yaml", &r);
  ASSERT_FALSE(st.ok());
  EXPECT_NE(st.message().find("nofx.yaml"), std::string::npos);
  EXPECT_NE(st.message().find("Camera.fx"), std::string::npos);

  st = ReadCalib(dir / "missing.yaml", &r);
  ASSERT_FALSE(st.ok());
  EXPECT_NE(st.message().find("missing.yaml"), std::string::npos);

  WriteAll(dir / "broken.yaml", "%YAML:1.0\nCamera.fx: [1, 2\n  : : :\n");
  st = ReadCalib(dir / "broken.yaml", &r);
  ASSERT_FALSE(st.ok());
  EXPECT_NE(st.message().find("broken.yaml"), std::string::npos);

  WriteAll(dir / "text.yaml",
           "%YAML:1.0\nCamera.fx: abc\nCamera.fy: 401\nCamera.cx: 320\nCamera.cy: "
           "240\nCamera.width: 640\nCamera.height: 480\n");
  st = ReadCalib(dir / "text.yaml", &r);
  ASSERT_FALSE(st.ok());
  EXPECT_NE(st.message().find("Camera.fx"), std::string::npos);

  WriteAll(dir / "zero.yaml",
           "%YAML:1.0\nCamera.fx: 0\nCamera.fy: 401\nCamera.cx: 320\nCamera.cy: 240\nCamera.width: "
           "640\nCamera.height: 480\n");
  st = ReadCalib(dir / "zero.yaml", &r);
  ASSERT_FALSE(st.ok());
  EXPECT_NE(st.message().find("focal"), std::string::npos);
}

}  // namespace
}  // namespace sdslam
