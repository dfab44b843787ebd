// OffscreenRenderer: OSMesa (llvmpipe) OpenGL 3.3 core rendering with no display.
// A colour pass into a multisampled framebuffer (anti-aliased, resolved by a blit) and a
// single-sample ground-truth pass writing the exact camera-frame z of the first surface hit
// into a GL_R32F target and a tool mask into a second draw buffer.
//
// Geometry is given in the camera frame (OpenCV: x right, y down, z forward); the
// projection maps pixel centres exactly: pixel (0,0) is the centre of the top-left pixel.
// Colours are handled in BGR channel order throughout (textures in, image out).
#pragma once

#include <cstdint>
#include <memory>
#include <vector>

#include <Eigen/Core>
#include <opencv2/core.hpp>

#include "core/camera.h"
#include "core/status.h"

namespace sdslam {

struct Material {
  int texture = -1;  // AddTexture() handle, or -1 for `color`
  Eigen::Vector3f color = Eigen::Vector3f(0.5f, 0.5f, 0.5f);  // BGR albedo in [0,1] when untextured
  float specular = 0.0f;                                      // Blinn-Phong specular weight, >= 0
  float shininess = 32.0f;                                    // Blinn-Phong exponent, > 0
  bool is_tool = false;                                       // drawn into the tool mask
};

// A triangle mesh in the camera frame. Pointers stay owned by the caller during Render().
struct DrawItem {
  const float* positions = nullptr;  // #V x 3, camera frame, metres
  const float* normals = nullptr;    // #V x 3, unit
  const float* uvs = nullptr;        // #V x 2, or null
  int num_vertices = 0;
  const uint32_t* indices = nullptr;  // #F x 3
  int num_triangles = 0;
  Material material;
};

// A point light attached to the camera: a spot along +z with inverse-square falloff.
struct CameraLight {
  Eigen::Vector3f position_in_cam = Eigen::Vector3f::Zero();  // metres
  float intensity = 1.0f;           // irradiance factor at `reference_distance`
  float reference_distance = 1.0f;  // metres, > 0
  float spot_exponent = 1.0f;       // cos^e angular falloff around +z
  float ambient = 0.05f;            // ambient term, fraction of albedo
};

struct RenderOutput {
  cv::Mat bgr;    // CV_8UC3
  cv::Mat depth;  // CV_32FC1, z-depth, 0 where nothing is hit
  cv::Mat mask;   // CV_8UC1, 255 on tools
};

class OffscreenRenderer {
 public:
  OffscreenRenderer();
  ~OffscreenRenderer();
  OffscreenRenderer(const OffscreenRenderer&) = delete;
  OffscreenRenderer& operator=(const OffscreenRenderer&) = delete;

  // Creates the context and framebuffers; fails with a message when OSMesa cannot.
  Status Init(const Camera& camera, int msaa_samples, float near_m, float far_m);
  // Uploads a BGR CV_8UC3 texture with mipmaps; returns its handle.
  int AddTexture(const cv::Mat& bgr);
  // vignetting: relative darkening at the image corners (radial, quadratic), 0 = none.
  void Render(const std::vector<DrawItem>& items, const CameraLight& light, float vignetting,
              RenderOutput* out);
  int msaa_samples() const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace sdslam
