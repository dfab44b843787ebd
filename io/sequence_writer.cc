#include <bit>
#include <condition_variable>
#include <deque>
#include <mutex>
#include <optional>
#include <thread>

#include <opencv2/imgcodecs.hpp>

#include "io/atomic_file.h"
#include "io/calib_io.h"
#include "io/ply_io.h"
#include "io/sequence.h"
#include "io/text_io.h"

namespace sdslam {

std::string FrameName(int index) {
  char buf[16];
  std::snprintf(buf, sizeof(buf), "%06d", index);
  return buf;
}

namespace {
Status EncodeAndWrite(const std::string& path, const std::string& ext, const cv::Mat& img,
                      const std::vector<int>& params) {
  std::vector<uchar> buf;
  try {
    if (!cv::imencode(ext, img, buf, params))
      return Status::Error(path + ": image encoding failed");
  } catch (const cv::Exception& e) {
    return Status::Error(path + ": image encoding failed (" + std::string(e.what()) + ")");
  }
  return WriteFileAtomic(path,
                         std::string_view(reinterpret_cast<const char*>(buf.data()), buf.size()));
}
}  // namespace

struct FolderSequenceWriter::Impl {
  std::string dir;
  Options options;
  int num_vertices = 0;
  AtomicFile poses, tracks, vertices, lights;
  std::vector<double> times;

  // Encoder thread and its bounded queue.
  std::mutex mu;
  std::condition_variable cv_push, cv_pop;
  std::deque<FrameSample> queue;
  bool closing = false;
  Status worker_status;
  std::thread worker;

  Status WriteFrame(const FrameSample& f) {
    const std::string name = FrameName(f.index);
    // Huffman-only deflate: half the time of level-1 deflate, and smaller files for
    // rendered images (measured 16 ms vs 30 ms, 616 kB vs 671 kB for a 640x480 mandala frame).
    const std::vector<int> png = {cv::IMWRITE_PNG_COMPRESSION, options.png_compression,
                                  cv::IMWRITE_PNG_STRATEGY, cv::IMWRITE_PNG_STRATEGY_HUFFMAN_ONLY};
    SDSLAM_RETURN_IF_ERROR(EncodeAndWrite(dir + "/images/" + name + ".png", ".png", f.image, png));
    SDSLAM_RETURN_IF_ERROR(
        EncodeAndWrite(dir + "/groundtruth/depth/" + name + ".tiff", ".tiff", f.depth, {}));
    SDSLAM_RETURN_IF_ERROR(
        EncodeAndWrite(dir + "/groundtruth/masks/" + name + ".png", ".png", f.mask, png));
    poses.Write(FormatTumLine(f.timestamp, f.world_from_cam));
    std::string rows;
    rows.reserve(f.tracks.size() * 72);
    for (const auto& r : f.tracks) AppendTrackRow(&rows, r);
    tracks.Write(rows);
    std::vector<float> v(static_cast<size_t>(f.vertices.rows()) * 3);
    for (Eigen::Index i = 0; i < f.vertices.rows(); ++i)
      for (int k = 0; k < 3; ++k) v[3 * i + k] = static_cast<float>(f.vertices(i, k));
    static_assert(std::endian::native == std::endian::little, "vertices.bin is little-endian");
    vertices.Write(
        std::string_view(reinterpret_cast<const char*>(v.data()), v.size() * sizeof(float)));
    std::string l;
    AppendFixed(&l, f.timestamp, 6);
    for (int k = 0; k < 3; ++k) {
      l += ' ';
      AppendFixed(&l, f.light_in_cam[k], 6);
    }
    l += ' ';
    AppendFixed(&l, f.light_intensity, 6);
    l += '\n';
    lights.Write(l);
    return Status::Ok();
  }

  void Run() {
    while (true) {
      std::optional<FrameSample> f;
      {
        std::unique_lock<std::mutex> lock(mu);
        cv_pop.wait(lock, [&] { return closing || !queue.empty(); });
        if (queue.empty()) return;
        f = std::move(queue.front());
        queue.pop_front();
      }
      cv_push.notify_one();
      Status st = WriteFrame(*f);
      if (!st.ok()) {
        std::lock_guard<std::mutex> lock(mu);
        if (worker_status.ok()) worker_status = st;
      }
    }
  }

  void StopWorker() {
    {
      std::lock_guard<std::mutex> lock(mu);
      closing = true;
    }
    cv_pop.notify_all();
    if (worker.joinable()) worker.join();
  }
};

FolderSequenceWriter::FolderSequenceWriter(std::string dir)
    : FolderSequenceWriter(std::move(dir), Options()) {}
FolderSequenceWriter::FolderSequenceWriter(std::string dir, Options options)
    : impl_(std::make_unique<Impl>()) {
  impl_->dir = std::move(dir);
  impl_->options = options;
}

FolderSequenceWriter::~FolderSequenceWriter() { impl_->StopWorker(); }

Status FolderSequenceWriter::Begin(const SequenceInfo& info) {
  Impl& m = *impl_;
  for (const char* sub :
       {"", "/images", "/groundtruth/depth", "/groundtruth/masks", "/groundtruth/mesh"})
    SDSLAM_RETURN_IF_ERROR(MakeDirectories(m.dir + sub));
  SDSLAM_RETURN_IF_ERROR(WriteFileAtomic(m.dir + "/sequence.yaml", info.sequence_yaml));
  SDSLAM_RETURN_IF_ERROR(WriteCalib(m.dir + "/calib.yaml", info.camera));
  SDSLAM_RETURN_IF_ERROR(WritePly(m.dir + "/groundtruth/mesh/rest.ply", info.rest_mesh));
  m.num_vertices = info.rest_mesh.num_vertices();
  SDSLAM_RETURN_IF_ERROR(m.poses.Open(m.dir + "/groundtruth/poses.txt"));
  SDSLAM_RETURN_IF_ERROR(m.tracks.Open(m.dir + "/groundtruth/tracks.csv"));
  SDSLAM_RETURN_IF_ERROR(m.vertices.Open(m.dir + "/groundtruth/mesh/vertices.bin"));
  SDSLAM_RETURN_IF_ERROR(m.lights.Open(m.dir + "/groundtruth/lights.txt"));
  m.poses.Write("# T_world_cam per frame: timestamp tx ty tz qx qy qz qw (metres)\n");
  m.tracks.Write(kTracksHeader);
  m.lights.Write(
      "# timestamp light_x light_y light_z intensity (light position in the camera frame, "
      "metres)\n");
  m.times.clear();
  m.worker = std::thread([&m] { m.Run(); });
  return Status::Ok();
}

Status FolderSequenceWriter::Add(FrameSample frame) {
  Impl& m = *impl_;
  SDSLAM_CHECK(m.worker.joinable());
  if (frame.vertices.rows() != m.num_vertices)
    return Status::Error("frame " + std::to_string(frame.index) +
                         ": vertex count differs from rest mesh");
  if (frame.index != static_cast<int>(m.times.size()))
    return Status::Error("frames must be added in order: got " + std::to_string(frame.index));
  m.times.push_back(frame.timestamp);
  std::unique_lock<std::mutex> lock(m.mu);
  if (!m.worker_status.ok()) return m.worker_status;
  m.cv_push.wait(lock, [&] { return static_cast<int>(m.queue.size()) < m.options.queue_capacity; });
  m.queue.push_back(std::move(frame));
  lock.unlock();
  m.cv_pop.notify_one();
  return Status::Ok();
}

Status FolderSequenceWriter::End() {
  Impl& m = *impl_;
  m.StopWorker();
  SDSLAM_RETURN_IF_ERROR(m.worker_status);
  SDSLAM_RETURN_IF_ERROR(m.poses.Commit());
  SDSLAM_RETURN_IF_ERROR(m.tracks.Commit());
  SDSLAM_RETURN_IF_ERROR(m.vertices.Commit());
  SDSLAM_RETURN_IF_ERROR(m.lights.Commit());
  // times.txt last: a folder with times.txt is a finished sequence.
  return WriteFileAtomic(m.dir + "/times.txt", FormatTimes(m.times));
}

}  // namespace sdslam
