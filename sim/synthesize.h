// SynthesizeSequence: renders a scene into a sequence with exact ground truth
// (images, z-depth, tool masks, poses, point tracks, deformed mesh, light).
#pragma once

#include <cstdint>
#include <functional>
#include <string>

#include <opencv2/core.hpp>

#include "core/status.h"
#include "io/sequence.h"
#include "sim/scene.h"
#include "sim/tools.h"

namespace sdslam {

struct SceneOptions {
  std::string scene = "mandala";  // one of ListScenes()
  int level = -1;     // deformation level 0 (rigid) .. 4 (aggressive); -1 = scene default
  int frames = 300;   // number of frames, >= 1
  uint64_t seed = 1;  // every random choice derives from it
  int width = 640, height = 480;  // image size, pixels, 16..4096
  double fps = 30;                // frames per second, > 0
  int tools = -1;                 // surgical tools; -1 = scene default
  ToolStyle tool_style;           // their size, time in view, texture
  double noise_sigma = 1.0;       // sensor noise, std. dev. in grey levels (0..255 scale); 0 = off
  double vignetting = 0.25;       // darkening at the image corners, fraction 0..0.9; 0 = off
  int num_tracks = 0;             // ground-truth tracks spread over the surface; 0 = scene default
  int msaa = 4;                   // multisample anti-aliasing samples for colour, 1..16
  int grid = 0;                   // surface mesh vertices along its longer side; 0 = scene default
  double stretch = 0;             // mandala: non-isometric stretching wave weight, 0..1
  LostMode lost_mode = LostMode::kCover;  // exploration: how the view is lost
  cv::Mat texture;           // optional surface texture (BGR, CV_8UC3); empty = procedural
  std::string texture_name;  // recorded in sequence.yaml when `texture` is set

  bool Check(std::string* why) const;
};

struct SynthesisSummary {
  int frames = 0;
  int num_tracks = 0;
  double mean_visible_tracks = 0;  // per frame
  double max_vertex_displacement_m = 0;
  double max_vertex_speed_mps = 0;
  double max_edge_strain = 0;  // max over edges and frames of |length / rest length - 1|
  int tool_frames = 0;         // frames with tool pixels
  double seconds = 0;          // wall time
};

// Called after each frame with (frames done, total).
using ProgressFn = std::function<void(int, int)>;

Status SynthesizeSequence(const SceneOptions& options, SequenceSink* sink,
                          const ProgressFn& progress, SynthesisSummary* summary);

}  // namespace sdslam
