#include "tests/fuzz/fuzz_targets.h"

#include <unistd.h>

#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <memory>
#include <optional>
#include <random>
#include <sstream>

#include <yaml-cpp/yaml.h>

#include "core/camera.h"
#include "eval/evaluate.h"
#include "experiments/option_fields.h"
#include "experiments/option_table.h"
#include "experiments/run_folder.h"
#include "experiments/sweep.h"
#include "io/atomic_file.h"
#include "io/calib_io.h"
#include "io/ply_io.h"
#include "io/run_io.h"
#include "io/sequence.h"
#include "io/text_io.h"
#include "io/tum_io.h"
#include "sim/synthesize.h"
#include "slam/features/vocabulary.h"
#include "slam/system/options.h"

namespace sdslam::fuzz {

namespace fs = std::filesystem;

namespace {

std::string Slurp(const std::string& path) {
  std::string s;
  if (!ReadFileToString(path, &s).ok()) std::abort();  // the fixture itself is broken
  return s;
}

void Put(const std::string& path, const std::string& data) {
  AtomicFile f;
  if (!f.Open(path).ok()) std::abort();
  f.Write(data);
  if (!f.Commit().ok()) std::abort();
}

// The fixture folder: generated once per process, removed at exit.
struct Fixture {
  std::string root, seq, run;
  std::vector<Target> targets;
  int num_vertices = 0;
  std::string rest_ply, binary_ply, vocabulary, frames_csv, points_csv, tracks_csv, poses;
  std::vector<std::string> originals;  // per target: the path of its file (restored after)

  Fixture() {
    std::string tmpl = (fs::temp_directory_path() / "sdslam_fuzz_XXXXXX").string();
    if (!mkdtemp(tmpl.data())) std::abort();
    root = tmpl;
    seq = root + "/seq";
    run = root + "/run";
    SceneOptions o;
    o.scene = "exploration";  // its sequence.yaml has camera_path.lost_frames
    o.frames = 3;
    o.width = 48;
    o.height = 36;
    o.grid = 9;
    o.num_tracks = 12;
    o.msaa = 1;
    FolderSequenceWriter w(seq);
    if (!SynthesizeSequence(o, &w, nullptr, nullptr).ok()) std::abort();
    SequenceReader r;
    TriangleMesh mesh;
    if (!r.Open(seq).ok() || !r.LoadRestMesh(&mesh).ok()) std::abort();
    num_vertices = static_cast<int>(mesh.V.rows());

    // A run folder's files, written by the writers the run command uses.
    std::vector<StampedPose> poses_v;
    std::vector<TrackRow> tracks;
    if (!r.LoadPoses(&poses_v).ok() || !r.LoadTracks(&tracks).ok()) std::abort();
    std::string frames = kFramesHeader, points = kPointsHeader, traj;
    for (int t = 0; t < r.num_frames(); ++t) {
      RunFrameRow f;
      f.frame = t;
      f.timestamp = r.times()[t];
      f.state = t ? TrackingState::kOk : TrackingState::kNotInitialized;
      f.n_tracked = f.n_inliers = f.n_map_points = 10 + t;
      f.ms_total = 1.5;
      AppendFrameRow(&frames, f);
      traj += FormatTumLine(poses_v[t].timestamp, poses_v[t].world_from_cam);
    }
    for (const TrackRow& t : tracks)
      if (t.visible)
        AppendPointRow(&points, {t.frame, t.track_id, t.uv,
                                 poses_v[t.frame].world_from_cam.Inverse() * t.p_in_world});
    fs::create_directories(run);
    Put(run + "/frames.csv", frames);
    Put(run + "/points.csv", points);
    // run.yaml's keys that CheckRunMadeOn reads, among others as `sdslam run` writes them.
    Put(run + "/run.yaml",
        "# sdslam run (shared/spec/FORMATS.md v1)\nformat_version: 1\n"
        "command: \"sdslam run --sequence seq --out run\"\ninput: \"sequence "
        "seq\"\nsequence: seq\nsequence_fingerprint: " +
            r.Fingerprint() + "\nimage_size: [48, 36]\nmode: sequential\n");
    Put(run + "/trajectory.txt", traj);

    // A binary little-endian PLY of the same mesh (the writer writes ASCII).
    {
      std::string b =
          "ply\nformat binary_little_endian 1.0\nelement vertex " + std::to_string(mesh.V.rows()) +
          "\nproperty float x\nproperty float y\nproperty float z\nelement face " +
          std::to_string(mesh.F.rows()) + "\nproperty list uchar int vertex_indices\nend_header\n";
      for (Eigen::Index i = 0; i < mesh.V.rows(); ++i)
        for (int k = 0; k < 3; ++k) {
          const float v = static_cast<float>(mesh.V(i, k));
          b.append(reinterpret_cast<const char*>(&v), 4);
        }
      for (Eigen::Index f = 0; f < mesh.F.rows(); ++f) {
        b.push_back(3);
        for (int k = 0; k < 3; ++k) {
          const int32_t v = mesh.F(f, k);
          b.append(reinterpret_cast<const char*>(&v), 4);
        }
      }
      Put(root + "/binary.ply", b);
    }
    // A small vocabulary (the shipped one is 500 KB: too slow to mutate thousands of times).
    {
      std::mt19937 rng(7);
      std::vector<cv::Mat> images;
      for (int i = 0; i < 4; ++i) {
        cv::Mat d(40, 32, CV_8UC1);
        for (int y = 0; y < d.rows; ++y)
          for (int x = 0; x < 32; ++x) d.at<uint8_t>(y, x) = static_cast<uint8_t>(rng());
        images.push_back(d);
      }
      VocabularyOptions vo;
      vo.branching = 3;
      vo.depth = 2;
      if (!Vocabulary::Train(images, vo).Save(root + "/vocabulary.bin").ok()) std::abort();
    }
    Put(root + "/config.yaml",
        "system:\n  step2:\n    tracker:\n      ssim:\n        threshold: 0.7\n"
        "  loss:\n    min_inliers: 12\n    reinit_after: 10\n  max_points: 400\n"
        "  sft:\n    stretch_weight: 1000\n");
    Put(root + "/sweep.yaml",
        Slurp(std::string(SDSLAM_SOURCE_DIR) + "/experiments/configs/relocalisation.yaml"));

    auto add = [&](const std::string& name, const std::string& file) {
      Target t;
      t.name = name;
      t.seeds = {Slurp(file)};
      t.index = static_cast<int>(targets.size());
      targets.push_back(t);
      originals.push_back(file);
    };
    add("calib", seq + "/calib.yaml");
    add("times", seq + "/times.txt");
    add("sequence_yaml", seq + "/sequence.yaml");
    add("poses", seq + "/groundtruth/poses.txt");
    add("tracks", seq + "/groundtruth/tracks.csv");
    add("ply", seq + "/groundtruth/mesh/rest.ply");
    add("ply_binary", root + "/binary.ply");
    add("vertices", seq + "/groundtruth/mesh/vertices.bin");
    add("image", seq + "/images/000000.png");
    add("depth", seq + "/groundtruth/depth/000000.tiff");
    add("frames_csv", run + "/frames.csv");
    add("run_yaml", run + "/run.yaml");
    add("points_csv", run + "/points.csv");
    add("trajectory", run + "/trajectory.txt");
    add("vocabulary", root + "/vocabulary.bin");
    add("config", root + "/config.yaml");
    add("sweep_config", root + "/sweep.yaml");
  }
  ~Fixture() {
    std::error_code ec;
    fs::remove_all(root, ec);
  }
};

Fixture& GetFixture() {
  static Fixture* f = new Fixture();  // lives to the end; removed by the atexit below
  static const bool registered = [] {
    std::atexit([] { delete f; });
    return true;
  }();
  (void)registered;
  return *f;
}

bool Finite3(const Eigen::Vector3d& v) { return v.allFinite(); }

std::string CheckTimes(const std::vector<double>& t) {
  for (size_t i = 0; i < t.size(); ++i) {
    if (!std::isfinite(t[i]) || std::abs(t[i]) > kMaxTimestamp) return "timestamp not finite";
    if (i && !(t[i] > t[i - 1])) return "timestamps not increasing";
  }
  return "";
}

std::string CheckPoses(const std::vector<StampedPose>& poses) {
  std::vector<double> t;
  for (const StampedPose& p : poses) {
    if (!std::isfinite(p.timestamp) || !Finite3(p.world_from_cam.translation))
      return "pose not finite";
    const double n = p.world_from_cam.rotation.norm();
    if (!(std::abs(n - 1) < 1e-9)) return "quaternion not unit (" + std::to_string(n) + ")";
  }
  return "";
}

// Runs `target` on `data`; `path` is where the reader looks.
Outcome Run(Fixture& fx, const Target& target, const std::string& data, const std::string& path) {
  Put(path, data);
  Outcome out;
  Status st = Status::Ok();
  const std::string& n = target.name;
  SequenceReader seq;
  auto open_seq = [&]() -> Status { return seq.Open(fx.seq); };
  if (n == "calib") {
    Camera c;
    st = ReadCalib(path, &c);
    std::string why;
    if (st.ok() && !c.Check(&why)) out.garbage = "accepted a camera that fails Check: " + why;
  } else if (n == "times") {
    std::vector<double> t;
    st = ReadTimes(path, &t);
    if (st.ok()) out.garbage = CheckTimes(t);
    if (st.ok() && out.garbage.empty()) {  // the whole folder opens, or names the problem
      st = open_seq();
      if (st.ok() && seq.num_frames() < 1) out.garbage = "a sequence of no frames";
    }
  } else if (n == "sequence_yaml") {
    std::optional<std::pair<int, int>> lost;
    st = ReadLostFrames(fx.seq, &lost);
    if (st.ok() && lost && (lost->first < 0 || lost->second < lost->first))
      out.garbage = "lost_frames not a range";
  } else if (n == "poses" || n == "trajectory") {
    std::vector<StampedPose> poses;
    st = ReadTumTrajectory(path, &poses);
    if (st.ok()) out.garbage = CheckPoses(poses);
    if (st.ok() && out.garbage.empty() && n == "poses") {
      st = open_seq();
      if (st.ok()) st = seq.LoadPoses(&poses);
    }
  } else if (n == "tracks") {
    std::vector<TrackRow> rows;
    st = open_seq();
    if (st.ok()) st = seq.LoadTracks(&rows);
    for (const TrackRow& r : rows)
      if (st.ok() && (r.frame < 0 || r.frame >= seq.num_frames() || r.track_id < 0 ||
                      !r.uv.allFinite() || !Finite3(r.p_in_world)))
        out.garbage = "track row out of range or not finite";
  } else if (n == "ply" || n == "ply_binary") {
    TriangleMesh m;
    st = ReadPly(path, &m);
    if (st.ok()) {
      if (!m.V.allFinite()) out.garbage = "vertex not finite";
      if (m.F.size() && (m.F.minCoeff() < 0 || m.F.maxCoeff() >= m.V.rows()))
        out.garbage = "face index out of range";
    }
  } else if (n == "vertices") {
    std::vector<MatrixX3d> v;
    st = open_seq();
    if (st.ok()) st = seq.LoadVertices(fx.num_vertices, &v);
    if (st.ok()) {
      if (static_cast<int>(v.size()) != seq.num_frames()) out.garbage = "wrong frame count";
      for (const auto& f : v)
        if (!f.allFinite()) out.garbage = "vertex not finite";
    }
  } else if (n == "image" || n == "depth") {
    cv::Mat img;
    st = open_seq();
    if (st.ok()) st = n == "image" ? seq.LoadImage(0, &img) : seq.LoadDepth(0, &img);
    if (st.ok() && (img.cols != seq.camera().width || img.rows != seq.camera().height ||
                    img.type() != (n == "image" ? CV_8UC3 : CV_32FC1)))
      out.garbage = "image of the wrong size or type";
  } else if (n == "frames_csv" || n == "points_csv") {
    RunData run;
    st = ReadRun(fx.run, &run);
    int last = -1;
    for (const RunFrameRow& f : run.frames) {
      if (!st.ok()) break;
      if (f.frame <= last) out.garbage = "frames not increasing";
      if (!std::isfinite(f.timestamp) || !std::isfinite(f.ms_total) || f.n_tracked < 0 ||
          f.n_inliers < 0 || f.n_map_points < 0)
        out.garbage = "frame row out of range";
      last = f.frame;
    }
    for (const RunPointRow& p : run.points)
      if (st.ok() && (p.frame < 0 || p.point_id < 0 || !p.uv.allFinite()))
        out.garbage = "point row out of range";
    if (st.ok() && out.garbage.empty()) {  // and the evaluator takes it or names the problem
      if (open_seq().ok()) {
        EvaluationResult e;
        EvaluateOptions eo;
        eo.min_points = 3;
        st = EvaluateRun(seq, run, eo, &e, nullptr);
        if (st.ok() && e.frames_evaluated > 0 && !std::isfinite(e.rmse_mm))
          out.garbage = "rmse_mm not finite";
      }
    }
  } else if (n == "run_yaml") {
    st = open_seq();
    if (st.ok()) st = CheckRunMadeOn(fx.run, seq);
    if (st.ok()) {  // accepted: then what it says matches the sequence, or it says nothing
      try {
        const YAML::Node y = YAML::Load(data);
        if (const YAML::Node s = y["image_size"])
          if (s.IsSequence() && s.size() == 2 &&
              (s[0].as<int>() != seq.camera().width || s[1].as<int>() != seq.camera().height))
            out.garbage = "accepted a run of another image size";
        if (const YAML::Node f = y["sequence_fingerprint"])
          if (f.as<std::string>() != seq.Fingerprint())
            out.garbage = "accepted a run of another sequence";
      } catch (const YAML::Exception&) {
        out.garbage = "accepted a run.yaml that does not parse";
      }
    }
  } else if (n == "vocabulary") {
    Vocabulary v;
    st = Vocabulary::Load(path, &v);
    if (st.ok()) {
      if (v.num_words() < 1) out.garbage = "a vocabulary without words";
      cv::Mat d(8, 32, CV_8UC1, cv::Scalar(0x5a));
      const BowVector b = v.Transform(d);
      double sum = 0;
      for (const auto& [w, x] : b) {
        if (w < 0 || w >= v.num_words() || !(x > 0)) out.garbage = "bad BoW entry";
        sum += x;
      }
      if (!b.empty() && std::abs(sum - 1) > 1e-9) out.garbage = "BoW vector not normalised";
    }
  } else if (n == "config") {
    SystemOptions o;
    OptionTable t;
    AddFields(&t, "system", &o);
    YAML::Node doc;
    bool parsed = true;
    try {
      doc = YAML::Load(data);
    } catch (const YAML::Exception& e) {
      st = Status::Error(path + ": " + e.msg);
      parsed = false;
    }
    if (parsed) st = t.Read(doc, path);
    if (st.ok()) {
      std::string why;
      (void)o.Check(&why);  // may fail (the command then says why); must not crash
    }
  } else if (n == "sweep_config") {
    SweepConfig c;
    st = ReadSweepConfig(path, &c);
    if (st.ok()) {
      const auto cells = ExpandGrid(c);
      if (cells.empty()) out.garbage = "a sweep of no cells";
    }
  }
  out.accepted = st.ok();
  if (!st.ok()) {
    out.error = st.message();
    if (out.error.empty()) out.garbage = "an error without a message";
  }
  return out;
}

}  // namespace

const std::vector<Target>& Targets() { return GetFixture().targets; }

const Target* FindTarget(const std::string& name) {
  for (const Target& t : Targets())
    if (t.name == name) return &t;
  return nullptr;
}

Outcome RunTarget(const Target& target, const std::string& data) {
  Fixture& fx = GetFixture();
  const std::string& path = fx.originals[target.index];
  // Restored however Run() ends (an escaping exception fails the case, not every later one).
  struct Restore {
    const std::string& path;
    const std::string& seed;
    ~Restore() { Put(path, seed); }
  } restore{path, target.seeds[0]};
  return Run(fx, target, data, path);
}

}  // namespace sdslam::fuzz
