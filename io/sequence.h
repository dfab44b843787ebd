// A sequence folder (docs/formats.md): the in-memory frame sample, the sink the
// generator writes into, the folder writer and the folder reader.
#pragma once

#include <fstream>
#include <memory>
#include <string>
#include <vector>

#include <opencv2/core.hpp>

#include "core/camera.h"
#include "core/mesh.h"
#include "core/rigid3.h"
#include "core/status.h"
#include "io/tracks_io.h"
#include "io/tum_io.h"

namespace sdslam {

inline constexpr int kFormatVersion = 1;

struct SequenceInfo {
  Camera camera;
  TriangleMesh rest_mesh;     // the surface at rest, world frame, t = 0
  std::string sequence_yaml;  // the full text of sequence.yaml
  int num_frames = 0;
};

// One frame with its ground truth.
struct FrameSample {
  int index = 0;
  double timestamp = 0;
  Rigid3d world_from_cam;
  cv::Mat image;                 // CV_8UC3, BGR
  cv::Mat depth;                 // CV_32FC1, z-depth in metres, 0 where nothing is hit
  cv::Mat mask;                  // CV_8UC1, 255 on tools
  MatrixX3d vertices;            // world positions of the rest mesh's vertices at this frame
  std::vector<TrackRow> tracks;  // one row per track
  Eigen::Vector3d light_in_cam = Eigen::Vector3d::Zero();
  double light_intensity = 0;
};

class SequenceSink {
 public:
  virtual ~SequenceSink() = default;
  virtual Status Begin(const SequenceInfo& info) = 0;
  virtual Status Add(FrameSample frame) = 0;
  virtual Status End() = 0;  // after the last frame: every file complete
};

// Keeps every frame in memory (tests, benchmarks): the generator's output without files.
class MemorySequence : public SequenceSink {
 public:
  Status Begin(const SequenceInfo& info) override {
    this->info = info;
    return Status::Ok();
  }
  Status Add(FrameSample frame) override {
    if (images_only) {
      frame.depth.release();
      frame.vertices.resize(0, 3);
      frame.tracks.clear();
    }
    frames.push_back(std::move(frame));
    return Status::Ok();
  }
  Status End() override { return Status::Ok(); }
  bool images_only =
      false;  // drop depth, vertices and tracks as they arrive (keep image, mask, pose)
  SequenceInfo info;
  std::vector<FrameSample> frames;
};

// Six-digit zero-padded frame name: 42 -> "000042".
std::string FrameName(int index);

// Writes the folder layout of docs/formats.md. Images are encoded on a background thread;
// every file appears complete (written to .tmp, then renamed) or not at all.
class FolderSequenceWriter : public SequenceSink {
 public:
  struct Options {
    int png_compression = 1;  // zlib level for PNGs, 0..9 (1: fast, files ~15 % larger)
    int queue_capacity = 4;   // frames buffered for the encoder thread
  };
  explicit FolderSequenceWriter(std::string dir);
  FolderSequenceWriter(std::string dir, Options options);
  ~FolderSequenceWriter() override;
  Status Begin(const SequenceInfo& info) override;
  Status Add(FrameSample frame) override;
  Status End() override;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

// What a sequence folder holds, in 16 hex digits: FNV-1a (64 bit) over sequence.yaml (when
// present), calib.yaml and times.txt. `sdslam run` records it in run.yaml and `sdslam evaluate`
// compares it, so a run is not scored against another sequence. A copy of the folder, or the
// same sequence generated again, has the same fingerprint.
std::string SequenceFingerprint(const std::string& dir);

// Reads a sequence folder. Open() checks calib.yaml, times.txt and images/; ground truth
// is optional and loaded on demand.
class SequenceReader {
 public:
  Status Open(const std::string& dir);
  const std::string& dir() const { return dir_; }
  const Camera& camera() const { return camera_; }
  int num_frames() const { return static_cast<int>(times_.size()); }
  const std::vector<double>& times() const { return times_; }
  bool has_groundtruth() const;
  // Ok, or an error naming the folder when it has no ground truth (experiments need it).
  Status RequireGroundTruth() const;
  std::string Fingerprint() const;  // SequenceFingerprint(dir())

  std::string ImagePath(int frame) const;
  // Loads frame `frame` (BGR, CV_8UC3); errors name the file (missing, unreadable, wrong size).
  Status LoadImage(int frame, cv::Mat* bgr) const;
  Status LoadDepth(int frame, cv::Mat* depth) const;  // CV_32FC1
  Status LoadMask(int frame, cv::Mat* mask) const;    // CV_8UC1
  Status LoadPoses(std::vector<StampedPose>* poses) const;
  Status LoadTracks(std::vector<TrackRow>* rows) const;
  Status LoadRestMesh(TriangleMesh* mesh) const;
  // All frames' vertices, frame-major, as written in mesh/vertices.bin.
  Status LoadVertices(int num_vertices, std::vector<MatrixX3d>* per_frame) const;

 private:
  std::string dir_;
  Camera camera_;
  std::vector<double> times_;
};

// mesh/vertices.bin a frame at a time (LoadVertices holds every frame: a 3000-frame sequence of
// a 101 x 101 mesh is 0.7 GB of doubles). Errors name the file.
class VertexFrameReader {
 public:
  Status Open(const SequenceReader& sequence, int num_vertices);  // checks the file's size
  Status Read(int frame, MatrixX3d* vertices);

 private:
  std::string path_;
  int nv_ = 0, frames_ = 0;
  std::ifstream in_;
  std::vector<float> buffer_;
};

}  // namespace sdslam
