// The mask providers on images whose answer is known: the border band and dark pixels, the
// bright filter's threshold, their union, bad input; and the CNN provider run through OpenCV's
// dnn on the shipped segmenter (a drawn tool found, a tool-free texture left alone).
#include "slam/masking/masks.h"

#include <cmath>
#include <filesystem>
#include <fstream>

#include <gtest/gtest.h>

#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "io/sequence.h"
#include "sim/synthesize.h"
#include "tests/test_util.h"

namespace sdslam {
namespace {

TEST(BorderFilter, MasksTheBandAndTheDarkPixels) {
  BorderFilterOptions o;
  o.top = 2;
  o.bottom = 3;
  o.left = 4;
  o.right = 5;
  cv::Mat img(20, 30, CV_8UC3, cv::Scalar(100, 100, 100));
  img.at<cv::Vec3b>(10, 10) = cv::Vec3b(5, 5, 5);
  cv::Mat m;
  ASSERT_TRUE(MakeBorderFilter(o)->Compute(img, &m).ok());
  ASSERT_EQ(m.type(), CV_8UC1);
  EXPECT_EQ(cv::countNonZero(m), 20 * 30 - (20 - 5) * (30 - 9));
  EXPECT_EQ(m.at<uint8_t>(1, 15), 255);
  EXPECT_EQ(m.at<uint8_t>(2, 15), 0);
  EXPECT_EQ(m.at<uint8_t>(16, 15), 0);
  EXPECT_EQ(m.at<uint8_t>(17, 15), 255);
  EXPECT_EQ(m.at<uint8_t>(10, 3), 255);
  EXPECT_EQ(m.at<uint8_t>(10, 25), 255);
  EXPECT_EQ(m.at<uint8_t>(10, 24), 0);
  EXPECT_EQ(m.at<uint8_t>(10, 10), 0) << "dark pixels only with dark_threshold";
  o.dark_threshold = 10;
  ASSERT_TRUE(MakeBorderFilter(o)->Compute(img, &m).ok());
  EXPECT_EQ(m.at<uint8_t>(10, 10), 255);
  // Bands wider than the image: all masked, no crash.
  o.left = o.right = 100;
  ASSERT_TRUE(MakeBorderFilter(o)->Compute(img, &m).ok());
  EXPECT_EQ(cv::countNonZero(m), 600);
}

TEST(BrightFilter, MasksPixelsAtOrAboveTheThresholdAndUnionsWithOthers) {
  cv::Mat img(10, 10, CV_8UC1, cv::Scalar(100));
  img.at<uint8_t>(3, 3) = 240;
  img.at<uint8_t>(4, 4) = 239;
  std::vector<std::unique_ptr<MaskProvider>> p;
  p.push_back(MakeBrightFilter(BrightFilterOptions()));
  cv::Mat m;
  ASSERT_TRUE(CombinedMask(p, img, &m).ok());
  EXPECT_EQ(cv::countNonZero(m), 1);
  EXPECT_EQ(m.at<uint8_t>(3, 3), 255);
  BorderFilterOptions b;
  b.top = 1;
  p.push_back(MakeBorderFilter(b));
  ASSERT_TRUE(CombinedMask(p, img, &m).ok());
  EXPECT_EQ(cv::countNonZero(m), 11);
  EXPECT_TRUE(CombinedMask({}, img, &m).ok());
  EXPECT_TRUE(m.empty());
  EXPECT_FALSE(p[0]->Compute(cv::Mat(), &m).ok());
  EXPECT_FALSE(p[0]->Compute(cv::Mat(4, 4, CV_32FC1), &m).ok());
  BrightFilterOptions bad;
  bad.threshold = 0;
  std::string why;
  EXPECT_FALSE(bad.Check(&why));
  EXPECT_NE(why.find("threshold"), std::string::npos);
}

// The shipped segmenter through OpenCV's dnn on frames rendered with seeds it was not trained
// on: the tools found (pixel IoU against the exact masks), a tool-free sequence left alone.
TEST(ToolSegmenter, FindsRenderedToolsAndLeavesToolFreeFramesAlone) {
  ToolSegmenter s;
  const Status st =
      LoadToolSegmenter(std::string(SDSLAM_SOURCE_DIR) + "/assets/models/tool_segmenter", &s);
  ASSERT_TRUE(st.ok()) << st.message();
  auto render = [](int tools, uint64_t seed, const cv::Mat& texture = cv::Mat()) {
    SceneOptions o;
    o.texture = texture;
    o.scene = "heart";
    o.frames = 24;
    o.width = 320;
    o.height = 240;
    o.seed = seed;
    o.tools = tools;
    o.tool_style.size = 1.6;
    o.tool_style.span = 0.9;
    o.tool_style.textured = true;
    o.num_tracks = 10;
    MemorySequence seq;
    EXPECT_TRUE(SynthesizeSequence(o, &seq, nullptr, nullptr).ok());
    return seq;
  };
  const MemorySequence with = render(2, 3001), without = render(0, 3002);
  long tp = 0, u = 0, masked = 0, pixels = 0;
  for (const FrameSample& f : with.frames) {
    const cv::Mat p = ToolProbability(&s, f.image) > s.threshold, t = f.mask > 0;
    tp += cv::countNonZero(p & t);
    u += cv::countNonZero(p | t);
  }
  for (const FrameSample& f : without.frames) {
    masked += cv::countNonZero(ToolProbability(&s, f.image) > s.threshold);
    pixels += static_cast<long>(f.image.total());
  }
  ASSERT_GT(u, 0);
  std::printf("  held-out heart: IoU %.3f; tool-free frames: %.4f masked\n",
              static_cast<double>(tp) / u, static_cast<double>(masked) / pixels);
  EXPECT_GT(static_cast<double>(tp) / u, 0.9);
  EXPECT_LT(static_cast<double>(masked) / pixels, 0.01);
  // A photograph printed on the surface, never a training texture (the training script holds
  // it out): the tools still found, the photograph's dark and bright regions mostly left alone.
  const std::string photo = "/usr/share/matplotlib/mpl-data/sample_data/grace_hopper.jpg";
  const cv::Mat texture = cv::imread(photo, cv::IMREAD_COLOR);
  if (texture.empty()) {
    std::printf("  %s not found (python3-matplotlib): the photograph case is not checked\n",
                photo.c_str());
  } else {
    const MemorySequence printed = render(2, 3003, texture);
    long ptp = 0, pu = 0;
    for (const FrameSample& f : printed.frames) {
      const cv::Mat p = ToolProbability(&s, f.image) > s.threshold, t = f.mask > 0;
      ptp += cv::countNonZero(p & t);
      pu += cv::countNonZero(p | t);
    }
    ASSERT_GT(pu, 0);
    std::printf("  held-out heart printed with a photograph: IoU %.3f\n",
                static_cast<double>(ptp) / pu);
    EXPECT_GT(static_cast<double>(ptp) / pu, 0.9);
  }
  // The provider with threshold 0 uses the model's own (chosen by the training script on
  // validation frames and written to model.yaml); an explicit one overrides it.
  {
    std::printf("  the model's threshold: %.2f\n", s.threshold);
    EXPECT_GT(s.threshold, 0.5) << "the shipped model.yaml names its calibrated threshold";
    EXPECT_LT(s.threshold, 1.0);
    const cv::Mat& img = with.frames[12].image;
    const cv::Mat p = ToolProbability(&s, img);
    ToolSegmenter copy;
    ASSERT_TRUE(
        LoadToolSegmenter(std::string(SDSLAM_SOURCE_DIR) + "/assets/models/tool_segmenter", &copy)
            .ok());
    CnnMaskOptions own;
    const auto by_model = MakeCnnMask(std::move(copy), own);
    cv::Mat m;
    ASSERT_TRUE(by_model->Compute(img, &m).ok());
    // The thresholded probability, then only its components that reach the frame's edge.
    auto edge_kept = [](const cv::Mat& raw, int margin) {
      cv::Mat k = raw.clone();
      KeepEdgeComponents(margin, &k);
      return k;
    };
    EXPECT_EQ(cv::countNonZero(m != edge_kept(p > s.threshold, own.edge_margin)), 0);
    ASSERT_TRUE(
        LoadToolSegmenter(std::string(SDSLAM_SOURCE_DIR) + "/assets/models/tool_segmenter", &copy)
            .ok());
    CnnMaskOptions low;
    low.threshold = 0.1;
    ASSERT_TRUE(MakeCnnMask(std::move(copy), low)->Compute(img, &m).ok());
    EXPECT_EQ(cv::countNonZero(m != edge_kept(p > 0.1, low.edge_margin)), 0);
    EXPECT_GT(cv::countNonZero(p > 0.1), cv::countNonZero(p > s.threshold));
    // Without the edge rule, the thresholded probability as it is.
    ASSERT_TRUE(
        LoadToolSegmenter(std::string(SDSLAM_SOURCE_DIR) + "/assets/models/tool_segmenter", &copy)
            .ok());
    low.edge_margin = -1;
    ASSERT_TRUE(MakeCnnMask(std::move(copy), low)->Compute(img, &m).ok());
    EXPECT_EQ(cv::countNonZero(m != (p > 0.1)), 0);
  }
  // Bad model folders are named.
  ToolSegmenter bad;
  testing::TempDir dir;
  const Status b = LoadToolSegmenter(dir.path(), &bad);
  EXPECT_FALSE(b.ok());
  EXPECT_NE(b.message().find("model.yaml"), std::string::npos) << b.message();
  // The model file instead of its folder: said so.
  const Status f = LoadToolSegmenter(
      std::string(SDSLAM_SOURCE_DIR) + "/assets/models/tool_segmenter/model.onnx", &bad);
  EXPECT_FALSE(f.ok());
  EXPECT_NE(f.message().find("not a segmenter folder"), std::string::npos) << f.message();
  // A model.yaml whose threshold is not a probability.
  testing::TempDir copy;
  const std::string shipped = std::string(SDSLAM_SOURCE_DIR) + "/assets/models/tool_segmenter";
  std::filesystem::copy_file(shipped + "/model.onnx", copy.path() + "/model.onnx");
  // The copy's model.yaml: the shipped input size, then `extra`.
  auto write_yaml = [&](const std::string& extra) {
    std::ofstream y(copy.path() + "/model.yaml");
    y << "input_width: " << s.input_width << "\ninput_height: " << s.input_height << "\n" << extra;
  };
  write_yaml("threshold: 1.5\n");
  const Status t = LoadToolSegmenter(copy.path(), &bad);
  EXPECT_FALSE(t.ok());
  EXPECT_NE(t.message().find("model.yaml: threshold must be in (0, 1)"), std::string::npos)
      << t.message();
  write_yaml("");
  ASSERT_TRUE(LoadToolSegmenter(copy.path(), &bad).ok());
  EXPECT_EQ(bad.threshold, 0.5) << "no threshold in model.yaml: 0.5";
  EXPECT_EQ(bad.refine_radius, 0) << "no refine_radius in model.yaml: no refinement";
  write_yaml("refine_radius: 99\n");
  const Status r = LoadToolSegmenter(copy.path(), &bad);
  EXPECT_FALSE(r.ok());
  EXPECT_NE(r.message().find("model.yaml: refine_radius must be in [0, 32]"), std::string::npos)
      << r.message();
  EXPECT_FALSE(bad.refine_colour) << "no refine_guide in model.yaml: the grey guide";
  write_yaml("refine_guide: color\n");
  const Status g = LoadToolSegmenter(copy.path(), &bad);
  EXPECT_NE(g.message().find("model.yaml: refine_guide must be grey or colour, not 'color'"),
            std::string::npos)
      << g.message();
  write_yaml("refine_radius: 4\nrefine_guide: colour\n");
  ASSERT_TRUE(LoadToolSegmenter(copy.path(), &bad).ok());
  EXPECT_TRUE(bad.refine_colour);
}

// Uniform noise (40 x 60) and its mean over 5 x 5 windows taken twice: what a guided filter of
// radius 2 gives on a flat guide.
cv::Mat NoiseAndItsDoubleBoxMean(cv::Mat* twice) {
  cv::Mat noise(40, 60, CV_32F);
  cv::randu(noise, 0, 1);
  cv::boxFilter(noise, *twice, CV_32F, cv::Size(5, 5));
  cv::boxFilter(*twice, *twice, CV_32F, cv::Size(5, 5));
  return noise;
}

// The guided filter's exact cases: where p is a linear function of the guide it comes back
// unchanged; on a flat guide it is the mean of p over the windows (a box filter twice); and a
// blurred step is pulled back to the guide's sharp edge.
// Tools enter the view from its edge (CnnMaskOptions::edge_margin): a shaft from the left edge
// and a blob 2 pixels from the right edge stay, a blob inside the frame and one 3 pixels from
// the edge go at margin 2; at margin 3 that one stays too, at -1 (off) nothing changes.
TEST(KeepEdgeComponents, KeepsOnlyTheComponentsThatReachTheFramesEdge) {
  cv::Mat mask = cv::Mat::zeros(120, 160, CV_8UC1);
  cv::rectangle(mask, cv::Rect(0, 50, 70, 6), 255, cv::FILLED);     // shaft from the left
  cv::line(mask, {69, 55}, {90, 75}, 255, 2);                       // its tip, 8-connected
  cv::rectangle(mask, cv::Rect(100, 20, 10, 10), 255, cv::FILLED);  // inside
  cv::rectangle(mask, cv::Rect(150, 90, 8, 8), 255, cv::FILLED);    // x 150-157: 2 px from 159
  cv::rectangle(mask, cv::Rect(40, 3, 8, 8), 255, cv::FILLED);      // 3 px from the top
  const cv::Mat original = mask.clone();
  cv::Mat m2 = mask.clone();
  KeepEdgeComponents(2, &m2);
  EXPECT_EQ(m2.at<uint8_t>(52, 0), 255);
  EXPECT_EQ(m2.at<uint8_t>(75, 90), 255) << "the tip is part of the shaft's component";
  EXPECT_EQ(m2.at<uint8_t>(25, 105), 0) << "a blob inside the frame is dropped";
  EXPECT_EQ(m2.at<uint8_t>(94, 157), 255) << "2 px from the right edge: kept at margin 2";
  EXPECT_EQ(m2.at<uint8_t>(6, 44), 0) << "3 px from the top: dropped at margin 2";
  // Nothing but the dropped components changes.
  cv::Mat dropped = original.clone();
  dropped(cv::Rect(100, 20, 10, 10)).setTo(0);
  dropped(cv::Rect(40, 3, 8, 8)).setTo(0);
  EXPECT_EQ(cv::countNonZero(m2 != dropped), 0);
  cv::Mat m3 = mask.clone();
  KeepEdgeComponents(3, &m3);
  EXPECT_EQ(m3.at<uint8_t>(6, 44), 255);
  EXPECT_EQ(m3.at<uint8_t>(25, 105), 0);
  cv::Mat empty = cv::Mat::zeros(10, 10, CV_8UC1);
  KeepEdgeComponents(2, &empty);
  EXPECT_EQ(cv::countNonZero(empty), 0);
  CnnMaskOptions o;
  EXPECT_EQ(o.edge_margin, 2) << "on by default";
  std::string why;
  o.edge_margin = -2;
  EXPECT_FALSE(o.Check(&why));
  EXPECT_NE(why.find("edge_margin"), std::string::npos);
}

TEST(GuidedFilter, KeepsLinearFunctionsOfTheGuideAndSharpensToItsEdges) {
  cv::Mat guide(40, 60, CV_32F);
  for (int y = 0; y < guide.rows; ++y)
    for (int x = 0; x < guide.cols; ++x)
      guide.at<float>(y, x) = 0.5f + 0.4f * std::sin(0.3f * x) * std::cos(0.2f * y);
  const cv::Mat linear = 0.7 * guide + 0.1;
  const cv::Mat out = GuidedFilter(guide, linear, 3, 1e-9);
  double worst = 0;
  cv::minMaxLoc(cv::abs(out - linear), nullptr, &worst);
  EXPECT_LT(worst, 1e-3);

  const cv::Mat flat(40, 60, CV_32F, cv::Scalar(0.3));
  cv::Mat twice;
  const cv::Mat noise = NoiseAndItsDoubleBoxMean(&twice);
  cv::minMaxLoc(cv::abs(GuidedFilter(flat, noise, 2, 1e-4) - twice), nullptr, &worst);
  EXPECT_LT(worst, 1e-4);

  // A bright bar 6 px wide on a dark ground, and probabilities that miss its edges by 2 px
  // (too wide) and by 1 px (too narrow), blurred as an upsampled network output is.
  cv::Mat bar(40, 60, CV_32F, cv::Scalar(0.2));
  bar.colRange(27, 33).setTo(0.8);
  const cv::Mat truth = bar > 0.5;
  auto iou = [&](const cv::Mat& p) {
    const cv::Mat m = p > 0.5;
    return static_cast<double>(cv::countNonZero(m & truth)) / cv::countNonZero(m | truth);
  };
  for (const auto& [x0, x1] : {std::pair{25, 35}, std::pair{28, 32}}) {
    cv::Mat p(40, 60, CV_32F, cv::Scalar(0));
    p.colRange(x0, x1).setTo(1);
    cv::GaussianBlur(p, p, cv::Size(0, 0), 1.5);
    const cv::Mat sharp = GuidedFilter(bar, p, 4, 1e-4);
    std::printf("  bar IoU (prediction over columns %d-%d): %.3f, guided %.3f\n", x0, x1 - 1,
                iou(p), iou(sharp));
    EXPECT_LT(iou(p), 0.7);
    EXPECT_GT(iou(sharp), 0.99);
  }
  // The segmenter's fast form works at about 320 pixels wide, the radius scaled from a
  // 640-wide frame's.
  EXPECT_EQ(RefineSubsampling(320), 1);
  EXPECT_EQ(RefineSubsampling(640), 2);
  EXPECT_EQ(RefineSubsampling(1280), 4);
  EXPECT_EQ(RefineRadiusAtWorkingSize(4, 640), 2);
  EXPECT_EQ(RefineRadiusAtWorkingSize(4, 320), 2);
  EXPECT_EQ(RefineRadiusAtWorkingSize(4, 480), 3);
  EXPECT_EQ(RefineRadiusAtWorkingSize(4, 1280), 2);
  EXPECT_EQ(RefineRadiusAtWorkingSize(1, 640), 1);
}

// The colour form's exact cases: a linear function of the three channels comes back unchanged
// (the grey form cannot: the channels vary independently); on a flat guide it is the windows'
// mean; and a bar that differs from its ground in colour only (the same grey level, where the
// grey form has no edge to move to) is pulled back to its edge.
TEST(GuidedFilter, TheColourFormKeepsLinearFunctionsOfTheChannelsAndFindsColourEdges) {
  cv::Mat guide(40, 60, CV_32FC3);
  for (int y = 0; y < guide.rows; ++y)
    for (int x = 0; x < guide.cols; ++x)
      guide.at<cv::Vec3f>(y, x) = {0.5f + 0.4f * std::sin(0.3f * x) * std::cos(0.2f * y),
                                   0.5f + 0.3f * std::cos(0.45f * x + 0.1f * y),
                                   0.4f + 0.3f * std::sin(0.25f * y - 0.05f * x)};
  cv::Mat ch[3];
  cv::split(guide, ch);
  const cv::Mat linear = 0.7 * ch[0] - 0.4 * ch[1] + 0.2 * ch[2] + 0.1;
  double worst = 0;
  cv::minMaxLoc(cv::abs(GuidedFilterColour(guide, linear, 3, 1e-9) - linear), nullptr, &worst);
  EXPECT_LT(worst, 1e-3);
  cv::Mat grey;
  cv::cvtColor(guide, grey, cv::COLOR_BGR2GRAY);
  cv::minMaxLoc(cv::abs(GuidedFilter(grey, linear, 3, 1e-9) - linear), nullptr, &worst);
  EXPECT_GT(worst, 1e-2) << "the grey form should not reproduce a mix of the channels";

  const cv::Mat flat(40, 60, CV_32FC3, cv::Scalar(0.3, 0.5, 0.2));
  cv::Mat twice;
  const cv::Mat noise = NoiseAndItsDoubleBoxMean(&twice);
  cv::minMaxLoc(cv::abs(GuidedFilterColour(flat, noise, 2, 1e-4) - twice), nullptr, &worst);
  EXPECT_LT(worst, 1e-4);

  // A bar 6 px wide, blue-green on a red ground of (nearly) the same grey level.
  cv::Mat bar(40, 60, CV_32FC3, cv::Scalar(0.1, 0.2, 0.7));  // B, G, R: grey 0.338
  bar.colRange(27, 33).setTo(cv::Scalar(0.7, 0.3382, 0.2));  // grey 0.338 too
  cv::Mat bar_grey;
  cv::cvtColor(bar, bar_grey, cv::COLOR_BGR2GRAY);
  cv::Mat truth(40, 60, CV_8U, cv::Scalar(0));
  truth.colRange(27, 33).setTo(255);
  auto iou = [&](const cv::Mat& p) {
    const cv::Mat m = p > 0.5;
    return static_cast<double>(cv::countNonZero(m & truth)) / cv::countNonZero(m | truth);
  };
  cv::Mat p(40, 60, CV_32F, cv::Scalar(0));
  p.colRange(25, 35).setTo(1);
  cv::GaussianBlur(p, p, cv::Size(0, 0), 1.5);
  const double colour = iou(GuidedFilterColour(bar, p, 4, 1e-4));
  const double grey_only = iou(GuidedFilter(bar_grey, p, 4, 1e-4));
  std::printf("  colour bar IoU: prediction %.3f, grey guide %.3f, colour guide %.3f\n", iou(p),
              grey_only, colour);
  EXPECT_LT(iou(p), 0.7);
  EXPECT_GT(colour, 0.99);
  EXPECT_LT(grey_only, colour - 0.1) << "the grey form should see (almost) no edge here";
}

}  // namespace
}  // namespace sdslam
