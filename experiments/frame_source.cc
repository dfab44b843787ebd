#include "experiments/frame_source.h"

#include <algorithm>
#include <cctype>
#include <filesystem>
#include <vector>

#include <opencv2/imgcodecs.hpp>
#include <opencv2/videoio.hpp>

#include "io/calib_io.h"
#include "io/sequence.h"

namespace sdslam {

namespace {

class SequenceSource : public FrameSource {
 public:
  Status Open(const std::string& dir, bool gt_masks) {
    SDSLAM_RETURN_IF_ERROR(seq_.Open(dir));
    if (gt_masks && !std::filesystem::is_directory(dir + "/groundtruth/masks"))
      return Status::Error(dir + ": --gt-masks given but the sequence has no groundtruth/masks/");
    gt_masks_ = gt_masks;
    return Status::Ok();
  }
  const Camera& camera() const override { return seq_.camera(); }
  std::string description() const override { return "sequence " + seq_.dir(); }
  int num_frames() const override { return seq_.num_frames(); }
  Status Next(SourceFrame* f, bool* got) override {
    *got = false;
    if (next_ >= seq_.num_frames()) return Status::Ok();
    f->index = next_;
    f->timestamp = seq_.times()[next_];
    f->name = seq_.ImagePath(next_);
    SDSLAM_RETURN_IF_ERROR(seq_.LoadImage(next_, &f->image));
    f->mask.release();
    if (gt_masks_) SDSLAM_RETURN_IF_ERROR(seq_.LoadMask(next_, &f->mask));
    ++next_;
    *got = true;
    return Status::Ok();
  }

 private:
  SequenceReader seq_;
  bool gt_masks_ = false;
  int next_ = 0;
};

class ImageFolderSource : public FrameSource {
 public:
  Status Open(const std::string& dir, const std::string& calib) {
    dir_ = dir;
    std::error_code ec;
    if (!std::filesystem::is_directory(dir, ec)) return Status::Error(dir + ": not a folder");
    SDSLAM_RETURN_IF_ERROR(ReadCalib(calib, &camera_));
    for (const auto& e : std::filesystem::directory_iterator(dir, ec)) {
      if (!e.is_regular_file()) continue;
      std::string ext = e.path().extension().string();
      std::transform(ext.begin(), ext.end(), ext.begin(),
                     [](unsigned char c) { return std::tolower(c); });
      if (ext == ".png" || ext == ".jpg" || ext == ".jpeg" || ext == ".bmp" || ext == ".tif" ||
          ext == ".tiff" || ext == ".ppm" || ext == ".pgm")
        files_.push_back(e.path().string());
    }
    if (ec) return Status::Error(dir + ": cannot list: " + ec.message());
    if (files_.empty())
      return Status::Error(dir + ": no images (.png, .jpg, .jpeg, .bmp, .tif, .ppm, .pgm)");
    std::sort(files_.begin(), files_.end());
    return Status::Ok();
  }
  const Camera& camera() const override { return camera_; }
  std::string description() const override {
    return "images " + dir_ + " (" + std::to_string(files_.size()) + ")";
  }
  int num_frames() const override { return static_cast<int>(files_.size()); }
  Status Next(SourceFrame* f, bool* got) override {
    *got = false;
    if (next_ >= static_cast<int>(files_.size())) return Status::Ok();
    f->index = next_;
    f->timestamp = next_ / camera_.fps;
    f->name = files_[next_];
    f->image = cv::imread(files_[next_], cv::IMREAD_COLOR);
    if (f->image.empty()) return Status::Error(files_[next_] + ": cannot read the image");
    f->mask.release();
    ++next_;
    *got = true;
    return Status::Ok();
  }

 private:
  std::string dir_;
  Camera camera_;
  std::vector<std::string> files_;
  int next_ = 0;
};

class VideoSource : public FrameSource {
 public:
  Status Open(const std::string& path, const std::string& calib) {
    path_ = path;
    if (!std::filesystem::is_regular_file(path))
      return Status::Error(path + ": no such video file");
    SDSLAM_RETURN_IF_ERROR(ReadCalib(calib, &camera_));
    if (!cap_.open(path))
      return Status::Error(path + ": cannot open the video (unknown format or codec)");
    count_ = static_cast<int>(cap_.get(cv::CAP_PROP_FRAME_COUNT));
    if (count_ <= 0) count_ = -1;
    return Status::Ok();
  }
  const Camera& camera() const override { return camera_; }
  std::string description() const override { return "video " + path_; }
  int num_frames() const override { return count_; }
  Status Next(SourceFrame* f, bool* got) override {
    *got = false;
    cv::Mat img;
    if (!cap_.read(img) || img.empty()) return Status::Ok();
    f->index = next_;
    f->timestamp = next_ / camera_.fps;
    f->name = path_;  // the system names the frame in its errors ("frame N: ...")
    f->image = img;
    f->mask.release();
    ++next_;
    *got = true;
    return Status::Ok();
  }

 private:
  std::string path_;
  Camera camera_;
  cv::VideoCapture cap_;
  int count_ = -1, next_ = 0;
};

}  // namespace

Status OpenSequenceSource(const std::string& dir, bool gt_masks,
                          std::unique_ptr<FrameSource>* out) {
  auto s = std::make_unique<SequenceSource>();
  SDSLAM_RETURN_IF_ERROR(s->Open(dir, gt_masks));
  *out = std::move(s);
  return Status::Ok();
}

Status OpenImageFolderSource(const std::string& dir, const std::string& calib,
                             std::unique_ptr<FrameSource>* out) {
  auto s = std::make_unique<ImageFolderSource>();
  SDSLAM_RETURN_IF_ERROR(s->Open(dir, calib));
  *out = std::move(s);
  return Status::Ok();
}

Status OpenVideoSource(const std::string& path, const std::string& calib,
                       std::unique_ptr<FrameSource>* out) {
  auto s = std::make_unique<VideoSource>();
  SDSLAM_RETURN_IF_ERROR(s->Open(path, calib));
  *out = std::move(s);
  return Status::Ok();
}

}  // namespace sdslam
