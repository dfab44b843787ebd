#include "experiments/run_folder.h"

#include <filesystem>

#include <yaml-cpp/yaml.h>

#include "io/atomic_file.h"
#include "io/ply_io.h"
#include "io/tum_io.h"

namespace sdslam {

Status WriteRunFolder(const std::string& dir, const RunData& run, const std::string& run_yaml,
                      const std::vector<std::pair<std::string, TriangleMesh>>& meshes,
                      const std::vector<std::pair<std::string, std::string>>& extra_files) {
  SDSLAM_RETURN_IF_ERROR(MakeDirectories(dir + "/map"));
  std::string traj = "# T_world_cam per tracked frame: timestamp tx ty tz qx qy qz qw\n";
  for (const StampedPose& p : run.trajectory) traj += FormatTumLine(p.timestamp, p.world_from_cam);
  std::string frames = kFramesHeader, points = kPointsHeader;
  for (const RunFrameRow& f : run.frames) AppendFrameRow(&frames, f);
  for (const RunPointRow& p : run.points) AppendPointRow(&points, p);
  SDSLAM_RETURN_IF_ERROR(WriteFileAtomic(dir + "/trajectory.txt", traj));
  SDSLAM_RETURN_IF_ERROR(WriteFileAtomic(dir + "/frames.csv", frames));
  SDSLAM_RETURN_IF_ERROR(WriteFileAtomic(dir + "/points.csv", points));
  for (const auto& [name, mesh] : meshes)
    SDSLAM_RETURN_IF_ERROR(WritePly(dir + "/map/" + name + ".ply", mesh));
  for (const auto& [name, text] : extra_files)
    SDSLAM_RETURN_IF_ERROR(WriteFileAtomic(dir + "/" + name, text));
  return WriteFileAtomic(dir + "/run.yaml", run_yaml);
}

Status CheckRunMadeOn(const std::string& run_dir, const SequenceReader& seq) {
  const std::string yaml = run_dir + "/run.yaml";
  if (!std::filesystem::is_regular_file(yaml)) return Status::Ok();
  try {
    const YAML::Node y = YAML::LoadFile(yaml);
    const std::string named = y["sequence"] ? y["sequence"].as<std::string>() : "";
    const std::string made_on = named.empty() ? "" : " (it names '" + named + "')";
    if (const YAML::Node s = y["image_size"]) {
      if (!s.IsSequence() || s.size() != 2)
        return Status::Error(yaml + ": image_size must be [width, height]");
      const int w = s[0].as<int>(), h = s[1].as<int>();
      if (w != seq.camera().width || h != seq.camera().height)
        return Status::Error(yaml + ": the run's images are " + std::to_string(w) + "x" +
                             std::to_string(h) + " but " + seq.dir() + "'s are " +
                             std::to_string(seq.camera().width) + "x" +
                             std::to_string(seq.camera().height) +
                             ": the run was made on another sequence" + made_on);
    }
    if (const YAML::Node f = y["sequence_fingerprint"]) {
      const std::string theirs = f.as<std::string>(), ours = seq.Fingerprint();
      if (theirs != ours)
        return Status::Error(yaml + ": the run was made on another sequence" + made_on +
                             ": its fingerprint is " + theirs + ", " + seq.dir() + "'s " + ours +
                             " (sequence.yaml, calib.yaml or times.txt differ)");
    }
  } catch (const YAML::Exception& e) {
    return Status::Error(yaml + ": " + e.what());
  }
  return Status::Ok();
}

}  // namespace sdslam
