// sdslam sweep: the grid and its names, config errors, and a small sweep run as a user would:
// a failing cell recorded while the others finish, a sweep killed halfway and restarted that
// runs no cell twice, the folder refused when it holds something else.
#include <gtest/gtest.h>

#include <chrono>
#include <filesystem>
#include <fstream>
#include <set>
#include <sstream>
#include <thread>

#include "experiments/sweep.h"
#include "tests/experiments/run_sdslam.h"
#include "tests/test_util.h"

namespace sdslam {
namespace {

namespace fs = std::filesystem;
using testing::ReadAll;
using testing::ReadJson;
using testing::RunSdslam;

std::string TempDir(const std::string& name) {
  const std::string d = (fs::temp_directory_path() / ("sdslam_sweep_" + name)).string();
  fs::remove_all(d);
  fs::create_directories(d);
  return d;
}

std::string Write(const std::string& dir, const std::string& name, const std::string& text) {
  const std::string p = dir + "/" + name;
  std::ofstream(p) << text;
  return p;
}

int Count(const std::string& text, const std::string& what) {
  int n = 0;
  for (size_t i = text.find(what); i != std::string::npos; i = text.find(what, i + 1)) ++n;
  return n;
}

std::vector<std::string> Lines(const std::string& path) {
  std::ifstream in(path);
  std::vector<std::string> out;
  std::string l;
  while (std::getline(in, l))
    if (!l.empty()) out.push_back(l);
  return out;
}

const char* kTiny =
    "name: tiny\nframes: 12\nwidth: 320\nheight: 240\nscenes: [mandala]\nlevels: [0]\n"
    "modes: [sd, defslam]\nseeds: [1]\nrun: {system.sequential: true}\n"
    "variants:\n  - name: default\n  - name: bad\n    set: {system.max_points: -3}\n";

TEST(Sweep, GridOrderNamesAndSharedSequences) {
  const std::string d = TempDir("grid");
  SweepConfig c;
  ASSERT_TRUE(ReadSweepConfig(Write(d, "g.yaml",
                                    "scenes: [mandala, organ]\nlevels: [0, 4]\nseeds: [1, 2]\n"
                                    "modes: [sd, defslam]\nframes: 30\nvariants:\n"
                                    "  - name: default\n  - name: noisy\n"
                                    "    set: {noise_sigma: 4, system.max_points: 200}\n"),
                              &c)
                  .ok());
  const std::vector<SweepCell> cells = ExpandGrid(c);
  ASSERT_EQ(cells.size(), 2u * 2 * 2 * 2 * 2);
  std::set<std::string> names, sequences;
  for (const SweepCell& cell : cells) {
    EXPECT_TRUE(names.insert(cell.name).second) << cell.name;
    sequences.insert(cell.sequence);
  }
  EXPECT_EQ(sequences.size(), 16u) << "the two modes share each sequence; variants with a "
                                      "simulate override have their own";
  EXPECT_EQ(cells[0].name, "mandala_l0_s1_default_sd");
  EXPECT_EQ(cells[1].name, "mandala_l0_s1_default_defslam");
  EXPECT_EQ(cells[0].sequence, cells[1].sequence);
  EXPECT_NE(cells[0].sequence, cells[2].sequence);
  // The variant's options go to the command they belong to.
  const SweepCell& noisy = cells[2];
  EXPECT_EQ(noisy.variant->name, "noisy");
  ASSERT_EQ(noisy.simulate_args.size(), 1u);
  EXPECT_EQ(noisy.simulate_args[0].first, "noise_sigma");
  ASSERT_EQ(noisy.run_args.size(), 1u);
  EXPECT_EQ(noisy.run_args[0].first, "system.max_points");
  for (size_t i = 0; i < cells.size(); ++i) EXPECT_EQ(cells[i].index, static_cast<int>(i));
  // A variant limited to some scenes.
  ASSERT_TRUE(ReadSweepConfig(Write(d, "h.yaml",
                                    "scenes: [organ, heart]\nvariants:\n  - name: default\n"
                                    "  - name: masked\n    scenes: [heart]\n"
                                    "    set: {input.gt_masks: true}\n"),
                              &c)
                  .ok());
  const std::vector<SweepCell> h = ExpandGrid(c);
  ASSERT_EQ(h.size(), 3u);
  EXPECT_EQ(h[2].name, "heart_ldefault_s1_masked_sd");
  EXPECT_EQ(h[2].sequence, h[1].sequence) << "a run option: the same sequence";
}

// Every shipped config reads and checks (its option paths exist, its values are valid).
TEST(Sweep, EveryShippedConfigReads) {
  int n = 0;
  for (const auto& e :
       fs::directory_iterator(std::string(SDSLAM_SOURCE_DIR) + "/experiments/configs")) {
    if (e.path().extension() != ".yaml") continue;
    SweepConfig c;
    const Status s = ReadSweepConfig(e.path().string(), &c);
    EXPECT_TRUE(s.ok()) << e.path() << ": " << s.message();
    ++n;
  }
  EXPECT_GE(n, 10);
}

TEST(Sweep, ConfigErrorsNameTheFileAndTheKey) {
  const std::string d = TempDir("errors");
  SweepConfig c;
  // A system option that does not exist, or a value of the wrong type: refused when read.
  Status bad = ReadSweepConfig(
      Write(d, "o.yaml", "scenes: [mandala]\nvariants:\n  - name: v\n    set: {system.nope: 1}\n"),
      &c);
  EXPECT_NE(bad.message().find("o.yaml: variants[0].set.system.nope: unknown option"),
            std::string::npos)
      << bad.message();
  bad = ReadSweepConfig(Write(d, "p.yaml", "scenes: [mandala]\nrun: {system.max_points: many}\n"),
                        &c);
  EXPECT_NE(bad.message().find("p.yaml: run.system.max_points"), std::string::npos)
      << bad.message();
  // A key given twice (top level, or in a variant's set): refused with its line, not one of
  // the two values silently.
  bad = ReadSweepConfig(Write(d, "t.yaml", "scenes: [mandala]\nlevels: [0]\nlevels: [2]\n"), &c);
  EXPECT_NE(bad.message().find("t.yaml:3: 'levels' given twice in one map"), std::string::npos)
      << bad.message();
  bad = ReadSweepConfig(Write(d, "u.yaml",
                              "scenes: [mandala]\nvariants:\n  - name: v\n    set: "
                              "{system.max_points: 1, system.max_points: 2}\n"),
                        &c);
  EXPECT_NE(bad.message().find("u.yaml:4: 'system.max_points' given twice in one map"),
            std::string::npos)
      << bad.message();
  Status s = ReadSweepConfig(Write(d, "a.yaml", "scenes: [mandala]\nlevles: [1]\n"), &c);
  EXPECT_NE(s.message().find("a.yaml: levles: unknown key"), std::string::npos) << s.message();
  s = ReadSweepConfig(Write(d, "b.yaml", "scenes: [mandala]\nmodes: [sd, orb]\n"), &c);
  EXPECT_NE(s.message().find("b.yaml: modes: 'orb' is not sd or defslam"), std::string::npos)
      << s.message();
  s = ReadSweepConfig(Write(d, "c.yaml", "levels: [1]\n"), &c);
  EXPECT_NE(s.message().find("c.yaml: scenes: missing"), std::string::npos) << s.message();
  s = ReadSweepConfig(Write(d, "e.yaml", "scenes: [mandala]\nrun: {max_points: 3}\n"), &c);
  EXPECT_NE(s.message().find("e.yaml: run.max_points"), std::string::npos) << s.message();
  // Keys and names of the wrong kind (libFuzzer: an uncaught yaml-cpp exception, a crash).
  s = ReadSweepConfig(Write(d, "f.yaml", "scenes: [mandala]\n?  system.sequential: true\n"), &c);
  EXPECT_NE(s.message().find("f.yaml:2: a key must be a name"), std::string::npos) << s.message();
  s = ReadSweepConfig(Write(d, "g.yaml", "scenes: [mandala]\nvariants:\n  - name: {a: 1}\n"), &c);
  EXPECT_NE(s.message().find("g.yaml:"), std::string::npos) << s.message();
  s = ReadSweepConfig(Write(d, "h.yaml", "scenes: [mandala]\nrun: {[a, b]: 1}\n"), &c);
  EXPECT_NE(s.message().find("h.yaml:"), std::string::npos) << s.message();
  s = ReadSweepConfig(d + "/missing.yaml", &c);
  EXPECT_NE(s.message().find("missing.yaml: cannot read"), std::string::npos) << s.message();
  const auto r = RunSdslam("sweep --config " + d + "/a.yaml --out " + d + "/out");
  EXPECT_EQ(r.code, 1);
  EXPECT_NE(r.output.find("levles"), std::string::npos) << r.output;
}

TEST(Sweep, AFailingCellIsRecordedAndTheOthersFinish) {
  const std::string d = TempDir("run");
  const std::string cfg = Write(d, "tiny.yaml", kTiny);
  const auto r = RunSdslam("sweep --config " + cfg + " --out " + d + "/out --jobs 2 --no-plots");
  EXPECT_EQ(r.code, 1) << r.output;  // two cells failed
  const std::vector<std::string> rows = Lines(d + "/out/results.csv");
  ASSERT_EQ(rows.size(), 5u) << r.output;  // header + 4 cells
  EXPECT_EQ(Count(ReadAll(d + "/out/results.csv"), ",ok,"), 2);
  EXPECT_EQ(Count(ReadAll(d + "/out/results.csv"), ",failed,"), 2);
  EXPECT_NE(rows[3].find("max_points"), std::string::npos) << rows[3];
  EXPECT_NE(r.output.find("failed `mandala_l0_s1_bad_sd`"), std::string::npos) << r.output;
  const std::string summary = ReadAll(d + "/out/summary.md");
  EXPECT_NE(summary.find("## Failed and unevaluated cells"), std::string::npos);
  EXPECT_NE(summary.find("| mandala | 0 | default | sd | 1/1 |"), std::string::npos) << summary;
  // Every metric of the ok cells, read back: a real number, not an empty column.
  const nlohmann::json row0 = ReadJson(d + "/out/cells/mandala_l0_s1_default_sd/row.json");
  EXPECT_EQ(row0["status"], "ok");
  EXPECT_GT(row0["rmse_mm"].get<double>(), 0);
  EXPECT_LT(row0["rmse_mm"].get<double>(), 30);
  EXPECT_GT(row0["ms_per_frame_median"].get<double>(), 0);
  EXPECT_GT(row0["matched_fraction_mean"].get<double>(), 0.3);
  EXPECT_FALSE(fs::exists(d + "/out/sequences")) << "sequences removed once used";
  // Two cells at once share the cores: their runs solve one attempt at a time.
  EXPECT_NE(ReadAll(d + "/out/cells/mandala_l0_s1_default_sd/run/run.yaml")
                .find("speculative_attempts: false"),
            std::string::npos);
  // Run again: nothing to do, the same results.
  const auto again = RunSdslam("sweep --config " + cfg + " --out " + d + "/out --no-plots");
  EXPECT_NE(again.output.find("4 done before, 0 to run"), std::string::npos) << again.output;
  // Another config into the same folder is refused; so is a folder sdslam did not write.
  const std::string other = Write(d, "other.yaml", std::string(kTiny) + "description: x\n");
  EXPECT_EQ(RunSdslam("sweep --config " + other + " --out " + d + "/out").code, 1);
  fs::create_directories(d + "/foreign");
  Write(d + "/foreign", "thesis.tex", "mine");
  const auto foreign = RunSdslam("sweep --config " + cfg + " --out " + d + "/foreign");
  EXPECT_EQ(foreign.code, 1);
  EXPECT_NE(foreign.output.find("not an sdslam sweep"), std::string::npos) << foreign.output;
  EXPECT_EQ(ReadAll(d + "/foreign/thesis.tex"), "mine");
}

// A run that never initialises is a row with null scores and status not_evaluated, never a seed
// whose missing score the summary's median leaves out silently (issue 18).
TEST(Sweep, ACellWithNothingToEvaluateIsNotAnOkSeed) {
  const std::string d = TempDir("empty");
  const std::string cfg =
      Write(d, "e.yaml",
            "name: empty\nframes: 8\nwidth: 320\nheight: 240\nscenes: [mandala]\nlevels: [0]\n"
            "modes: [sd]\nseeds: [1]\nvariants:\n  - name: never\n"
            "    set: {system.mapping.min_shared_points: 100000}\n");
  const auto r = RunSdslam("sweep --config " + cfg + " --out " + d + "/out --no-plots");
  EXPECT_EQ(r.code, 1) << r.output;
  const nlohmann::json row = ReadJson(d + "/out/cells/mandala_l0_s1_never_sd/row.json");
  EXPECT_EQ(row["status"], "not_evaluated") << row.dump();
  EXPECT_TRUE(row["rmse_mm"].is_null()) << row.dump();
  EXPECT_EQ(row["tracked_fraction"].get<double>(), 0);
  const std::string summary = ReadAll(d + "/out/summary.md");
  EXPECT_NE(summary.find("| mandala | 0 | never | sd | 0/1 |"), std::string::npos) << summary;
  EXPECT_NE(summary.find("(not_evaluated): no frame could be evaluated"), std::string::npos)
      << summary;
}

TEST(Sweep, KilledHalfwayAndRestartedRunsNoCellTwice) {
  const std::string d = TempDir("kill");
  const std::string cfg =
      Write(d, "k.yaml",
            "name: k\nframes: 15\nwidth: 320\nheight: 240\nscenes: [mandala]\nlevels: [0, 1]\n"
            "modes: [sd, defslam]\nseeds: [1]\nrun: {system.sequential: true}\n");
  const std::string out = d + "/out";
  // Started in its own process group, killed with its cells once the first row exists.
  const std::string start = "setsid " + std::string(SDSLAM_BIN) + " sweep --config " + cfg +
                            " --out " + out + " --jobs 1 --no-plots > " + d +
                            "/first.log 2>&1 & echo $!";
  FILE* p = popen(start.c_str(), "r");
  int pid = 0;
  ASSERT_EQ(fscanf(p, "%d", &pid), 1);
  pclose(p);
  const std::string first_row = out + "/cells/mandala_l0_s1_default_sd/row.json";
  for (int i = 0; i < 600 && !fs::exists(first_row); ++i)
    std::this_thread::sleep_for(std::chrono::milliseconds(100));
  ASSERT_TRUE(fs::exists(first_row)) << ReadAll(d + "/first.log");
  ASSERT_EQ(std::system(("kill -9 -" + std::to_string(pid)).c_str()), 0);
  std::this_thread::sleep_for(std::chrono::milliseconds(300));
  int rows_before = 0;
  for (const char* n :
       {"l0_s1_default_sd", "l0_s1_default_defslam", "l1_s1_default_sd", "l1_s1_default_defslam"})
    rows_before += fs::exists(out + "/cells/mandala_" + std::string(n) + "/row.json");
  ASSERT_LT(rows_before, 4) << "killed too late to test anything";
  const auto r = RunSdslam("sweep --config " + cfg + " --out " + out + " --jobs 2 --no-plots");
  EXPECT_EQ(r.code, 0) << r.output;
  EXPECT_NE(r.output.find(std::to_string(rows_before) + " done before"), std::string::npos)
      << r.output;
  const std::vector<std::string> rows = Lines(out + "/results.csv");
  ASSERT_EQ(rows.size(), 5u);
  std::set<std::string> names;
  for (size_t i = 1; i < rows.size(); ++i) {
    const std::string name = rows[i].substr(rows[i].find(',') + 1);
    EXPECT_TRUE(names.insert(name.substr(0, name.find(','))).second) << rows[i];
    EXPECT_NE(rows[i].find(",ok,"), std::string::npos) << rows[i];
  }
  // The first cell ran alone (--jobs 1): two attempts at once, the run's default.
  EXPECT_NE(ReadAll(out + "/cells/mandala_l0_s1_default_sd/run/run.yaml")
                .find("speculative_attempts: true"),
            std::string::npos);
  // The first cell finished before the kill and was not started again.
  EXPECT_EQ(Count(ReadAll(out + "/cells/mandala_l0_s1_default_sd/cell.log"), " start"), 1);
}

// A config edited while its sweep runs: a cell started after the edit (`--cell K`, what every
// local job and Slurm task runs) is refused with the reason instead of running the new grid's
// cell K under another name (session 38: two variants renamed mid-sweep ran as cells of the
// new names, and their old cells failed without a reason).
TEST(Sweep, ACellOfAConfigEditedSinceTheSweepStartedIsRefused) {
  const std::string d = TempDir("edited");
  const std::string text =
      "name: e\nframes: 6\nwidth: 320\nheight: 240\nscenes: [mandala]\nlevels: [0]\n"
      "modes: [sd]\nseeds: [1]\nrun: {system.sequential: true}\nvariants:\n  - name: a\n";
  const std::string cfg = Write(d, "e.yaml", text);
  const std::string out = d + "/out";
  const auto first = RunSdslam("sweep --config " + cfg + " --out " + out + " --no-plots");
  ASSERT_EQ(first.code, 0) << first.output;
  ASSERT_TRUE(fs::exists(out + "/cells/mandala_l0_s1_a_sd/row.json"));
  Write(d, "e.yaml", text.substr(0, text.size() - 2) + "b\n");  // variant a renamed b
  const auto cell = RunSdslam("sweep --config " + cfg + " --out " + out + " --cell 0");
  EXPECT_EQ(cell.code, 1) << cell.output;
  EXPECT_NE(cell.output.find("changed since the sweep started"), std::string::npos) << cell.output;
  EXPECT_NE(cell.output.find(out + "/sweep.yaml"), std::string::npos) << cell.output;
  EXPECT_FALSE(fs::exists(out + "/cells/mandala_l0_s1_b_sd")) << "ran the new grid's cell";
  // Restored, the cell is found done.
  Write(d, "e.yaml", text);
  const auto again = RunSdslam("sweep --config " + cfg + " --out " + out + " --cell 0");
  EXPECT_EQ(again.code, 0) << again.output;
  EXPECT_NE(again.output.find("done before"), std::string::npos) << again.output;
}

}  // namespace
}  // namespace sdslam
