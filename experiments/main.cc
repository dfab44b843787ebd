// sdslam: the command-line tool of the testbed.
#include <cstdio>
#include <cstring>
#include <string>

#include "experiments/commands.h"

namespace {

struct Command {
  const char* name;
  const char* summary;
  int (*run)(int, char**);
};

const Command kCommands[] = {
    {"simulate", "render a synthetic deforming sequence with exact ground truth",
     sdslam::SimulateCommand},
    {"run", "the SD-DefSLAM system on a sequence, an image folder or a video; writes a run folder",
     sdslam::RunCommand},
    {"evaluate", "score a run against a sequence's ground truth (3D error, scale drift, ATE)",
     sdslam::EvaluateCommand},
    {"report",
     "an interactive HTML page of a run against its ground truth (3D, frames, plots), or of a "
     "sweep",
     sdslam::ReportCommand},
    {"sweep",
     "a grid of generate / run / evaluate cells (scenes, levels, seeds, modes, variants) on "
     "the local cores or Slurm",
     sdslam::SweepCommand},
    {"segment", "the surgical-tool segmenter on frames; masks, and IoU against ground truth",
     sdslam::SegmentCommand},
    {"vocabulary", "train the bag-of-words vocabulary of relocalisation on sequences' frames",
     sdslam::VocabularyCommand},
    {"track", "point-tracking bench: photometric trackers against ground-truth tracks",
     sdslam::TrackCommand},
    {"sft", "shape-from-template bench: deformable tracking of pose and mesh, scored by evaluate",
     sdslam::SftCommand},
    {"nrsfm", "mapping bench: warps, isometric NRSfM and shape-from-normals against ground truth",
     sdslam::NrsfmCommand},
};

void PrintHelp() {
  std::printf(
      "usage: sdslam COMMAND [options]   (sdslam COMMAND --help lists its options)\n\ncommands:\n");
  for (const auto& c : kCommands) std::printf("  %-12s %s\n", c.name, c.summary);
}

}  // namespace

int main(int argc, char** argv) {
  if (argc < 2 || !std::strcmp(argv[1], "--help") || !std::strcmp(argv[1], "-h") ||
      !std::strcmp(argv[1], "help")) {
    PrintHelp();
    return argc < 2 ? 2 : 0;
  }
  for (const auto& c : kCommands)
    if (argv[1] == std::string(c.name)) return c.run(argc - 1, argv + 1);
  std::fprintf(stderr, "sdslam: unknown command '%s'\n\n", argv[1]);
  PrintHelp();
  return 2;
}
