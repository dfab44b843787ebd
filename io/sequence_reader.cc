#include <bit>
#include <cinttypes>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iterator>

#include <opencv2/imgcodecs.hpp>

#include "io/atomic_file.h"
#include "io/calib_io.h"
#include "io/ply_io.h"
#include "io/sequence.h"
#include "io/text_io.h"

namespace sdslam {

namespace fs = std::filesystem;

std::string SequenceFingerprint(const std::string& dir) {
  uint64_t h = 14695981039346656037ull;  // FNV-1a offset basis
  auto mix = [&h](char c) { h = (h ^ static_cast<unsigned char>(c)) * 1099511628211ull; };
  for (const char* name : {"sequence.yaml", "calib.yaml", "times.txt"}) {
    std::ifstream in(dir + "/" + name, std::ios::binary);
    if (!in) continue;
    // The file's name first: an absent sequence.yaml is not the same as an empty one.
    for (const char* c = name; *c; ++c) mix(*c);
    for (std::istreambuf_iterator<char> it(in), end; it != end; ++it) mix(*it);
  }
  char hex[17];
  std::snprintf(hex, sizeof hex, "%016" PRIx64, h);
  return hex;
}

std::string SequenceReader::Fingerprint() const { return SequenceFingerprint(dir_); }

Status SequenceReader::Open(const std::string& dir) {
  dir_ = dir;
  if (!fs::is_directory(dir)) return Status::Error(dir + ": no such sequence folder");
  SDSLAM_RETURN_IF_ERROR(ReadCalib(dir + "/calib.yaml", &camera_));
  const std::string times_path = dir + "/times.txt";
  if (!fs::is_regular_file(times_path))
    return Status::Error(times_path + ": missing (an unfinished or foreign folder?)");
  SDSLAM_RETURN_IF_ERROR(ReadTimes(times_path, &times_));
  if (times_.empty()) return Status::Error(times_path + ": no timestamps");
  for (int i = 0; i < num_frames(); ++i) {
    if (!fs::is_regular_file(ImagePath(i)))
      return Status::Error(ImagePath(i) + ": missing (times.txt lists " +
                           std::to_string(num_frames()) + " frames)");
  }
  return Status::Ok();
}

bool SequenceReader::has_groundtruth() const {
  return fs::is_regular_file(dir_ + "/groundtruth/poses.txt");
}

Status SequenceReader::RequireGroundTruth() const {
  if (has_groundtruth()) return Status::Ok();
  return Status::Error(dir_ + ": the sequence has no ground truth (groundtruth/poses.txt missing)");
}

std::string SequenceReader::ImagePath(int frame) const {
  return dir_ + "/images/" + FrameName(frame) + ".png";
}

namespace {
Status LoadChecked(const std::string& path, int flags, int type, const Camera& cam, cv::Mat* out) {
  if (!fs::is_regular_file(path)) return Status::Error(path + ": missing");
  cv::Mat m = cv::imread(path, flags);
  if (m.empty()) return Status::Error(path + ": unreadable image");
  if (m.cols != cam.width || m.rows != cam.height)
    return Status::Error(path + ": image is " + std::to_string(m.cols) + "x" +
                         std::to_string(m.rows) + ", calib.yaml says " + std::to_string(cam.width) +
                         "x" + std::to_string(cam.height));
  if (m.type() != type) return Status::Error(path + ": unexpected pixel type");
  *out = m;
  return Status::Ok();
}
}  // namespace

Status SequenceReader::LoadImage(int frame, cv::Mat* bgr) const {
  return LoadChecked(ImagePath(frame), cv::IMREAD_COLOR, CV_8UC3, camera_, bgr);
}
Status SequenceReader::LoadDepth(int frame, cv::Mat* depth) const {
  return LoadChecked(dir_ + "/groundtruth/depth/" + FrameName(frame) + ".tiff",
                     cv::IMREAD_UNCHANGED, CV_32FC1, camera_, depth);
}
Status SequenceReader::LoadMask(int frame, cv::Mat* mask) const {
  return LoadChecked(dir_ + "/groundtruth/masks/" + FrameName(frame) + ".png", cv::IMREAD_GRAYSCALE,
                     CV_8UC1, camera_, mask);
}
Status SequenceReader::LoadPoses(std::vector<StampedPose>* poses) const {
  const std::string path = dir_ + "/groundtruth/poses.txt";
  if (!fs::is_regular_file(path))
    return Status::Error(path + ": missing (sequence has no ground truth)");
  SDSLAM_RETURN_IF_ERROR(ReadTumTrajectory(path, poses));
  if (static_cast<int>(poses->size()) != num_frames())
    return Status::Error(path + ": " + std::to_string(poses->size()) + " poses for " +
                         std::to_string(num_frames()) + " frames");
  return Status::Ok();
}
Status SequenceReader::LoadTracks(std::vector<TrackRow>* rows) const {
  const std::string path = dir_ + "/groundtruth/tracks.csv";
  if (!fs::is_regular_file(path))
    return Status::Error(path + ": missing (sequence has no ground truth)");
  SDSLAM_RETURN_IF_ERROR(ReadTracksCsv(path, rows));
  for (size_t i = 0; i < rows->size(); ++i)
    if ((*rows)[i].frame >= num_frames())
      return Status::Error(path + ": row " + std::to_string(i + 1) + " is for frame " +
                           std::to_string((*rows)[i].frame) + ", but the sequence has " +
                           std::to_string(num_frames()) + " frames");
  return Status::Ok();
}
Status SequenceReader::LoadRestMesh(TriangleMesh* mesh) const {
  return ReadPly(dir_ + "/groundtruth/mesh/rest.ply", mesh);
}
namespace {

// vertices.bin holds `frames` frames of `nv` vertices (the file's size), or an error naming it.
Status CheckVerticesSize(const std::string& path, uintmax_t size, int nv, int frames) {
  if (nv <= 0 || size != static_cast<uintmax_t>(nv) * 3 * sizeof(float) * frames)
    return Status::Error(path + ": " + std::to_string(size) + " bytes, expected " +
                         std::to_string(frames) + " frames x " + std::to_string(nv) +
                         " vertices x 3 float32");
  return Status::Ok();
}

// One frame's vertices from its float32 triples.
Status DecodeVertexFrame(const std::string& path, int frame, const float* p, int nv, MatrixX3d* V) {
  static_assert(std::endian::native == std::endian::little, "vertices.bin is little-endian");
  V->resize(nv, 3);
  for (int i = 0; i < nv; ++i)
    for (int k = 0; k < 3; ++k) (*V)(i, k) = *p++;
  if (!V->allFinite())
    return Status::Error(path + ": frame " + std::to_string(frame) +
                         " holds a vertex coordinate that is not a finite number");
  return Status::Ok();
}

}  // namespace

Status SequenceReader::LoadVertices(int nv, std::vector<MatrixX3d>* per_frame) const {
  const std::string path = dir_ + "/groundtruth/mesh/vertices.bin";
  std::string data;
  SDSLAM_RETURN_IF_ERROR(ReadFileToString(path, &data));
  SDSLAM_RETURN_IF_ERROR(CheckVerticesSize(path, data.size(), nv, num_frames()));
  per_frame->assign(num_frames(), MatrixX3d());
  const float* p = reinterpret_cast<const float*>(data.data());
  for (int f = 0; f < num_frames(); ++f)
    SDSLAM_RETURN_IF_ERROR(
        DecodeVertexFrame(path, f, p + static_cast<size_t>(f) * nv * 3, nv, &(*per_frame)[f]));
  return Status::Ok();
}

Status VertexFrameReader::Open(const SequenceReader& seq, int nv) {
  path_ = seq.dir() + "/groundtruth/mesh/vertices.bin";
  nv_ = nv;
  frames_ = seq.num_frames();
  in_.close();
  in_.clear();
  in_.open(path_, std::ios::binary);
  std::error_code ec;
  const uintmax_t size = fs::file_size(path_, ec);
  if (!in_ || ec) return Status::Error(path_ + ": cannot open");
  return CheckVerticesSize(path_, size, nv, frames_);
}

Status VertexFrameReader::Read(int frame, MatrixX3d* V) {
  if (frame < 0 || frame >= frames_)
    return Status::Error(path_ + ": no frame " + std::to_string(frame));
  buffer_.resize(static_cast<size_t>(nv_) * 3);
  in_.seekg(static_cast<std::streamoff>(frame) * nv_ * 3 * sizeof(float));
  in_.read(reinterpret_cast<char*>(buffer_.data()),
           static_cast<std::streamsize>(buffer_.size() * sizeof(float)));
  if (!in_) return Status::Error(path_ + ": cannot read frame " + std::to_string(frame));
  return DecodeVertexFrame(path_, frame, buffer_.data(), nv_, V);
}

}  // namespace sdslam
