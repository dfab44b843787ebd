// sdslam segment and run --mask as a user runs them: masks written in the sequence's
// convention with scores against its ground truth, the CNN's masks used by a run, and bad
// providers refused with their name.
#include <gtest/gtest.h>

#include <nlohmann/json.hpp>

#include <filesystem>

#include <opencv2/imgcodecs.hpp>

#include "tests/experiments/run_sdslam.h"
#include "tests/test_util.h"

namespace sdslam {
namespace {

using testing::ReadAll;
using testing::RunSdslam;

TEST(SegmentCommand, ScoresTheSegmenterAndRunUsesItsMasks) {
  testing::TempDir dir;
  const std::string seq = dir.path() + "/seq";
  ASSERT_EQ(RunSdslam("simulate --scene heart --tools 2 --tool-size 1.8 --tool-span 0.9 "
                      "--tool-textured --frames 16 --width 320 --height 240 --seed 3100 --quiet "
                      "--out " +
                      seq)
                .code,
            0);
  testing::Result r =
      RunSdslam("segment --quiet --sequence " + seq + " --out " + dir.path() + "/seg");
  ASSERT_EQ(r.code, 0) << r.output;
  const nlohmann::json m = nlohmann::json::parse(ReadAll(dir.path() + "/seg/metrics.json"));
  EXPECT_GT(m["iou"].get<double>(), 0.8) << m.dump();
  EXPECT_GT(m["recall"].get<double>(), 0.9);
  EXPECT_GT(m["tool_fraction_true"].get<double>(), 0.01);
  const cv::Mat mask = cv::imread(dir.path() + "/seg/masks/000010.png", cv::IMREAD_UNCHANGED);
  ASSERT_FALSE(mask.empty());
  EXPECT_EQ(mask.type(), CV_8UC1);
  EXPECT_EQ(mask.size(), cv::Size(320, 240));
  // A run with the CNN's masks and the bright filter: recorded in run.yaml.
  r = RunSdslam("run --quiet --sequential --sequence " + seq + " --mask cnn,bright --out " +
                dir.path() + "/run");
  ASSERT_EQ(r.code, 0) << r.output;
  const std::string yaml = ReadAll(dir.path() + "/run/run.yaml");
  EXPECT_NE(yaml.find("providers: \"cnn,bright\""), std::string::npos) << yaml.substr(0, 2000);
  EXPECT_NE(yaml.find("model.onnx"), std::string::npos);
  // Bad providers and models: usage errors naming them, nothing written.
  r = RunSdslam("run --quiet --sequence " + seq + " --mask cnn,laser --out " + dir.path() + "/x");
  EXPECT_EQ(r.code, 2);
  EXPECT_NE(r.output.find("laser"), std::string::npos) << r.output;
  r = RunSdslam("run --quiet --sequence " + seq + " --mask none,gt --out " + dir.path() + "/x");
  EXPECT_EQ(r.code, 2);
  r = RunSdslam("segment --quiet --sequence " + seq + " --model " + dir.path() + "/nomodel --out " +
                dir.path() + "/x");
  EXPECT_EQ(r.code, 1);
  EXPECT_NE(r.output.find("nomodel"), std::string::npos) << r.output;
  EXPECT_FALSE(std::filesystem::exists(dir.path() + "/x"));
}

}  // namespace
}  // namespace sdslam
