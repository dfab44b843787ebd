// Surgical tools for the generator: a metallic shaft with a jaw joint and two jaws that
// open and close, entering the view from one side, moving over the surface, and leaving.
// Tool motion is planned in the camera frame so that it crosses the view.
#pragma once

#include <cstdint>
#include <vector>

#include <opencv2/core.hpp>

#include "core/camera.h"
#include "core/random.h"
#include "core/rigid3.h"
#include "io/yaml_writer.h"

namespace sdslam {

struct ToolPlan {
  int enter_frame = 0;          // first frame the tool moves in from outside the view
  int leave_frame = 0;          // frame by which it has left the view again
  int side = 0;                 // entry side: 0 left, 1 right, 2 bottom, 3 top
  double depth_fraction = 0.8;  // tip depth as a fraction of the nominal surface distance
  double entry_offset = 0;      // position along the entry side, normalised [-1, 1]
  double phase = 0;             // phase of its wandering motion
  double radius_m = 0.0025;     // shaft radius
  double jaw_length_m = 0.01;   // jaw length
};

// How the tools look and move (SceneOptions; recorded in sequence.yaml).
struct ToolStyle {
  double size = 1;        // shaft radius and jaws times the scene's typical size, [0.25, 5]
  double span = 0.6;      // share of the sequence each tool is in view, [0.1, 0.95]
  bool textured = false;  // dark bands and marks on the shaft (a tool trackers can lock onto)
};

// Plans `count` tools over `frames` frames, staggered in time; `scale_m` is a typical
// shaft radius for the scene (2.5 mm inside the body, larger for the cloth).
std::vector<ToolPlan> PlanTools(int count, int frames, double scale_m, Rng* rng,
                                const ToolStyle& style = ToolStyle());

// The shaft's texture when ToolStyle::textured: steel grey with dark bands and marks, seeded.
cv::Mat ToolTexture(uint64_t seed);

struct ToolMesh {
  std::vector<float> positions, normals;  // camera frame
  std::vector<float> uvs;                 // per vertex, for a textured shaft
  std::vector<uint32_t> indices;
};

// The tool's geometry at `frame` in the camera frame, or false when it is out of view.
// `surface_distance_m` is the scene's nominal camera-to-surface distance at that frame.
bool BuildToolMesh(const ToolPlan& plan, int frame, const Camera& camera, double surface_distance_m,
                   ToolMesh* shaft, ToolMesh* jaws);

void DescribeTools(const std::vector<ToolPlan>& tools, const ToolStyle& style, YamlWriter* y);

}  // namespace sdslam
