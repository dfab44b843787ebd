#include "sim/renderer.h"

#include <gtest/gtest.h>
#include <Eigen/Geometry>

namespace sdslam {
namespace {

struct Quad {
  std::vector<float> pos, nrm;
  std::vector<uint32_t> idx = {0, 1, 2, 0, 2, 3};
  DrawItem Item() const {
    DrawItem it;
    it.positions = pos.data();
    it.normals = nrm.data();
    it.num_vertices = 4;
    it.indices = idx.data();
    it.num_triangles = 2;
    return it;
  }
};

// A quad in the camera frame whose corners are given by pixel coordinates at depths z.
Quad PixelQuad(const Camera& c, double u0, double v0, double u1, double v1, double z0, double z1) {
  Quad q;
  const double us[4] = {u0, u1, u1, u0}, vs[4] = {v0, v0, v1, v1};
  for (int k = 0; k < 4; ++k) {
    const double z = (k == 0 || k == 3) ? z0 : z1;  // depth varies along u
    const Eigen::Vector3d p = c.Unproject({us[k], vs[k]}, z);
    for (int i = 0; i < 3; ++i) q.pos.push_back(static_cast<float>(p[i]));
    q.nrm.insert(q.nrm.end(), {0.f, 0.f, -1.f});
  }
  return q;
}

class RendererTest : public ::testing::Test {
 protected:
  void SetUp() override {
    cam_ = MakeDefaultCamera(160, 120, 30);
    ASSERT_TRUE(r_.Init(cam_, 4, 0.01f, 10.f).ok());
  }
  Camera cam_;
  OffscreenRenderer r_;
};

TEST_F(RendererTest, CoversExactlyThePixelCentresInside) {
  // Edges half-way between pixel centres: pixels 10..20 x 30..40 are covered, no others.
  const Quad q = PixelQuad(cam_, 9.5, 29.5, 20.5, 40.5, 0.5, 0.5);
  RenderOutput out;
  r_.Render({q.Item()}, CameraLight(), 0, &out);
  for (int y = 0; y < cam_.height; ++y)
    for (int x = 0; x < cam_.width; ++x) {
      const bool inside = x >= 10 && x <= 20 && y >= 30 && y <= 40;
      ASSERT_EQ(out.depth.at<float>(y, x) > 0, inside) << "pixel " << x << "," << y;
    }
}

TEST_F(RendererTest, DepthIsTheExactZOfTheSurfaceAtEachPixel) {
  // A slanted plane: z goes from 0.4 to 0.9 across the image. Closed form per pixel:
  // the plane through the quad, intersected with the pixel's ray.
  const Quad q = PixelQuad(cam_, -5, -5, 165, 125, 0.4, 0.9);
  RenderOutput out;
  r_.Render({q.Item()}, CameraLight(), 0, &out);
  const Eigen::Vector3d a(q.pos[0], q.pos[1], q.pos[2]), b(q.pos[3], q.pos[4], q.pos[5]),
      c(q.pos[6], q.pos[7], q.pos[8]);
  const Eigen::Vector3d n = (b - a).cross(c - a);
  double worst = 0;
  for (int y = 0; y < cam_.height; ++y)
    for (int x = 0; x < cam_.width; ++x) {
      const Eigen::Vector3d ray = cam_.Unproject({x, y}, 1.0);
      const double z = n.dot(a) / n.dot(ray);
      worst = std::max(worst, std::abs(out.depth.at<float>(y, x) - z) / z);
    }
  EXPECT_LT(worst, 1e-5);
  EXPECT_EQ(cv::countNonZero(out.mask), 0);
}

TEST_F(RendererTest, ToolsOccludeAndAreMasked) {
  const Quad back = PixelQuad(cam_, -5, -5, 165, 125, 0.8, 0.8);
  const Quad tool = PixelQuad(cam_, 39.5, 19.5, 79.5, 59.5, 0.3, 0.3);
  DrawItem t = tool.Item();
  t.material.is_tool = true;
  RenderOutput out;
  r_.Render({back.Item(), t}, CameraLight(), 0, &out);
  EXPECT_NEAR(out.depth.at<float>(40, 60), 0.3, 1e-6);
  EXPECT_NEAR(out.depth.at<float>(100, 120), 0.8, 1e-6);
  EXPECT_EQ(out.mask.at<uchar>(40, 60), 255);
  EXPECT_EQ(out.mask.at<uchar>(100, 120), 0);
  EXPECT_EQ(cv::countNonZero(out.mask), 40 * 40);
}

TEST_F(RendererTest, LightFallsOffWithTheSquareOfDistance) {
  CameraLight light;
  light.intensity = 0.5f;
  light.reference_distance = 0.5f;
  light.spot_exponent = 0;
  light.ambient = 0;
  Material white;
  white.color = Eigen::Vector3f(1, 1, 1);
  auto centre_brightness = [&](double z) {
    Quad q = PixelQuad(cam_, -5, -5, 165, 125, z, z);
    DrawItem it = q.Item();
    it.material = white;
    RenderOutput out;
    r_.Render({it}, light, 0, &out);
    return static_cast<double>(out.bgr.at<cv::Vec3b>(60, 80)[1]);
  };
  const double near = centre_brightness(0.5), far = centre_brightness(1.0);
  EXPECT_NEAR(near, 0.5 * 255, 2);  // irradiance 0.5 at the reference distance, normal incidence
  EXPECT_NEAR(near / far, 4.0, 0.1);
}

}  // namespace
}  // namespace sdslam
