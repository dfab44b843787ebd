// Scenes of the generator: a textured rest surface (a regular UV grid), its deformation
// over time, a camera path, a light, and the scene's parameters for sequence.yaml.
// Every scene is a pure function of its options and seed.
#pragma once

#include <memory>
#include <string>
#include <vector>

#include <opencv2/core.hpp>

#include "core/camera.h"
#include "core/mesh.h"
#include "core/rigid3.h"
#include "io/yaml_writer.h"
#include "sim/renderer.h"

namespace sdslam {

struct SceneInfo {
  std::string name;
  std::string description;  // one line
  int default_tools = 0;
  int default_level = 2;
  int default_tracks = 600;  // enough that a few hundred are in view
};

// The scenes `sdslam simulate --scene` knows, in the order --list-scenes prints them.
const std::vector<SceneInfo>& ListScenes();
const SceneInfo* FindScene(const std::string& name);

// How the exploration scene loses the view: the lens covered, or the camera pulled out.
enum class LostMode { kCover, kPullout };
const char* LostModeName(LostMode m);  // cover | pullout
bool ParseLostMode(const std::string& s, LostMode* m);

struct SceneParams {
  int level = 2;  // deformation level 0..4
  uint64_t seed = 1;
  int frames = 300;
  double fps = 30;
  double stretch = 0;  // mandala: weight of an extra non-isometric (stretching) wave, 0..1
  int grid = 0;        // surface vertices along the longer side; 0 = scene default
  LostMode lost_mode = LostMode::kCover;  // exploration: how the view is lost
  cv::Mat texture;                        // optional user texture (BGR) for the surface
};

class Scene {
 public:
  virtual ~Scene() = default;
  const TriangleMesh& rest() const { return rest_; }  // at t = 0, world frame, with UV
  int grid_nx() const { return nx_; }
  int grid_ny() const { return ny_; }
  const cv::Mat& texture() const { return texture_; }

  // World positions of the rest mesh's vertices at time t (s). At t = 0 they equal rest().
  virtual void Deform(double t, MatrixX3d* V) const = 0;
  virtual Rigid3d WorldFromCam(double t) const = 0;
  virtual CameraLight Light(double t, const Rigid3d& world_from_cam) const = 0;
  virtual Material SurfaceMaterial() const = 0;
  // Typical camera-to-surface distance at t, for placing tools (metres).
  virtual double SurfaceDistance(double t) const = 0;
  // Typical tool shaft radius for this scene (metres).
  virtual double ToolScale() const = 0;
  // Frames where the lens is covered (nothing of the scene is seen).
  virtual bool LensCovered(int /*frame*/) const { return false; }
  // Scene-specific parameters into sequence.yaml (surface, deformation, camera path, light).
  virtual void Describe(YamlWriter* y) const = 0;

 protected:
  TriangleMesh rest_;
  int nx_ = 0, ny_ = 0;
  cv::Mat texture_;
};

// Builds a scene by name; nullptr for an unknown name.
std::unique_ptr<Scene> MakeScene(const std::string& name, const SceneParams& params);

}  // namespace sdslam
