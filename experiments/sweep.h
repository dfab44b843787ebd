// `sdslam sweep` (docs/experiments.md): a grid of cells (scenes x levels x seeds x variants x
// modes), each one generate (shared between the cells that need the same sequence), run,
// evaluate and one row of results. The grid comes from a YAML config; a cell is named and
// numbered by its place in the grid, so that `--cell K` (one Slurm array task) and the local
// backend run the same thing, and a cell whose row exists is never run again.
#pragma once

#include <map>
#include <string>
#include <vector>

#include "core/status.h"

namespace sdslam {

// Option overrides, by the paths --config and --set use: `system.*` and `input.*` go to
// `sdslam run`, the others to `sdslam simulate`.
using Overrides = std::vector<std::pair<std::string, std::string>>;

struct SweepVariant {
  std::string name = "default";
  Overrides set;
  std::vector<std::string> scenes;  // the scenes it applies to (empty: all)
};

struct SlurmResources {
  std::string partition, time = "01:00:00", mem = "2G";
  int cpus = 2;
  int max_parallel = 0;  // array tasks at once (%N); 0: the scheduler's choice
};

struct SweepConfig {
  std::string file;  // where it was read from
  std::string name;
  int frames = 300, width = 640, height = 480;
  std::vector<std::string> scenes;
  std::vector<int> levels = {-1};  // -1: the scene's default level
  std::vector<std::string> modes = {"sd"};
  std::vector<unsigned long long> seeds = {1};
  std::vector<SweepVariant> variants = {SweepVariant()};
  Overrides simulate, run;  // for every cell (a variant's own come after)
  SlurmResources slurm;
  std::string text;  // the file's text, kept in the sweep folder
};

// Reads and checks a config; errors name the file and the key.
Status ReadSweepConfig(const std::string& path, SweepConfig* config);

struct SweepCell {
  int index = 0;
  std::string name;  // scene_lL_sS_variant_mode, unique in the grid
  std::string scene, mode;
  int level = -1;
  unsigned long long seed = 1;
  const SweepVariant* variant = nullptr;
  std::string sequence;               // name of its sequence (shared by cells with the same one)
  Overrides simulate_args, run_args;  // the overrides of each command, in order
};

// The grid in order: scene, level, seed, variant, mode (cells sharing a sequence adjacent).
std::vector<SweepCell> ExpandGrid(const SweepConfig& config);

// The cell's folder, its row and the sequences' folder inside a sweep folder.
std::string CellDir(const std::string& out, const SweepCell& cell);
std::string RowPath(const std::string& out, const SweepCell& cell);
std::string SequenceDir(const std::string& out, const SweepCell& cell);

// Runs one cell (generate if needed, run, evaluate) as child processes of `sdslam` (the
// binary at `exe`) and writes its row (row.json in its folder), failed or not. A failed
// cell's row carries the error. Returns the row's status: ok unless the cell failed.
// `cores_shared`: other cells run beside it on this machine's cores, so its run does not
// solve two attempts at once (system.sft.speculative_attempts false, unless the cell's own
// options set it): with every core busy the second attempt is extra work, not saved time (two
// level-4 runs side by side took 1.13-1.24x the time with it). The results are the same.
Status RunCell(const std::string& exe, const SweepConfig& config, const SweepCell& cell,
               const std::string& out, bool quiet, bool cores_shared = false);

// Records a cell that could not write its own row (its process crashed or was killed).
Status WriteFailedRow(const SweepConfig& config, const SweepCell& cell, const std::string& out,
                      const std::string& error);

// Starts `args` (args[0] a path) with stdout and stderr appended to `log`; the child's pid, or
// -1 when it cannot start.
int StartLogged(const std::vector<std::string>& args, const std::string& log);

// Shared by sweep.cc and sweep_summary.cc: the q-quantile of v by linear interpolation (NaN
// when empty), and a level as the summary writes it ("default" for -1).
double Percentile(std::vector<double> v, double q);
std::string LevelText(int level);

// Merges the rows present into results.csv (one line per cell, grid order, failed ones with
// their error) and summary.md; returns the number of rows. `done`/`failed`: counts.
Status CollectSweep(const SweepConfig& config, const std::vector<SweepCell>& cells,
                    const std::string& out, int* done, int* failed);

}  // namespace sdslam
