#include "experiments/run_folder.h"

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

}  // namespace sdslam
