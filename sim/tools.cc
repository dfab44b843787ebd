#include "sim/tools.h"

#include <algorithm>
#include <cmath>
#include <numbers>

namespace sdslam {

namespace {
double SmoothStep(double x) {
  x = std::clamp(x, 0.0, 1.0);
  return x * x * (3 - 2 * x);
}

void AddQuad(ToolMesh* m, const Eigen::Vector3d& a, const Eigen::Vector3d& b,
             const Eigen::Vector3d& c, const Eigen::Vector3d& d, const Rigid3d& T) {
  // Flat-shaded quad a-b-c-d (any winding; the renderer is two-sided).
  const Eigen::Vector3d n = (T.rotation * (b - a).cross(d - a)).normalized();
  const uint32_t base = static_cast<uint32_t>(m->positions.size() / 3);
  for (const Eigen::Vector3d* p : {&a, &b, &c, &d}) {
    const Eigen::Vector3d q = T * *p;
    for (int k = 0; k < 3; ++k) {
      m->positions.push_back(static_cast<float>(q[k]));
      m->normals.push_back(static_cast<float>(n[k]));
    }
    m->uvs.push_back(0.02f);  // a plain corner of the texture
    m->uvs.push_back(0.02f);
  }
  for (uint32_t i : {0u, 1u, 2u, 0u, 2u, 3u}) m->indices.push_back(base + i);
}

// A box between z0 and z1 of half-widths (wx0, wy0) at z0 and (wx1, wy1) at z1, tool frame.
void AddTaperedBox(ToolMesh* m, double z0, double z1, double wx0, double wy0, double wx1,
                   double wy1, const Rigid3d& T) {
  Eigen::Vector3d p[8];
  for (int k = 0; k < 4; ++k) {
    const double sx = (k == 0 || k == 3) ? -1 : 1, sy = (k < 2) ? -1 : 1;
    p[k] = Eigen::Vector3d(sx * wx0, sy * wy0, z0);
    p[k + 4] = Eigen::Vector3d(sx * wx1, sy * wy1, z1);
  }
  AddQuad(m, p[0], p[1], p[2], p[3], T);
  AddQuad(m, p[4], p[5], p[6], p[7], T);
  for (int k = 0; k < 4; ++k) {
    const int k2 = (k + 1) % 4;
    AddQuad(m, p[k], p[k2], p[k2 + 4], p[k + 4], T);
  }
}

void AddCylinder(ToolMesh* m, double z0, double z1, double r, int sides, const Rigid3d& T) {
  const uint32_t base = static_cast<uint32_t>(m->positions.size() / 3);
  for (int s = 0; s <= sides; ++s) {
    const double a = 2 * std::numbers::pi * s / sides;
    const Eigen::Vector3d n(std::cos(a), std::sin(a), 0);
    for (double z : {z0, z1}) {
      const Eigen::Vector3d q = T * Eigen::Vector3d(r * n.x(), r * n.y(), z);
      const Eigen::Vector3d nc = T.rotation * n;
      for (int k = 0; k < 3; ++k) {
        m->positions.push_back(static_cast<float>(q[k]));
        m->normals.push_back(static_cast<float>(nc[k]));
      }
      // Around, and along the whole cylinder (textures are clamped, not repeated).
      m->uvs.push_back(static_cast<float>(s) / sides);
      m->uvs.push_back(static_cast<float>(z == z0 ? 0.0 : 1.0));
    }
  }
  for (int s = 0; s < sides; ++s) {
    const uint32_t a = base + 2 * s, b = a + 1, c = a + 2, d = a + 3;
    for (uint32_t i : {a, c, b, b, c, d}) m->indices.push_back(i);
  }
  // Cap at z1 (the tip end) as a fan.
  const uint32_t centre = static_cast<uint32_t>(m->positions.size() / 3);
  const Eigen::Vector3d q = T * Eigen::Vector3d(0, 0, z1),
                        nz = T.rotation * Eigen::Vector3d::UnitZ();
  for (int k = 0; k < 3; ++k) {
    m->positions.push_back(static_cast<float>(q[k]));
    m->normals.push_back(static_cast<float>(nz[k]));
  }
  m->uvs.push_back(0.02f);
  m->uvs.push_back(0.02f);
  for (int s = 0; s <= sides; ++s) {
    const double a = 2 * std::numbers::pi * s / sides;
    const Eigen::Vector3d p = T * Eigen::Vector3d(r * std::cos(a), r * std::sin(a), z1);
    for (int k = 0; k < 3; ++k) {
      m->positions.push_back(static_cast<float>(p[k]));
      m->normals.push_back(static_cast<float>(nz[k]));
    }
    m->uvs.push_back(0.02f);
    m->uvs.push_back(0.02f);
  }
  for (int s = 0; s < sides; ++s) {
    m->indices.push_back(centre);
    m->indices.push_back(centre + 1 + s);
    m->indices.push_back(centre + 2 + s);
  }
}
}  // namespace

std::vector<ToolPlan> PlanTools(int count, int frames, double scale_m, Rng* rng,
                                const ToolStyle& style) {
  std::vector<ToolPlan> tools;
  for (int k = 0; k < count; ++k) {
    ToolPlan t;
    // Staggered windows: tool k is in view for `span` of the sequence (60 % by default),
    // shifted (a window past the end is cut there).
    const double span = style.span, start = count > 1 ? 0.08 + 0.3 * k / (count - 1) : 0.15;
    t.enter_frame = static_cast<int>(std::round((start + rng->Uniform(-0.03, 0.03)) * frames));
    t.leave_frame =
        std::min(frames - 1,
                 static_cast<int>(std::round((start + span + rng->Uniform(-0.03, 0.03)) * frames)));
    if (t.leave_frame <= t.enter_frame + 4) t.leave_frame = std::min(frames - 1, t.enter_frame + 5);
    const int sides[3] = {0, 1, 2};
    t.side = sides[(rng->UniformInt(0, 2) + k) % 3];
    t.depth_fraction = rng->Uniform(0.72, 0.85);
    t.entry_offset = rng->Uniform(-0.5, 0.5);
    t.phase = rng->Uniform(0, 2 * std::numbers::pi);
    t.radius_m = style.size * scale_m * rng->Uniform(0.9, 1.1);
    t.jaw_length_m = 4 * t.radius_m;
    tools.push_back(t);
  }
  return tools;
}

bool BuildToolMesh(const ToolPlan& plan, int frame, const Camera& cam, double surface_distance_m,
                   ToolMesh* shaft, ToolMesh* jaws) {
  *shaft = ToolMesh();
  *jaws = ToolMesh();
  if (frame < plan.enter_frame || frame > plan.leave_frame) return false;
  const double tau = static_cast<double>(frame - plan.enter_frame) /
                     std::max(1, plan.leave_frame - plan.enter_frame);
  // Normalised image half-extents and the entry direction (outward, image plane).
  const double hx = 0.5 * cam.width / cam.fx, hy = 0.5 * cam.height / cam.fy;
  Eigen::Vector2d out_dir, along;
  switch (plan.side) {
    case 0:
      out_dir = {-1, 0};
      along = {0, hy};
      break;
    case 1:
      out_dir = {1, 0};
      along = {0, hy};
      break;
    case 2:
      out_dir = {0, 1};
      along = {hx, 0};
      break;
    default:
      out_dir = {0, -1};
      along = {hx, 0};
      break;
  }
  const double extent = std::abs(out_dir.x()) > 0 ? hx : hy;
  const Eigen::Vector2d outside = out_dir * extent * 1.6 + along * plan.entry_offset;
  const Eigen::Vector2d inside = out_dir * extent * 0.25 + along * plan.entry_offset * 0.5;
  const double in = SmoothStep(tau / 0.2), out = SmoothStep((tau - 0.8) / 0.2);
  const double w = tau * 6.0;  // wandering while inside
  const Eigen::Vector2d wander(0.35 * hx * std::sin(w + plan.phase),
                               0.3 * hy * std::sin(0.7 * w + 2 * plan.phase));
  const double inside_weight = in * (1 - out);
  const Eigen::Vector2d tip_n =
      outside + (inside - outside) * inside_weight + wander * inside_weight;
  const double z = plan.depth_fraction * surface_distance_m;
  const Eigen::Vector3d tip(tip_n.x() * z, tip_n.y() * z, z);
  // The shaft comes from outside the view, towards the camera side: tool z axis = handle -> tip.
  const Eigen::Vector3d back = Eigen::Vector3d(out_dir.x(), out_dir.y(), -0.45).normalized();
  const Eigen::Vector3d zt = -back;
  Eigen::Vector3d xt = zt.cross(Eigen::Vector3d(0, 0, 1));
  if (xt.norm() < 1e-6) xt = Eigen::Vector3d::UnitX();
  xt.normalize();
  const Eigen::Vector3d yt = zt.cross(xt);
  Eigen::Matrix3d R;
  R << xt, yt, zt;
  const Rigid3d cam_from_tool(R, tip);
  const double r = plan.radius_m, L = 3.0 * surface_distance_m;
  AddCylinder(shaft, -L, -0.6 * r, r, 20, cam_from_tool);
  AddCylinder(shaft, -0.6 * r, 0.0, 1.15 * r, 20, cam_from_tool);  // the joint
  // Two jaws hinged at the tip, opening and closing.
  const double opening = 0.35 * (0.5 + 0.5 * std::sin(tau * 9 + plan.phase));
  for (int s : {-1, 1}) {
    const Eigen::Matrix3d hinge =
        Eigen::AngleAxisd(s * opening, Eigen::Vector3d::UnitX()).toRotationMatrix();
    const Rigid3d jaw = cam_from_tool * Rigid3d(hinge, Eigen::Vector3d(0, s * 0.35 * r, 0));
    AddTaperedBox(jaws, 0.0, plan.jaw_length_m, 0.8 * r, 0.3 * r, 0.35 * r, 0.12 * r, jaw);
  }
  return true;
}

cv::Mat ToolTexture(uint64_t seed) {
  // 64 x 1024 (around x along the shaft, its tip end at the bottom): steel grey, dark bands,
  // a few dark marks.
  cv::Mat t(1024, 64, CV_8UC3, cv::Scalar(150, 152, 156));
  Rng rng(seed * 7477 + 5);
  for (int y = 0; y < t.rows; ++y) {
    const bool band = (y / 8) % 4 == 0;
    for (int x = 0; x < t.cols; ++x) {
      const int g = band ? 40 : 150 + static_cast<int>(rng.Uniform(-12, 12));
      t.at<cv::Vec3b>(y, x) = cv::Vec3b(g, g + 2, g + 6);
    }
  }
  for (int k = 0; k < 96; ++k) {
    const int x = rng.UniformInt(0, 60), y = rng.UniformInt(0, 1018);
    for (int dy = 0; dy < 5; ++dy)
      for (int dx = 0; dx < 3; ++dx) t.at<cv::Vec3b>(y + dy, x + dx) = cv::Vec3b(30, 30, 32);
  }
  return t;
}

void DescribeTools(const std::vector<ToolPlan>& tools, const ToolStyle& style, YamlWriter* y) {
  y->BeginMap("tools");
  y->Value("count", static_cast<int>(tools.size()));
  y->Value("model",
           "metallic shaft with a joint and two opening jaws; planned in the camera frame");
  y->Value("size", style.size);
  y->Value("span", style.span);
  y->Value("textured", style.textured);
  if (!tools.empty()) {
    y->BeginList("items");
    static const char* kSides[] = {"left", "right", "bottom", "top"};
    for (const auto& t : tools) {
      y->BeginItem();
      y->Value("enter_frame", t.enter_frame);
      y->Value("leave_frame", t.leave_frame);
      y->Value("side", kSides[t.side]);
      y->Value("tip_depth_fraction", t.depth_fraction);
      y->Value("radius_m", t.radius_m);
      y->Value("jaw_length_m", t.jaw_length_m);
      y->EndItem();
    }
    y->EndList();
  }
  y->EndMap();
}

}  // namespace sdslam
