// Where `sdslam run` gets its frames: a sequence folder (docs/formats.md; tool masks from
// groundtruth/masks on request), a folder of images with a calib.yaml, or a video file with
// a calib.yaml, so a user can point it at their own endoscopy recording.
#pragma once

#include <memory>
#include <string>

#include <opencv2/core.hpp>

#include "core/camera.h"
#include "core/status.h"

namespace sdslam {

struct SourceFrame {
  int index = 0;
  double timestamp = 0;
  cv::Mat image;     // 8-bit BGR or grey
  cv::Mat mask;      // empty, or CV_8UC1 with 255 on tools
  std::string name;  // the file (or video) it came from, for error messages
};

class FrameSource {
 public:
  virtual ~FrameSource() = default;
  virtual const Camera& camera() const = 0;
  virtual std::string description() const = 0;
  // Frames announced (a video's count may be approximate); -1 when unknown.
  virtual int num_frames() const = 0;
  // False at the end; errors for unreadable frames name the file.
  virtual Status Next(SourceFrame* frame, bool* got) = 0;
};

Status OpenSequenceSource(const std::string& dir, bool gt_masks, std::unique_ptr<FrameSource>* out);
Status OpenImageFolderSource(const std::string& dir, const std::string& calib,
                             std::unique_ptr<FrameSource>* out);
Status OpenVideoSource(const std::string& path, const std::string& calib,
                       std::unique_ptr<FrameSource>* out);

}  // namespace sdslam
