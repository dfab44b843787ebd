// sdslam segment: the tool segmenter on a sequence, an image folder or a video; writes the
// masks and, against a sequence's ground-truth masks, IoU, precision and recall.
#include <algorithm>
#include <chrono>
#include <cstdio>
#include <filesystem>
#include <string>
#include <vector>

#include <opencv2/imgcodecs.hpp>
#include <opencv2/videoio.hpp>

#include "experiments/command_line.h"
#include "experiments/commands.h"
#include "experiments/masking.h"
#include "experiments/output_dir.h"
#include "experiments/progress.h"
#include "io/atomic_file.h"
#include "io/json_writer.h"
#include "io/sequence.h"
#include "io/yaml_writer.h"

namespace sdslam {

namespace {

std::vector<std::string> ImageFiles(const std::string& dir) {
  std::vector<std::string> files;
  std::error_code ec;
  for (const auto& e : std::filesystem::directory_iterator(dir, ec)) {
    std::string ext = e.path().extension().string();
    std::transform(ext.begin(), ext.end(), ext.begin(), ::tolower);
    if (ext == ".png" || ext == ".jpg" || ext == ".jpeg" || ext == ".bmp" || ext == ".tif" ||
        ext == ".tiff")
      files.push_back(e.path().string());
  }
  std::sort(files.begin(), files.end());
  return files;
}

}  // namespace

int SegmentCommand(int argc, char** argv) {
  std::string sequence, images, video, out;
  CnnMaskOptions cnn;
  int max_frames = 0;
  bool quiet = false;
  CommandLine cl(
      "segment",
      "sdslam segment (--sequence SEQ | --images DIR | --video FILE) --out DIR [--model DIR]",
      "The surgical-tool segmenter (the CNN of `sdslam run --mask cnn`) on every frame. Writes "
      "DIR/masks/%06d.png\n(255 on tool pixels) and DIR/segment.yaml; on a sequence with "
      "ground truth also DIR/metrics.json:\npixel IoU, precision and recall against its masks, "
      "and the time per frame.");
  cl.Plain("sequence", &sequence, "sequence folder (docs/formats.md)");
  cl.Plain("images", &images, "folder of images, sorted by name");
  cl.Plain("video", &video, "video file");
  cl.Plain("out", &out, "output folder");
  cl.String("model", "cnn.model", &cnn.model,
            std::string("segmenter folder; empty: assets/models/") + kDefaultToolSegmenter);
  cl.Double("threshold", "cnn.threshold", &cnn.threshold,
            "tool probability threshold; 0: the model's own (its model.yaml)");
  cl.Int("refine-radius", "cnn.refine_radius", &cnn.refine_radius,
         "guided-filter radius on the probability; -1: the model's own, 0: off");
  cl.Int("edge-margin", "cnn.edge_margin", &cnn.edge_margin,
         "keep only mask components within N pixels of the frame's edge; -1: all");
  cl.Int("frames", "frames", &max_frames, "at most N frames; 0 = all");
  cl.PlainSwitch("quiet", &quiet, "no progress output");
  cl.Require("out");
  if (const int code = cl.Parse(argc, argv); code >= 0) return code;
  if (!sequence.empty() + !images.empty() + !video.empty() != 1)
    return ReportError("segment", "give exactly one of --sequence, --images, --video", 2);
  std::string why;
  if (!cnn.Check(&why)) return ReportError("segment", cl.Explain("cnn." + why), 2);
  if (max_frames < 0) return ReportError("segment", "frames must be >= 0 (--frames)", 2);
  ToolSegmenter seg;
  Status st = LoadToolSegmenter(ToolSegmenterDir(cnn.model), &seg);
  if (!st.ok()) return ReportError("segment", st.message(), 1);
  const std::string model_path = seg.path;
  const double threshold = cnn.threshold > 0 ? cnn.threshold : seg.threshold;
  const int refine_radius = cnn.refine_radius >= 0 ? cnn.refine_radius : seg.refine_radius;
  const std::string refine_guide = seg.refine_colour ? "colour" : "grey";
  const auto provider = MakeCnnMask(std::move(seg), cnn);

  // The frames: a sequence (with its masks when it has ground truth), images, or a video.
  SequenceReader reader;
  std::vector<std::string> files;
  cv::VideoCapture cap;
  int total = -1;
  bool truth = false;
  if (!sequence.empty()) {
    st = reader.Open(sequence);
    if (!st.ok()) return ReportError("segment", st.message(), 1);
    total = reader.num_frames();
    truth = reader.has_groundtruth();
  } else if (!images.empty()) {
    files = ImageFiles(images);
    if (files.empty())
      return ReportError("segment", images + ": no images (png, jpg, bmp, tif)", 1);
    total = static_cast<int>(files.size());
  } else if (!cap.open(video)) {
    return ReportError("segment", video + ": cannot open the video", 1);
  }
  if (max_frames > 0 && total >= 0) total = std::min(total, max_frames);

  StagedOutputDir staged;
  st = staged.Begin(out, "segment.yaml", "# sdslam segment");
  if (st.ok()) st = MakeDirectories(staged.staging_dir() + "/masks");
  if (!st.ok()) return ReportError("segment", st.message(), 1);
  ProgressLine progress("segment", quiet);
  long tp = 0, fp = 0, fn = 0, predicted = 0, pixels = 0;
  std::vector<double> ms;
  int n = 0;
  for (;; ++n) {
    if (max_frames > 0 && n >= max_frames) break;
    cv::Mat img, gt;
    std::string name;
    if (!sequence.empty()) {
      if (n >= reader.num_frames()) break;
      st = reader.LoadImage(n, &img);
      if (st.ok() && truth) st = reader.LoadMask(n, &gt);
      name = reader.ImagePath(n);
    } else if (!images.empty()) {
      if (n >= static_cast<int>(files.size())) break;
      name = files[n];
      img = cv::imread(name, cv::IMREAD_COLOR);
      if (img.empty()) st = Status::Error(name + ": unreadable image");
    } else {
      if (!cap.read(img) || img.empty()) break;
      name = video + " frame " + std::to_string(n);
    }
    if (!st.ok()) return ReportError("segment", st.message(), 1);
    cv::Mat mask;
    const auto t0 = std::chrono::steady_clock::now();
    st = provider->Compute(img, &mask);
    ms.push_back(
        std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count());
    if (!st.ok()) return ReportError("segment", name + ": " + st.message(), 1);
    char file[64];
    std::snprintf(file, sizeof file, "/masks/%06d.png", n);
    const std::string path = staged.staging_dir() + file;
    if (!cv::imwrite(path, mask)) return ReportError("segment", path + ": cannot write", 1);
    predicted += cv::countNonZero(mask);
    pixels += static_cast<long>(mask.total());
    if (!gt.empty()) {
      const cv::Mat t = gt > 0, p = mask > 0;
      tp += cv::countNonZero(t & p);
      fp += cv::countNonZero(~t & p);
      fn += cv::countNonZero(t & ~p);
    }
    progress.Update(n + 1, total);
  }
  progress.Finish();
  if (n == 0) return ReportError("segment", "no frames to segment", 1);
  std::vector<double> sorted = ms;
  std::sort(sorted.begin(), sorted.end());
  const double median_ms = sorted[sorted.size() / 2];
  YamlWriter y;
  y.Comment("sdslam segment");
  y.Value("command", JoinCommandLine(argc + 1, argv - 1));
  y.Value("input", !sequence.empty() ? sequence : !images.empty() ? images : video);
  y.Value("model", model_path);
  y.Value("threshold", threshold);
  y.Value("refine_radius", refine_radius);
  y.Value("refine_guide", refine_guide);
  y.Value("edge_margin", cnn.edge_margin);
  y.Value("frames", n);
  y.Value("ms_per_frame_median", median_ms);
  y.Value("predicted_fraction", static_cast<double>(predicted) / pixels);
  st = WriteFileAtomic(staged.staging_dir() + "/segment.yaml", y.str());
  if (st.ok() && truth) {
    JsonWriter j;
    j.Value("sequence", sequence);
    j.Value("model", model_path);
    j.Value("threshold", threshold);
    j.Value("refine_radius", refine_radius);
    j.Value("refine_guide", refine_guide);
    j.Value("edge_margin", cnn.edge_margin);
    j.Value("frames", n);
    const long u = tp + fp + fn;
    // No tool in the truth and none predicted: nothing to score (null), not a perfect 1.
    j.Value("iou", u > 0 ? std::optional<double>(static_cast<double>(tp) / u) : std::nullopt);
    j.Value("precision", tp + fp > 0 ? std::optional<double>(static_cast<double>(tp) / (tp + fp))
                                     : std::nullopt);
    j.Value("recall", tp + fn > 0 ? std::optional<double>(static_cast<double>(tp) / (tp + fn))
                                  : std::nullopt);
    j.Value("tool_fraction_true", static_cast<double>(tp + fn) / pixels);
    j.Value("tool_fraction_predicted", static_cast<double>(predicted) / pixels);
    j.Value("ms_per_frame", median_ms);
    st = WriteFileAtomic(staged.staging_dir() + "/metrics.json", j.str());
  }
  if (st.ok()) st = staged.Commit();
  if (!st.ok()) return ReportError("segment", st.message(), 1);
  if (truth && tp + fp + fn > 0)
    std::printf(
        "segment: %d frames, IoU %.3f, precision %.3f, recall %.3f, %.1f ms per frame; "
        "wrote %s\n",
        n, static_cast<double>(tp) / (tp + fp + fn),
        tp + fp ? static_cast<double>(tp) / (tp + fp) : 0.0,
        tp + fn ? static_cast<double>(tp) / (tp + fn) : 0.0, median_ms, out.c_str());
  else
    std::printf("segment: %d frames, %.4f of the pixels masked, %.1f ms per frame; wrote %s\n", n,
                static_cast<double>(predicted) / pixels, median_ms, out.c_str());
  return 0;
}

}  // namespace sdslam
