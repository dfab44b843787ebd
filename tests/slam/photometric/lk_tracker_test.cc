// The trackers on images warped by known translations, affine maps and homographies, under
// known gain and bias: the exact answer is the warp of each reference point.
#include "slam/photometric/lk_tracker.h"

#include <gtest/gtest.h>
#include <Eigen/Geometry>
#include <map>
#include <opencv2/imgproc.hpp>

#include "core/random.h"
#include "slam/photometric/opencv_lk.h"

namespace sdslam {
namespace {

// A band-limited texture given in closed form (a sum of sinusoids up to 0.15 cycles per pixel),
// so that any warp of it is exact: no interpolation error in the test images.
struct NoiseTexture {
  struct Wave {
    double kx, ky, phase, amp;
  };
  std::vector<Wave> waves;
  int w, h;
  NoiseTexture(int width, int height, uint64_t seed) : w(width), h(height) {
    Rng rng(seed);
    for (int i = 0; i < 40; ++i) {
      const double f = rng.Uniform(0.02, 0.15) * 2 * M_PI, a = rng.Uniform(0, 2 * M_PI);
      waves.push_back(
          {f * std::cos(a), f * std::sin(a), rng.Uniform(0, 2 * M_PI), 20.0 * std::sqrt(2.0 / 40)});
    }
  }
  double At(double x, double y) const {
    double v = 70;
    for (const Wave& k : waves) v += k.amp * std::sin(k.kx * x + k.ky * y + k.phase);
    return v;
  }
  // J(x) = gain * I(M^-1 x) + bias at every pixel.
  cv::Mat Render(const Eigen::Matrix3d& M, double gain, double bias) const {
    const Eigen::Matrix3d Minv = M.inverse();
    cv::Mat img(h, w, CV_32F);
    for (int y = 0; y < h; ++y)
      for (int x = 0; x < w; ++x) {
        const Eigen::Vector2d p = (Minv * Eigen::Vector3d(x, y, 1)).hnormalized();
        img.at<float>(y, x) = static_cast<float>(gain * At(p.x(), p.y()) + bias);
      }
    return img;
  }
};

struct Scenario {
  Eigen::Matrix3d M;  // cur_from_ref, pixels
  double gain, bias;  // J = gain * I(M^-1 x) + bias
};

Eigen::Matrix3d Translation(double x, double y) {
  Eigen::Matrix3d M = Eigen::Matrix3d::Identity();
  M(0, 2) = x;
  M(1, 2) = y;
  return M;
}

Eigen::Matrix3d Affine(double deg, double scale, double shear, double tx, double ty,
                       const Eigen::Vector2d& c) {
  const double a = deg * M_PI / 180;
  Eigen::Matrix3d A = Eigen::Matrix3d::Identity();
  A.topLeftCorner<2, 2>() << scale * std::cos(a), -scale * std::sin(a) + shear, scale * std::sin(a),
      scale * std::cos(a);
  // About the image centre c, then translated.
  return Translation(c.x() + tx, c.y() + ty) * A * Translation(-c.x(), -c.y());
}

// A plane rotated about the vertical axis, seen by a camera: a true perspective warp.
Eigen::Matrix3d PlaneRotation(double deg, const Eigen::Matrix3d& K) {
  const Eigen::Matrix3d R =
      Eigen::AngleAxisd(deg * M_PI / 180, Eigen::Vector3d::UnitY()).toRotationMatrix();
  const Eigen::Vector3d t(0.02, 0.01, -0.05);  // plane at 1 m; moves a little closer
  return PlaneHomography(K, R, t, Eigen::Vector3d(0, 0, -1), 1.0);
}

struct Errors {
  std::vector<double> err;  // per point; 1e9 when lost
  std::map<std::string, int> lost_by;
  std::string Why() const {
    std::string s;
    for (const auto& [k, v] : lost_by) s += k + ": " + std::to_string(v) + " ";
    return s;
  }
  double Median() const {
    std::vector<double> e = err;
    std::nth_element(e.begin(), e.begin() + e.size() / 2, e.end());
    return e[e.size() / 2];
  }
  int Lost() const { return static_cast<int>(std::count(err.begin(), err.end(), 1e9)); }
};

Errors TrackAll(TrackerModel model, const NoiseTexture& tex, const Scenario& s,
                bool use_h_for_init = false) {
  TrackerOptions o;
  o.model = model;
  o.ssim.enabled = false;
  const cv::Mat I = tex.Render(Eigen::Matrix3d::Identity(), 1, 0);
  const cv::Mat J = tex.Render(s.M, s.gain, s.bias);
  const ImagePyramid ref = BuildPyramid(I, o.lk.levels, true);
  const ImagePyramid cur = BuildPyramid(J, o.lk.levels, false);
  Rng rng(9);
  std::vector<ReferencePatch> patches;
  std::vector<Eigen::Vector2d> truth, init;
  while (patches.size() < 60) {
    const Eigen::Vector2d u(rng.Uniform(60, I.cols - 60), rng.Uniform(60, I.rows - 60));
    ReferencePatch p;
    const Eigen::Vector2d t = (s.M * u.homogeneous()).hnormalized();
    if (!(t.x() > 20 && t.y() > 20 && t.x() < I.cols - 20 && t.y() < I.rows - 20))
      continue;  // stays in view
    if (!MakeReferencePatch(ref, u, o.lk.window, o.lk.levels, &p)) continue;
    patches.push_back(p);
    truth.push_back(t);
    init.push_back(use_h_for_init ? truth.back() : u);
  }
  Errors e;
  std::vector<TrackResult> results;
  if (model == TrackerModel::kOpenCv) {
    cv::Mat I8, J8;
    I.convertTo(I8, CV_8U);
    J.convertTo(J8, CV_8U);
    TrackWithOpenCv(BuildOpenCvPyramid(I8, o.lk), BuildOpenCvPyramid(J8, o.lk), patches, init,
                    cur.levels[0], o, &results);
  } else {
    for (size_t i = 0; i < patches.size(); ++i)
      results.push_back(TrackPatch(patches[i], cur, init[i],
                                   model == TrackerModel::kHomography ? &s.M : nullptr, o));
  }
  for (size_t i = 0; i < results.size(); ++i) {
    e.err.push_back(results[i].tracked() ? (results[i].uv - truth[i]).norm() : 1e9);
    if (!results[i].tracked()) ++e.lost_by[TrackStatusName(results[i].status)];
  }
  return e;
}

class LkTrackerTest : public ::testing::Test {
 protected:
  NoiseTexture I_{320, 240, 5};
  const Eigen::Vector2d centre_{160, 120};
  const std::vector<std::pair<double, double>> kIllumination = {
      {0.5, 40}, {2.0, -40}, {1.6, 25}, {0.6, -30}};
};

TEST_F(LkTrackerTest, AllModelsRecoverAPureTranslation) {
  const Scenario s{Translation(3.3, -2.6), 1.0, 0.0};
  for (TrackerModel m : {TrackerModel::kBasic, TrackerModel::kGainBias, TrackerModel::kHomography,
                         TrackerModel::kOpenCv}) {
    const Errors e = TrackAll(m, I_, s);
    EXPECT_EQ(e.Lost(), 0) << TrackerModelName(m) << " " << e.Why();
    EXPECT_LT(e.Median(), 0.05) << TrackerModelName(m);
  }
}

TEST_F(LkTrackerTest, GainBiasRecoversTranslationUnderIlluminationChangesWhereBasicFails) {
  for (const auto& [gain, bias] : kIllumination) {
    const Scenario s{Translation(3.3, -2.6), gain, bias};
    const Errors gb = TrackAll(TrackerModel::kGainBias, I_, s);
    EXPECT_EQ(gb.Lost(), 0) << "gain " << gain << " " << gb.Why();
    EXPECT_LT(gb.Median(), 0.05) << "gain " << gain << " bias " << bias;
    const Errors h = TrackAll(TrackerModel::kHomography, I_, s);
    EXPECT_LT(h.Median(), 0.05) << "gain " << gain << " bias " << bias;
    const Errors basic = TrackAll(TrackerModel::kBasic, I_, s);
    EXPECT_GT(basic.Median(), 0.2) << "basic should fail: gain " << gain << " bias " << bias;
    printf("gain %.1f bias %.0f: basic %.3f gain-bias %.4f homography %.4f\n", gain, bias,
           basic.Median(), gb.Median(), h.Median());
  }
}

TEST_F(LkTrackerTest, AffineWarpsUnderIllumination) {
  // A small affine change (1 degree, 1 % scale, 0.5 % shear) plus translation.
  const Scenario small{Affine(1, 1.01, 0.005, 2.2, 1.7, centre_), 1.6, 25};
  EXPECT_LT(TrackAll(TrackerModel::kGainBias, I_, small).Median(), 0.05);
  EXPECT_LT(TrackAll(TrackerModel::kHomography, I_, small).Median(), 0.05);
  EXPECT_GT(TrackAll(TrackerModel::kBasic, I_, small).Median(), 0.2);
  // A larger one (2 degrees, 2 %): a translation-only patch is off by ~0.065 px whatever the
  // tracker (OpenCV's too, without any illumination change); the homography model is not.
  const Scenario larger{Affine(2, 1.02, 0.01, 2.2, 1.7, centre_), 1.6, 25};
  const double gb = TrackAll(TrackerModel::kGainBias, I_, larger).Median();
  const double cv_no_light = TrackAll(TrackerModel::kOpenCv, I_, {larger.M, 1.0, 0.0}).Median();
  EXPECT_NEAR(gb, cv_no_light, 0.2 * cv_no_light);
  EXPECT_LT(TrackAll(TrackerModel::kHomography, I_, larger).Median(), 0.05);
}

TEST_F(LkTrackerTest, HomographyModelAbsorbsStrongPerspectiveAndScale) {
  const Eigen::Matrix3d K = (Eigen::Matrix3d() << 256, 0, 159.5, 0, 256, 119.5, 0, 0, 1).finished();
  // 35 degrees of plane rotation and a 25 % scale change: a translation-only patch breaks down.
  const Scenario s{Affine(0, 1.25, 0, 0, 0, centre_) * PlaneRotation(35, K), 0.5, 40};
  const Errors h = TrackAll(TrackerModel::kHomography, I_, s);
  EXPECT_EQ(h.Lost(), 0) << h.Why();
  EXPECT_LT(h.Median(), 0.05);
  // Started at the true position, the translation-only tracker still drifts off it.
  const Errors gb = TrackAll(TrackerModel::kGainBias, I_, s, true);
  EXPECT_GT(gb.Median(), 2 * h.Median());
}

TEST_F(LkTrackerTest, FlatPatchesAndPointsLeavingTheImageAreReported) {
  TrackerOptions o;
  const cv::Mat flat(120, 160, CV_32F, cv::Scalar(90));
  const ImagePyramid ref = BuildPyramid(flat, o.lk.levels, true);
  ReferencePatch p;
  ASSERT_TRUE(MakeReferencePatch(ref, {80, 60}, o.lk.window, o.lk.levels, &p));
  EXPECT_EQ(TrackPatch(p, ref, {80, 60}, nullptr, o).status, TrackStatus::kLostLowTexture);
  EXPECT_FALSE(
      MakeReferencePatch(ref, {2, 60}, o.lk.window, o.lk.levels, &p));  // patch would not fit

  const ImagePyramid tex =
      BuildPyramid(I_.Render(Eigen::Matrix3d::Identity(), 1, 0), o.lk.levels, true);
  ASSERT_TRUE(MakeReferencePatch(tex, {300, 120}, o.lk.window, o.lk.levels, &p));
  // moves out through the right border
  const ImagePyramid cur = BuildPyramid(I_.Render(Translation(25, 0), 1, 0), o.lk.levels, false);
  EXPECT_EQ(TrackPatch(p, cur, {318, 120}, nullptr, o).status, TrackStatus::kLostOutOfImage);
}

TEST(PlaneHomography, MapsPointsOfThePlaneLikeTheCameras) {
  const Eigen::Matrix3d K = (Eigen::Matrix3d() << 500, 0, 320, 0, 510, 240, 0, 0, 1).finished();
  const Eigen::Matrix3d R =
      Eigen::AngleAxisd(0.2, Eigen::Vector3d(0.3, 1, 0.1).normalized()).toRotationMatrix();
  const Eigen::Vector3d t(0.1, -0.05, 0.2);
  const Eigen::Vector3d n = Eigen::Vector3d(0.2, -0.1, -1).normalized();  // faces the camera
  const double d = 0.8;
  const Eigen::Matrix3d H = PlaneHomography(K, R, t, n, d);
  Rng rng(3);
  for (int i = 0; i < 20; ++i) {
    // A point on n^T X + d = 0.
    Eigen::Vector3d X(rng.Uniform(-0.3, 0.3), rng.Uniform(-0.3, 0.3), 0);
    X.z() = (-d - n.x() * X.x() - n.y() * X.y()) / n.z();
    ASSERT_GT(X.z(), 0);
    const Eigen::Vector2d u_ref = (K * X).hnormalized(), u_cur = (K * (R * X + t)).hnormalized();
    EXPECT_LT(((H * u_ref.homogeneous()).hnormalized() - u_cur).norm(), 1e-9);
  }
}

}  // namespace
}  // namespace sdslam
