#include "sim/synthesize.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <map>
#include <sstream>

#include "core/random.h"
#include "io/yaml_writer.h"
#include "sim/procedural.h"
#include "sim/renderer.h"
#include "sim/scene.h"
#include "sim/tools.h"

namespace sdslam {

bool SceneOptions::Check(std::string* why) const {
  std::ostringstream s;
  const SceneInfo* info = FindScene(scene);
  if (!info) {
    s << "unknown scene '" << scene << "' (known:";
    for (const auto& i : ListScenes()) s << " " << i.name;
    s << ")";
  } else if (level < -1 || level > 4) {
    s << "level " << level << " out of range 0..4";
  } else if (frames < 1 || frames > 1000000) {
    s << "frames " << frames << " out of range 1..1000000";
  } else if (width < 16 || height < 16 || width > 4096 || height > 4096) {
    s << "image size " << width << "x" << height << " out of range 16..4096";
  } else if (!(fps >= 0.01) || fps > 1000) {
    s << "fps " << fps << " out of range 0.01..1000";
  } else if (tools < -1 || tools > 8) {
    s << "tools " << tools << " out of range 0..8";
  } else if (!(tool_style.size >= 0.25 && tool_style.size <= 5)) {
    s << "tool size " << tool_style.size << " out of range 0.25..5";
  } else if (!(tool_style.span >= 0.1 && tool_style.span <= 0.95)) {
    s << "tool span " << tool_style.span << " out of range 0.1..0.95";
  } else if (!(noise_sigma >= 0) || noise_sigma > 50) {
    s << "noise sigma " << noise_sigma << " out of range 0..50";
  } else if (!(vignetting >= 0) || vignetting > 0.9) {
    s << "vignetting " << vignetting << " out of range 0..0.9";
  } else if (num_tracks < 0 || num_tracks > 100000) {
    s << "tracks " << num_tracks << " out of range 1..100000 (0 = scene default)";
  } else if (msaa < 1 || msaa > 16) {
    s << "msaa " << msaa << " out of range 1..16";
  } else if (grid != 0 && (grid < 3 || grid > 1000)) {
    s << "grid " << grid << " out of range 3..1000 (or 0 for the scene default)";
  } else if (!(stretch >= 0) || stretch > 1) {
    s << "stretch " << stretch << " out of range 0..1";
  } else if (!texture.empty() &&
             (texture.type() != CV_8UC3 || texture.cols < 2 || texture.rows < 2)) {
    s << "texture must be an 8-bit colour image";
  }
  if (s.str().empty()) return true;
  if (why) *why = s.str();
  return false;
}

namespace {

// Sensor noise from a table of standard normal draws indexed by a fast hash of
// (seed, frame, pixel): deterministic, ~2 ns a sample.
class NoiseTable {
 public:
  explicit NoiseTable(uint64_t seed) : table_(1 << 16) {
    Rng rng(seed ^ 0xA5A5A5A5ull);
    for (auto& v : table_) v = static_cast<float>(rng.Gaussian());
  }
  void Apply(cv::Mat* bgr, double sigma, uint64_t frame_seed) const {
    if (sigma <= 0) return;
    Rng rng(frame_seed);
    const size_t n = bgr->total() * 3;
    uchar* p = bgr->data;
    for (size_t i = 0; i < n; i += 4) {
      const uint64_t r = rng.Next();
      for (size_t k = 0; k < 4 && i + k < n; ++k) {
        const float v = p[i + k] + static_cast<float>(sigma) * table_[(r >> (16 * k)) & 0xFFFF];
        p[i + k] = cv::saturate_cast<uchar>(v);
      }
    }
  }

 private:
  std::vector<float> table_;
};

struct Track {
  int face;
  Eigen::Vector3d bary;
};

// Tracks spread over the surface: a jittered grid in texture space, away from the border.
std::vector<Track> PlanTracks(const Scene& scene, int count, Rng* rng) {
  const double aspect = static_cast<double>(scene.grid_nx()) / scene.grid_ny();
  const int gx = std::max(1, static_cast<int>(std::round(std::sqrt(count * aspect))));
  const int gy = std::max(1, (count + gx - 1) / gx);
  std::vector<Track> tracks;
  for (int j = 0; j < gy && static_cast<int>(tracks.size()) < count; ++j) {
    for (int i = 0; i < gx && static_cast<int>(tracks.size()) < count; ++i) {
      const double u = 0.02 + 0.96 * (i + rng->Uniform(0.15, 0.85)) / gx;
      const double v = 0.02 + 0.96 * (j + rng->Uniform(0.15, 0.85)) / gy;
      Track t;
      LocateOnGrid(scene.grid_nx(), scene.grid_ny(), {u, v}, &t.face, &t.bary);
      tracks.push_back(t);
    }
  }
  return tracks;
}

std::vector<std::pair<int, int>> UniqueEdges(const MatrixX3i& F) {
  std::vector<std::pair<int, int>> e;
  for (Eigen::Index f = 0; f < F.rows(); ++f)
    for (int k = 0; k < 3; ++k) {
      int a = F(f, k), b = F(f, (k + 1) % 3);
      if (a > b) std::swap(a, b);
      e.push_back({a, b});
    }
  std::sort(e.begin(), e.end());
  e.erase(std::unique(e.begin(), e.end()), e.end());
  return e;
}

// Frustum culling: keep the triangles not entirely outside one side of the view.
void CullTriangles(const std::vector<float>& pos_cam, const MatrixX3i& F, const Camera& cam,
                   float near_m, std::vector<uint32_t>* indices) {
  const size_t nv = pos_cam.size() / 3;
  std::vector<uint8_t> code(nv);
  const double hx = (0.5 * cam.width + 2) / cam.fx, hy = (0.5 * cam.height + 2) / cam.fy;
  const double ox = (cam.cx - 0.5 * (cam.width - 1)) / cam.fx,
               oy = (cam.cy - 0.5 * (cam.height - 1)) / cam.fy;
  for (size_t i = 0; i < nv; ++i) {
    const double x = pos_cam[3 * i], y = pos_cam[3 * i + 1], z = pos_cam[3 * i + 2];
    uint8_t c = 0;
    if (z < near_m) c |= 1;
    if (x + ox * z < -hx * z) c |= 2;  // left of the view (with a 2-pixel margin)
    if (x + ox * z > hx * z) c |= 4;
    if (y + oy * z < -hy * z) c |= 8;
    if (y + oy * z > hy * z) c |= 16;
    code[i] = c;
  }
  indices->clear();
  for (Eigen::Index f = 0; f < F.rows(); ++f) {
    const int a = F(f, 0), b = F(f, 1), c = F(f, 2);
    if (code[a] & code[b] & code[c]) continue;
    indices->push_back(a);
    indices->push_back(b);
    indices->push_back(c);
  }
}

void ToFloats(const MatrixX3d& M, const Rigid3d& T, bool rotate_only, std::vector<float>* out) {
  out->resize(M.rows() * 3);
  const Eigen::Matrix3d R = T.R();
  for (Eigen::Index i = 0; i < M.rows(); ++i) {
    Eigen::Vector3d p = R * M.row(i).transpose();
    if (!rotate_only) p += T.translation;
    for (int k = 0; k < 3; ++k) (*out)[3 * i + k] = static_cast<float>(p[k]);
  }
}

std::string BuildSequenceYaml(const SceneOptions& o, int level, int num_tracks, const Camera& cam,
                              const Scene& scene, const std::vector<ToolPlan>& tools,
                              const SynthesisSummary& stats, int msaa) {
  YamlWriter y;
  y.Comment("sdslam synthetic sequence (shared/spec/FORMATS.md v1). Units: metres, seconds.");
  y.Value("format_version", kFormatVersion);
  y.Value("generator", "sdslam simulate");
  y.Value("generator_version", "0.1.0");
  y.Value("scene", o.scene);
  y.Value("description", FindScene(o.scene)->description);
  y.Value("level", level);
  y.Value("seed", static_cast<long>(o.seed));
  y.Value("frames", o.frames);
  y.Value("fps", o.fps);
  y.Value("width", o.width);
  y.Value("height", o.height);
  y.BeginMap("units");
  y.Value("length", "metres");
  y.Value("time", "seconds");
  y.Value("depth", "z-depth along the optical axis, metres");
  y.EndMap();
  y.BeginMap("camera");
  y.Value("model", "pinhole, no distortion");
  y.Value("fx", cam.fx);
  y.Value("fy", cam.fy);
  y.Value("cx", cam.cx);
  y.Value("cy", cam.cy);
  y.EndMap();
  scene.Describe(&y);
  y.BeginMap("deformation_measured");
  y.Value("max_vertex_displacement_m", stats.max_vertex_displacement_m);
  y.Value("max_vertex_speed_mps", stats.max_vertex_speed_mps);
  y.Value("max_edge_strain", stats.max_edge_strain);
  y.EndMap();
  y.BeginMap("light");
  const CameraLight l = scene.Light(0, scene.WorldFromCam(0));
  y.Value("model",
          "point light with inverse-square falloff and cos^e spot around the optical axis; "
          "Blinn-Phong");
  y.Value("attached_to_camera", o.scene != "mandala");
  y.Value("intensity", l.intensity);
  y.Value("reference_distance_m", l.reference_distance);
  y.Value("spot_exponent", l.spot_exponent);
  y.Value("ambient", l.ambient);
  y.Value("per_frame", "groundtruth/lights.txt");
  y.EndMap();
  const Material m = scene.SurfaceMaterial();
  y.BeginMap("material");
  y.Value("specular", m.specular);
  y.Value("shininess", m.shininess);
  if (!o.texture.empty()) y.Value("texture_file", o.texture_name);
  y.EndMap();
  DescribeTools(tools, o.tool_style, &y);
  y.BeginMap("noise");
  y.Value("sensor_sigma_grey", o.noise_sigma);
  y.Value("vignetting", o.vignetting);
  y.Value("vignetting_model",
          "brightness x (1 - vignetting r^2), r = distance to the optical centre / half diagonal");
  y.EndMap();
  y.BeginMap("rendering");
  y.Value("renderer", "OSMesa (llvmpipe) OpenGL 3.3 core, offscreen");
  y.Value("msaa_samples", msaa);
  y.Value("depth", "exact camera-frame z of the first surface per pixel, float32 render target");
  y.EndMap();
  y.BeginMap("tracks");
  y.Value("count", num_tracks);
  y.Value(
      "placement",
      "jittered grid in texture space; fixed triangle + barycentric coordinates of the rest mesh");
  y.Value("visibility",
          "in image, in front, facing the camera, not hidden (|rendered depth - z| <= 1 % z), not "
          "on a tool");
  y.EndMap();
  return y.str();
}

}  // namespace

Status SynthesizeSequence(const SceneOptions& o, SequenceSink* sink, const ProgressFn& progress,
                          SynthesisSummary* summary) {
  std::string why;
  if (!o.Check(&why)) return Status::Error(why);
  const auto t_start = std::chrono::steady_clock::now();
  const SceneInfo& info = *FindScene(o.scene);
  SceneParams sp;
  sp.level = o.level < 0 ? info.default_level : o.level;
  sp.seed = o.seed;
  sp.frames = o.frames;
  sp.fps = o.fps;
  sp.stretch = o.stretch;
  sp.grid = o.grid;
  sp.lost_mode = o.lost_mode;
  sp.texture = o.texture;
  const std::unique_ptr<Scene> scene = MakeScene(o.scene, sp);
  SDSLAM_CHECK(scene != nullptr);
  const Camera cam = MakeDefaultCamera(o.width, o.height, o.fps);
  Rng rng(o.seed * 2654435761ull + 99);
  const int num_tools = o.tools < 0 ? info.default_tools : o.tools;
  const std::vector<ToolPlan> tools =
      PlanTools(num_tools, o.frames, scene->ToolScale(), &rng, o.tool_style);
  const int num_tracks = o.num_tracks > 0 ? o.num_tracks : info.default_tracks;
  const std::vector<Track> tracks = PlanTracks(*scene, num_tracks, &rng);
  const TriangleMesh& rest = scene->rest();

  // Pre-pass over the deformation alone (cheap): the measured motion goes into sequence.yaml.
  SynthesisSummary stats;
  {
    const auto edges = UniqueEdges(rest.F);
    std::vector<double> rest_len(edges.size());
    for (size_t e = 0; e < edges.size(); ++e)
      rest_len[e] = (rest.V.row(edges[e].first) - rest.V.row(edges[e].second)).norm();
    MatrixX3d V, Vprev;
    for (int f = 0; f < o.frames; ++f) {
      scene->Deform(f / o.fps, &V);
      stats.max_vertex_displacement_m =
          std::max(stats.max_vertex_displacement_m, (V - rest.V).rowwise().norm().maxCoeff());
      if (f > 0)
        stats.max_vertex_speed_mps =
            std::max(stats.max_vertex_speed_mps, (V - Vprev).rowwise().norm().maxCoeff() * o.fps);
      for (size_t e = 0; e < edges.size(); ++e) {
        const double len = (V.row(edges[e].first) - V.row(edges[e].second)).norm();
        stats.max_edge_strain = std::max(stats.max_edge_strain, std::abs(len / rest_len[e] - 1));
      }
      std::swap(V, Vprev);
    }
  }

  constexpr float kNear = 0.002f, kFar = 20.0f;
  OffscreenRenderer renderer;
  SDSLAM_RETURN_IF_ERROR(renderer.Init(cam, o.msaa, kNear, kFar));
  const int tex = renderer.AddTexture(scene->texture());
  const int tool_tex = o.tool_style.textured ? renderer.AddTexture(ToolTexture(o.seed)) : -1;

  SequenceInfo seq;
  seq.camera = cam;
  seq.rest_mesh = rest;
  seq.num_frames = o.frames;
  seq.sequence_yaml = BuildSequenceYaml(o, sp.level, num_tracks, cam, *scene, tools, stats,
                                        renderer.msaa_samples());
  SDSLAM_RETURN_IF_ERROR(sink->Begin(seq));

  const NoiseTable noise(o.seed);
  const cv::Mat covered = MakeCoveredLensImage(o.seed, o.width, o.height);
  std::vector<float> pos, nrm, uvs(rest.UV.size());
  for (Eigen::Index i = 0; i < rest.UV.rows(); ++i) {
    uvs[2 * i] = static_cast<float>(rest.UV(i, 0));
    uvs[2 * i + 1] = static_cast<float>(rest.UV(i, 1));
  }
  std::vector<uint32_t> indices;
  long visible_total = 0;
  for (int f = 0; f < o.frames; ++f) {
    const double t = f / o.fps;
    FrameSample s;
    s.index = f;
    s.timestamp = t;
    scene->Deform(t, &s.vertices);
    s.world_from_cam = scene->WorldFromCam(t);
    const Rigid3d cam_from_world = s.world_from_cam.Inverse();
    const MatrixX3d N = VertexNormals(s.vertices, rest.F);
    ToFloats(s.vertices, cam_from_world, false, &pos);
    ToFloats(N, cam_from_world, true, &nrm);
    CullTriangles(pos, rest.F, cam, kNear, &indices);

    std::vector<DrawItem> items;
    DrawItem surface;
    surface.positions = pos.data();
    surface.normals = nrm.data();
    surface.uvs = uvs.data();
    surface.num_vertices = rest.num_vertices();
    surface.indices = indices.data();
    surface.num_triangles = static_cast<int>(indices.size() / 3);
    surface.material = scene->SurfaceMaterial();
    surface.material.texture = tex;
    if (surface.num_triangles > 0) items.push_back(surface);
    std::vector<ToolMesh> tool_meshes(2 * tools.size());
    for (size_t k = 0; k < tools.size(); ++k) {
      ToolMesh& shaft = tool_meshes[2 * k];
      ToolMesh& jaws = tool_meshes[2 * k + 1];
      if (!BuildToolMesh(tools[k], f, cam, scene->SurfaceDistance(t), &shaft, &jaws)) continue;
      for (ToolMesh* m : {&shaft, &jaws}) {
        DrawItem it;
        it.positions = m->positions.data();
        it.normals = m->normals.data();
        if (tool_tex >= 0 && m == &shaft) {
          it.uvs = m->uvs.data();
          it.material.texture = tool_tex;
        }
        it.num_vertices = static_cast<int>(m->positions.size() / 3);
        it.indices = m->indices.data();
        it.num_triangles = static_cast<int>(m->indices.size() / 3);
        it.material.is_tool = true;
        it.material.color = m == &shaft ? Eigen::Vector3f(0.62f, 0.60f, 0.58f)
                                        : Eigen::Vector3f(0.35f, 0.35f, 0.36f);
        it.material.specular = 0.9f;
        it.material.shininess = 40;
        items.push_back(it);
      }
    }
    const CameraLight light = scene->Light(t, s.world_from_cam);
    s.light_in_cam = light.position_in_cam.cast<double>();
    s.light_intensity = light.intensity;
    RenderOutput out;
    renderer.Render(items, light, static_cast<float>(o.vignetting), &out);
    const bool covered_now = scene->LensCovered(f);
    if (covered_now) {
      out.bgr = covered.clone();
      out.depth.setTo(0);
      out.mask.setTo(0);
    }
    noise.Apply(&out.bgr, o.noise_sigma,
                o.seed * 1000003ull + static_cast<uint64_t>(f) * 7919ull + 1);
    if (cv::countNonZero(out.mask) > 0) ++stats.tool_frames;
    s.image = out.bgr;
    s.depth = out.depth;
    s.mask = out.mask;

    // Ground-truth tracks with visibility from the rendered depth and mask.
    const MatrixX3d FN = FaceNormals(s.vertices, rest.F);
    const Eigen::Vector3d centre = s.world_from_cam.translation;
    s.tracks.resize(tracks.size());
    for (size_t k = 0; k < tracks.size(); ++k) {
      const Track& tr = tracks[k];
      Eigen::Vector3d p = Eigen::Vector3d::Zero();
      for (int c = 0; c < 3; ++c) p += tr.bary[c] * s.vertices.row(rest.F(tr.face, c)).transpose();
      const Eigen::Vector3d pc = cam_from_world * p;
      TrackRow& row = s.tracks[k];
      row.frame = f;
      row.track_id = static_cast<int>(k);
      row.p_in_world = p;
      row.uv = cam.Project(pc);
      bool vis = !covered_now && pc.z() > kNear && cam.InImage(row.uv) &&
                 FN.row(tr.face).dot(centre - p) > 0;
      if (vis) {
        const int x = static_cast<int>(std::lround(row.uv.x())),
                  y = static_cast<int>(std::lround(row.uv.y()));
        const float d = out.depth.at<float>(y, x);
        vis = d > 0 && std::abs(d - pc.z()) <= 0.01 * pc.z() && out.mask.at<uchar>(y, x) == 0;
      }
      row.visible = vis;
      visible_total += vis;
    }
    SDSLAM_RETURN_IF_ERROR(sink->Add(std::move(s)));
    if (progress) progress(f + 1, o.frames);
  }
  SDSLAM_RETURN_IF_ERROR(sink->End());
  stats.frames = o.frames;
  stats.num_tracks = static_cast<int>(tracks.size());
  stats.mean_visible_tracks = static_cast<double>(visible_total) / o.frames;
  stats.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t_start).count();
  if (summary) *summary = stats;
  return Status::Ok();
}

}  // namespace sdslam
