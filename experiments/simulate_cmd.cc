// sdslam simulate: writes a synthetic sequence (docs/formats.md) with exact ground truth.
#include <cstdio>
#include <filesystem>
#include <opencv2/imgcodecs.hpp>
#include <string>

#include "experiments/command_line.h"
#include "experiments/commands.h"
#include "experiments/output_dir.h"
#include "experiments/progress.h"
#include "io/atomic_file.h"
#include "io/sequence.h"
#include "sim/scene.h"
#include "sim/synthesize.h"

namespace sdslam {

int SimulateCommand(int argc, char** argv) {
  SceneOptions o;
  std::string out, texture;
  bool list = false, quiet = false, no_noise = false;
  CommandLine cl(
      "simulate", "sdslam simulate --scene NAME --out DIR [options]",
      "Renders a deforming, textured scene offscreen (OSMesa) and writes images with exact ground\n"
      "truth: poses, z-depth, tool masks, point tracks, the deformed mesh and the light.");
  cl.String("scene", "scene", &o.scene, "scene name (see --list-scenes)");
  cl.Int("level", "level", &o.level,
         "deformation level 0 (rigid) .. 4 (aggressive); -1 = the scene's default");
  cl.Int("frames", "frames", &o.frames, "number of frames");
  cl.Uint64("seed", "seed", &o.seed,
            "random seed (texture details, motion phases, tracks, noise, tools)");
  cl.Plain("out", &out, "output sequence folder (replaced only if it holds an sdslam sequence)");
  cl.Int("width", "width", &o.width, "image width, pixels");
  cl.Int("height", "height", &o.height, "image height, pixels");
  cl.Double("fps", "fps", &o.fps, "frames per second");
  cl.String("texture", "texture", &texture,
            "image file to print on the surface instead of the procedural texture");
  cl.Int("tools", "tools", &o.tools,
         "number of surgical tools; -1 = the scene's default (heart 1, others 0)");
  cl.Double("tool-size", "tool_style.size", &o.tool_style.size,
            "tool shaft radius and jaws, times the scene's typical size (0.25..5)");
  cl.Double("tool-span", "tool_style.span", &o.tool_style.span,
            "share of the sequence each tool is in view (0.1..0.95)");
  cl.Bool("tool-textured", "tool_style.textured", &o.tool_style.textured,
          "dark bands and marks on the tool shafts (features trackers can lock onto)");
  cl.Double("noise", "noise_sigma", &o.noise_sigma, "sensor noise std. dev., grey levels");
  cl.Double("vignetting", "vignetting", &o.vignetting,
            "darkening at the image corners, fraction 0..0.9");
  cl.Switch("no-noise", {{"noise_sigma", "0"}, {"vignetting", "0"}},
            "turn sensor noise and vignetting off");
  cl.Int("tracks", "num_tracks", &o.num_tracks,
         "ground-truth point tracks over the surface; 0 = scene default (mandala 600, organ "
         "1500, heart 800, exploration 2400)");
  cl.Int("msaa", "msaa", &o.msaa, "anti-aliasing samples per pixel for the colour image");
  cl.Int("grid", "grid", &o.grid, "surface mesh vertices along its longer side; 0 = scene default");
  cl.Double("stretch", "stretch", &o.stretch,
            "mandala: weight 0..1 of an extra non-isometric (stretching) wave");
  cl.table().Enum("lost_mode", &o.lost_mode, LostModeName, ParseLostMode,
                  {LostMode::kCover, LostMode::kPullout}, "exploration: how the view is lost");
  cl.Flag("lost-mode", "lost_mode");
  cl.PlainSwitch("list-scenes", &list, "list the scenes, one line each, and exit");
  cl.PlainSwitch("quiet", &quiet, "no progress output");
  if (const int code = cl.Parse(argc, argv); code >= 0) return code;
  if (list) {
    for (const auto& s : ListScenes())
      std::printf("%-12s %s (default level %d, tools %d, tracks %d)\n", s.name.c_str(),
                  s.description.c_str(), s.default_level, s.default_tools, s.default_tracks);
    return 0;
  }
  if (out.empty())
    return ReportError("simulate", "missing required option --out DIR (see --help)", 2);
  if (no_noise) {
    o.noise_sigma = 0;
    o.vignetting = 0;
  }
  if (!texture.empty()) {
    if (!std::filesystem::is_regular_file(texture))
      return ReportError("simulate", "texture " + texture + ": no such file", 1);
    o.texture = cv::imread(texture, cv::IMREAD_COLOR);
    if (o.texture.empty())
      return ReportError("simulate", "texture " + texture + ": cannot read as an image", 1);
    o.texture_name = std::filesystem::path(texture).filename().string();
  }
  std::string why;
  if (!o.Check(&why)) return ReportError("simulate", cl.Explain(why), 2);

  // Write into a sibling staging folder, then swap it in: the sequence appears complete or not at
  // all.
  StagedOutputDir staged;
  Status st = staged.Begin(out, SequenceFolderKind());
  if (!st.ok()) return ReportError("simulate", st.message(), 1);
  FolderSequenceWriter writer(staged.staging_dir());
  ProgressLine progress("simulate " + o.scene, quiet);
  SynthesisSummary summary;
  st = SynthesizeSequence(
      o, &writer, [&](int done, int total) { progress.Update(done, total); }, &summary);
  progress.Finish();
  if (st.ok()) st = staged.Commit();
  if (!st.ok()) {
    staged.Abort();
    return ReportError("simulate", st.message(), 1);
  }
  const int level = o.level < 0 ? FindScene(o.scene)->default_level : o.level;
  std::printf("sequence %s\n", out.c_str());
  std::printf("  scene %s, level %d, seed %llu: %d frames %dx%d at %g fps\n", o.scene.c_str(),
              level, static_cast<unsigned long long>(o.seed), summary.frames, o.width, o.height,
              o.fps);
  std::printf("  tracks %d (%.1f visible per frame on average), tool frames %d\n",
              summary.num_tracks, summary.mean_visible_tracks, summary.tool_frames);
  std::printf(
      "  deformation: max vertex displacement %.4f m, max vertex speed %.4f m/s, max edge strain "
      "%.4f\n",
      summary.max_vertex_displacement_m, summary.max_vertex_speed_mps, summary.max_edge_strain);
  std::printf("  written in %.1f s (%.1f frames/s)\n", summary.seconds,
              summary.frames / std::max(1e-9, summary.seconds));
  return 0;
}

}  // namespace sdslam
