// Frame sources: an image folder is read in name order with the calibration's frame rate and
// size checks; a missing calibration or an empty folder is an error that names it.
#include "experiments/frame_source.h"

#include <gtest/gtest.h>

#include <filesystem>
#include <opencv2/imgcodecs.hpp>

#include "io/calib_io.h"
#include "tests/test_util.h"

namespace sdslam {
namespace {

TEST(FrameSource, ImageFolderInNameOrderWithTheCalibrationsClock) {
  testing::TempDir dir;
  std::filesystem::create_directories(dir / "imgs");
  // Written out of order; read sorted by name.
  for (int i : {2, 0, 1}) {
    cv::Mat img(48, 64, CV_8UC3, cv::Scalar(10 * i, 20, 30));
    ASSERT_TRUE(cv::imwrite(dir / ("imgs/f" + std::to_string(i) + ".png"), img));
  }
  const Camera cam = MakeDefaultCamera(64, 48, 25);
  ASSERT_TRUE(WriteCalib(dir / "calib.yaml", cam).ok());
  std::unique_ptr<FrameSource> src;
  ASSERT_TRUE(OpenImageFolderSource(dir / "imgs", dir / "calib.yaml", &src).ok());
  EXPECT_EQ(src->num_frames(), 3);
  EXPECT_EQ(src->camera().width, 64);
  for (int i = 0; i < 3; ++i) {
    SourceFrame f;
    bool got = false;
    ASSERT_TRUE(src->Next(&f, &got).ok());
    ASSERT_TRUE(got);
    EXPECT_EQ(f.index, i);
    EXPECT_NEAR(f.timestamp, i / 25.0, 1e-12);
    EXPECT_EQ(f.image.at<cv::Vec3b>(0, 0)[0], 10 * i) << f.name;
    std::string stem = "f";  // (appended: GCC 12 warns spuriously on "f" + to_string here)
    stem.append(std::to_string(i));
    EXPECT_NE(f.name.find(stem), std::string::npos);
    EXPECT_TRUE(f.mask.empty());
  }
  SourceFrame f;
  bool got = true;
  ASSERT_TRUE(src->Next(&f, &got).ok());
  EXPECT_FALSE(got) << "the end";
}

TEST(FrameSource, ErrorsNameTheFileOrFolder) {
  testing::TempDir dir;
  std::filesystem::create_directories(dir / "empty");
  const Camera cam = MakeDefaultCamera(64, 48, 25);
  ASSERT_TRUE(WriteCalib(dir / "calib.yaml", cam).ok());
  std::unique_ptr<FrameSource> src;
  Status st = OpenImageFolderSource(dir / "empty", dir / "calib.yaml", &src);
  EXPECT_FALSE(st.ok());
  EXPECT_NE(st.message().find("empty"), std::string::npos) << st.message();
  st = OpenImageFolderSource(dir / "empty", dir / "nope.yaml", &src);
  EXPECT_FALSE(st.ok());
  EXPECT_NE(st.message().find("nope.yaml"), std::string::npos) << st.message();
  st = OpenVideoSource(dir / "missing.avi", dir / "calib.yaml", &src);
  EXPECT_FALSE(st.ok());
  EXPECT_NE(st.message().find("missing.avi"), std::string::npos) << st.message();
  st = OpenSequenceSource(dir / "noseq", false, &src);
  EXPECT_FALSE(st.ok());
  EXPECT_NE(st.message().find("noseq"), std::string::npos) << st.message();
}

}  // namespace
}  // namespace sdslam
