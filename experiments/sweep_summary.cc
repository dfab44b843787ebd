// results.csv and summary.md of a sweep folder: the rows of the cells merged, the tables of the
// summary (medians over seeds, SD against the baseline, the lost stretch, points on tools).
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <set>

#include <nlohmann/json.hpp>

#include "experiments/sweep.h"
#include "io/atomic_file.h"

namespace sdslam {

namespace fs = std::filesystem;

namespace {

std::string CsvField(const nlohmann::json& v) {
  if (v.is_null()) return "";
  if (v.is_string()) {
    std::string s = v.get<std::string>();
    std::replace(s.begin(), s.end(), ',', ';');
    std::replace(s.begin(), s.end(), '\n', ' ');
    return s;
  }
  if (v.is_number_float()) {
    const double d = v.get<double>();
    if (!std::isfinite(d)) return "";
    char buf[32];
    std::snprintf(buf, sizeof buf, "%.6g", d);
    return buf;
  }
  return v.dump();
}

struct Stat {
  std::vector<double> v;
  std::string Text(const char* fmt) const {
    if (v.empty()) return "-";
    char a[32], b[32], m[32];
    std::snprintf(m, sizeof m, fmt, Percentile(v, 0.5));
    if (v.size() == 1) return m;
    std::snprintf(a, sizeof a, fmt, *std::min_element(v.begin(), v.end()));
    std::snprintf(b, sizeof b, fmt, *std::max_element(v.begin(), v.end()));
    return std::string(m) + " [" + a + ", " + b + "]";
  }
};

double Num(const nlohmann::json& row, const char* key) {
  if (!row.contains(key) || !row[key].is_number()) return NAN;
  return row[key].get<double>();
}

}  // namespace

Status CollectSweep(const SweepConfig& c, const std::vector<SweepCell>& cells,
                    const std::string& out, int* done, int* failed) {
  std::vector<nlohmann::ordered_json> rows;
  std::vector<std::string> columns;
  std::set<std::string> seen;
  *done = *failed = 0;
  for (const SweepCell& cell : cells) {
    std::ifstream in(RowPath(out, cell));
    if (!in) continue;
    nlohmann::ordered_json row;
    try {
      row = nlohmann::ordered_json::parse(in);
    } catch (const std::exception& e) {
      return Status::Error(RowPath(out, cell) + ": " + e.what());
    }
    ++*done;
    if (row.value("status", "") != "ok") ++*failed;
    for (const auto& [k, v] : row.items())
      if (seen.insert(k).second) columns.push_back(k);
    rows.push_back(std::move(row));
  }
  std::string csv;
  for (size_t i = 0; i < columns.size(); ++i) csv += (i ? "," : "") + columns[i];
  csv += "\n";
  for (const auto& row : rows) {
    for (size_t i = 0; i < columns.size(); ++i) {
      if (i) csv += ",";
      if (row.contains(columns[i])) csv += CsvField(row[columns[i]]);
    }
    csv += "\n";
  }
  if (Status s = WriteFileAtomic(out + "/results.csv", csv); !s.ok()) return s;

  // summary.md: per scene, level, variant and mode, the median and range over seeds.
  struct Group {
    std::string scene, variant, mode;
    int level = 0, cells = 0, ok = 0;
    Stat rmse, drift, tracked, ate, ms;
    // Sequences with a lost stretch (docs/metrics.md).
    Stat recovered, tracked_after, before, after, relocalised, new_maps;
    Stat tool_points;  // tool_point_fraction
  };
  std::vector<Group> groups;
  auto group_of = [&](const nlohmann::ordered_json& r) -> Group& {
    for (Group& g : groups)
      if (g.scene == r["scene"] && g.level == r["level"] && g.variant == r["variant"] &&
          g.mode == r["mode"])
        return g;
    Group g;
    g.scene = r["scene"];
    g.level = r["level"];
    g.variant = r["variant"];
    g.mode = r["mode"];
    groups.push_back(g);
    return groups.back();
  };
  for (const auto& r : rows) {
    Group& g = group_of(r);
    ++g.cells;
    if (r.value("status", "") != "ok") continue;
    ++g.ok;
    auto add = [&](Stat* s, const char* k) {
      const double v = Num(r, k);
      if (std::isfinite(v)) s->v.push_back(v);
    };
    add(&g.rmse, "rmse_mm");
    add(&g.drift, "scale_drift");
    add(&g.tracked, "tracked_fraction");
    add(&g.ate, "ate_rmse_mm");
    add(&g.ms, "ms_per_frame_median");
    add(&g.tool_points, "tool_point_fraction");
    add(&g.recovered, "recovered_after_frames");
    add(&g.tracked_after, "tracked_fraction_after_return");
    add(&g.before, "rmse_mm_before_loss");
    add(&g.after, "rmse_mm_after_return");
    if (!std::isfinite(Num(r, "lost_frame_end"))) continue;
    add(&g.relocalised, "run_relocalisations");
    add(&g.new_maps, "run_reinitialisations");
  }
  std::string md = "# Sweep " + c.name + "\n\n";
  md += "Config `" + c.file + "`: " + std::to_string(cells.size()) + " cells, " +
        std::to_string(*done) + " done, " + std::to_string(*failed) + " failed or not evaluated; " +
        std::to_string(c.frames) + " frames at " + std::to_string(c.width) + "x" +
        std::to_string(c.height) + ". Each entry: median [min, max] over the seeds " +
        "(docs/metrics.md for the metrics).\n\n";
  md +=
      "| scene | level | variant | mode | seeds ok | rmse_mm | scale_drift | tracked_fraction "
      "| ate_rmse_mm | ms/frame |\n|---|---|---|---|---|---|---|---|---|---|\n";
  for (const Group& g : groups)
    md += "| " + g.scene + " | " + LevelText(g.level) + " | " + g.variant + " | " + g.mode + " | " +
          std::to_string(g.ok) + "/" + std::to_string(g.cells) + " | " + g.rmse.Text("%.2f") +
          " | " + g.drift.Text("%.3f") + " | " + g.tracked.Text("%.3f") + " | " +
          g.ate.Text("%.1f") + " | " + g.ms.Text("%.1f") + " |\n";
  // SD against DefSLAM where both ran: the paper's claim, cell group by cell group.
  std::string cmp;
  for (const Group& sd : groups) {
    if (sd.mode != "sd") continue;
    for (const Group& df : groups) {
      if (df.mode != "defslam" || df.scene != sd.scene || df.level != sd.level ||
          df.variant != sd.variant || sd.rmse.v.empty() || df.rmse.v.empty())
        continue;
      const double r_sd = Percentile(sd.rmse.v, 0.5), r_df = Percentile(df.rmse.v, 0.5);
      const double d_sd = Percentile(sd.drift.v, 0.5), d_df = Percentile(df.drift.v, 0.5);
      const double t_sd = Percentile(sd.tracked.v, 0.5), t_df = Percentile(df.tracked.v, 0.5);
      // The errors average the tracked frames only: with different tracked fractions they
      // describe different frames, and the verdict would reward losing the hard ones.
      const bool comparable = std::abs(t_sd - t_df) <= 0.05;
      auto verdict = [&](bool sd_better) -> std::string {
        if (!comparable) return "not comparable (tracked)";
        return sd_better ? "yes" : "no";
      };
      char line[640];
      std::snprintf(line, sizeof line,
                    "| %s | %s | %s | %.2f | %.2f | %.2f | %.3f | %.3f | %.3f | %.3f | %s | %s |\n",
                    sd.scene.c_str(), LevelText(sd.level).c_str(), sd.variant.c_str(), r_sd, r_df,
                    r_df / r_sd, d_sd, d_df, t_sd, t_df, verdict(r_sd < r_df).c_str(),
                    verdict(std::abs(std::log(d_sd)) < std::abs(std::log(d_df))).c_str());
      cmp += line;
    }
  }
  if (!cmp.empty())
    md +=
        "\n## SD-DefSLAM against the DefSLAM baseline (medians over seeds)\n\n"
        "`sd better` compares the medians where both modes tracked the same share of frames "
        "(within 0.05: the errors average tracked frames only); a scale drift is better the "
        "closer it is to 1.\n\n"
        "| scene | level | variant | rmse_mm sd | rmse_mm defslam | defslam / sd | "
        "scale_drift sd | scale_drift defslam | tracked sd | tracked defslam | sd better rmse | "
        "sd better drift |\n"
        "|---|---|---|---|---|---|---|---|---|---|---|---|\n" +
        cmp;
  std::string loss;
  for (const Group& g : groups)
    if (!g.tracked_after.v.empty()) {
      std::vector<double> ratio;
      for (size_t i = 0; i < std::min(g.before.v.size(), g.after.v.size()); ++i)
        ratio.push_back(g.after.v[i] / g.before.v[i]);
      Stat r;
      r.v = ratio;
      loss += "| " + g.scene + " | " + LevelText(g.level) + " | " + g.variant + " | " + g.mode +
              " | " + g.recovered.Text("%.0f") + " | " + g.tracked_after.Text("%.3f") + " | " +
              g.before.Text("%.2f") + " | " + g.after.Text("%.2f") + " | " + r.Text("%.2f") +
              " | " + g.relocalised.Text("%.0f") + " | " + g.new_maps.Text("%.0f") + " |\n";
    }
  if (!loss.empty())
    md +=
        "\n## After the lost stretch\n\n"
        "Frames from the view's return to the first tracked frame, the tracked share of the "
        "frames from the return on, rmse_mm before the loss and after the return and their "
        "ratio, RELOCALIZED frames and new maps over the run (median [min, max] over seeds).\n\n"
        "| scene | level | variant | mode | recovered after | tracked after return | "
        "rmse_mm before | rmse_mm after | after / before | relocalised | new maps |\n"
        "|---|---|---|---|---|---|---|---|---|---|---|\n" +
        loss;
  // Where the sequences have tools: the share of the points used that lay on them.
  std::string tools;
  bool any_tool = false;
  for (const Group& g : groups)
    for (double v : g.tool_points.v) any_tool = any_tool || v > 0;
  if (any_tool)
    for (const Group& g : groups)
      tools += "| " + g.scene + " | " + LevelText(g.level) + " | " + g.variant + " | " + g.mode +
               " | " + g.rmse.Text("%.2f") + " | " + g.tool_points.Text("%.4f") + " | " +
               g.tracked.Text("%.3f") + " |\n";
  if (!tools.empty())
    md +=
        "\n## Points on tools\n\n"
        "`tool_point_fraction`: the share of the points a run used that lay on tool pixels of "
        "the ground-truth masks (never scored by rmse_mm).\n\n"
        "| scene | level | variant | mode | rmse_mm | tool_point_fraction | tracked_fraction |\n"
        "|---|---|---|---|---|---|---|\n" +
        tools;
  std::string failures;
  for (const auto& r : rows)
    if (r.value("status", "") != "ok")
      failures += "- `" + r.value("name", std::string()) + "` (" +
                  r.value("status", std::string()) + "): " + r.value("error", std::string()) + "\n";
  if (!failures.empty()) md += "\n## Failed and unevaluated cells\n\n" + failures;
  return WriteFileAtomic(out + "/summary.md", md);
}

}  // namespace sdslam
