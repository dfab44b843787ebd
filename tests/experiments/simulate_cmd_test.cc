// The `sdslam simulate` command line, run as a user would run it.
#include <gtest/gtest.h>

#include <cstdio>
#include <filesystem>
#include <opencv2/imgcodecs.hpp>
#include <string>

#include "tests/experiments/run_sdslam.h"
#include "tests/test_util.h"

namespace sdslam {
namespace {

using testing::Result;
using testing::RunSdslam;
using testing::TempDir;
using testing::WriteAll;

const char* kSmall = " --frames 3 --width 96 --height 72 --grid 21 --quiet";

TEST(SimulateCommand, HelpListsEveryOptionWithItsDefault) {
  const Result r = RunSdslam("simulate --help");
  EXPECT_EQ(r.code, 0);
  for (const char* opt : {"--scene", "--level", "--frames", "--seed", "--out", "--width",
                          "--height", "--texture", "--tools", "--noise"})
    EXPECT_NE(r.output.find(opt), std::string::npos) << opt;
  EXPECT_NE(r.output.find("--width INT=640"), std::string::npos) << r.output;
  const Result top = RunSdslam("--help");
  EXPECT_EQ(top.code, 0);
  EXPECT_NE(top.output.find("simulate"), std::string::npos);
}

TEST(SimulateCommand, ListScenesPrintsOneLineEach) {
  const Result r = RunSdslam("simulate --list-scenes");
  EXPECT_EQ(r.code, 0);
  for (const char* s : {"mandala ", "organ ", "heart ", "exploration "})
    EXPECT_NE(r.output.find(s), std::string::npos) << s;
}

TEST(SimulateCommand, WritesASequenceAndPrintsItsSummary) {
  TempDir dir;
  const Result r = RunSdslam("simulate --scene mandala --level 1 --out " + (dir / "seq") + kSmall);
  ASSERT_EQ(r.code, 0) << r.output;
  EXPECT_NE(r.output.find("3 frames 96x72"), std::string::npos) << r.output;
  for (const char* f :
       {"sequence.yaml", "calib.yaml", "times.txt", "images/000002.png", "groundtruth/poses.txt",
        "groundtruth/depth/000002.tiff", "groundtruth/masks/000002.png", "groundtruth/tracks.csv",
        "groundtruth/mesh/rest.ply", "groundtruth/mesh/vertices.bin", "groundtruth/lights.txt"})
    EXPECT_TRUE(std::filesystem::is_regular_file(dir / ("seq/" + std::string(f)))) << f;
  EXPECT_FALSE(std::filesystem::exists(dir / "seq.partial"));
  // Running again replaces the previous sequence.
  const Result again = RunSdslam("simulate --scene mandala --level 1 --frames 2 --out " +
                                 (dir / "seq") + " --width 96 --height 72 --grid 21 --quiet");
  ASSERT_EQ(again.code, 0) << again.output;
  EXPECT_FALSE(std::filesystem::exists(dir / "seq/images/000002.png"));
}

TEST(SimulateCommand, BadInputFailsClearly) {
  TempDir dir;
  Result r = RunSdslam("simulate --scene volcano --out " + (dir / "x") + kSmall);
  EXPECT_EQ(r.code, 2);
  EXPECT_NE(r.output.find("unknown scene 'volcano'"), std::string::npos) << r.output;
  r = RunSdslam("simulate --scene mandala --level 7 --out " + (dir / "x") + kSmall);
  EXPECT_EQ(r.code, 2);
  EXPECT_NE(r.output.find("level 7 out of range 0..4"), std::string::npos) << r.output;
  // An unwritable folder: its parent is a regular file.
  WriteAll(dir / "file", "x");
  r = RunSdslam("simulate --scene mandala --out " + (dir / "file/seq") + kSmall);
  EXPECT_EQ(r.code, 1);
  EXPECT_NE(r.output.find(dir / "file"), std::string::npos) << r.output;
  // An unreadable texture.
  WriteAll(dir / "tex.png", "this is not a png");
  r = RunSdslam("simulate --scene mandala --texture " + (dir / "tex.png") + " --out " +
                (dir / "y") + kSmall);
  EXPECT_EQ(r.code, 1);
  EXPECT_NE(r.output.find("tex.png: cannot read as an image"), std::string::npos) << r.output;
  r = RunSdslam("simulate --scene mandala --texture " + (dir / "none.png") + " --out " +
                (dir / "y") + kSmall);
  EXPECT_EQ(r.code, 1);
  EXPECT_NE(r.output.find("none.png: no such file"), std::string::npos) << r.output;
  // A folder that holds something else is not replaced.
  WriteAll(dir / "precious.txt", "keep");
  r = RunSdslam("simulate --scene mandala --out " + dir.path() + kSmall);
  EXPECT_EQ(r.code, 1);
  EXPECT_NE(r.output.find("refusing to replace"), std::string::npos) << r.output;
  EXPECT_TRUE(std::filesystem::exists(dir / "precious.txt"));
  r = RunSdslam("simulate --scene mandala --frames abc --out " + (dir / "z"));
  EXPECT_EQ(r.code, 2);
  EXPECT_NE(r.output.find("--frames"), std::string::npos);
}

TEST(SimulateCommand, UserTextureIsUsed) {
  TempDir dir;
  // A plain blue texture: the rendered cloth is blue.
  cv::Mat tex(64, 64, CV_8UC3, cv::Scalar(255, 0, 0));
  ASSERT_TRUE(cv::imwrite(dir / "blue.png", tex));
  const Result r = RunSdslam("simulate --scene mandala --no-noise --texture " + (dir / "blue.png") +
                             " --out " + (dir / "s") + kSmall);
  ASSERT_EQ(r.code, 0) << r.output;
  const cv::Mat img = cv::imread(dir / "s/images/000000.png");
  const cv::Scalar m = cv::mean(img(cv::Rect(30, 20, 36, 32)));
  EXPECT_GT(m[0], 100);
  EXPECT_LT(m[2], 10);
}

}  // namespace
}  // namespace sdslam
