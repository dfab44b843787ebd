// A run folder (docs/formats.md) written from memory.
#pragma once

#include <string>
#include <utility>
#include <vector>

#include "core/mesh.h"
#include "core/status.h"
#include "io/run_io.h"
#include "io/sequence.h"

namespace sdslam {

// Writes a run folder: run.yaml (with `run_yaml_extra` appended), trajectory.txt, frames.csv,
// points.csv, map/*.ply and any extra text files (name, content).
Status WriteRunFolder(const std::string& dir, const RunData& run, const std::string& run_yaml,
                      const std::vector<std::pair<std::string, TriangleMesh>>& meshes,
                      const std::vector<std::pair<std::string, std::string>>& extra_files = {});

// Ok when the run folder `run_dir` may have been made on `seq`: its run.yaml (when there is
// one: a folder another tool wrote may have none) records the input's image size and, for a
// sequence, its fingerprint (SequenceReader::Fingerprint); an error naming run.yaml and both
// folders when either differs. What `sdslam evaluate` and `sdslam report` check first.
Status CheckRunMadeOn(const std::string& run_dir, const SequenceReader& seq);

}  // namespace sdslam
