// The report page: the template with three.js, the viewer and the data inlined; and a sweep
// folder's page.
#include <algorithm>
#include <filesystem>

#include <yaml-cpp/yaml.h>

#include "experiments/assets.h"
#include "experiments/report.h"
#include "experiments/report_encoding.h"
#include "io/atomic_file.h"
#include "io/csv.h"

#ifndef SDSLAM_THREE_JS_DIR
#define SDSLAM_THREE_JS_DIR "/usr/share/javascript/three"
#endif

namespace sdslam {

namespace {

namespace fs = std::filesystem;
constexpr const char* kReportMarker = "<!-- sdslam report";

// `text` with every `key` replaced by `value` (the template's markers appear once each).
Status ReplaceMarker(const std::string& file, const std::string& key, const std::string& value,
                     std::string* text) {
  const size_t at = text->find(key);
  if (at == std::string::npos) return Status::Error(file + ": no " + key + " marker");
  text->replace(at, key.size(), value);
  return Status::Ok();
}

// Inside <script>: "</script" (and "<!--") would end or confuse the element.
std::string ScriptSafe(std::string s) {
  for (size_t at = 0; (at = s.find("</", at)) != std::string::npos; at += 3)
    s.replace(at, 2, "<\\/");
  for (size_t at = 0; (at = s.find("<!--", at)) != std::string::npos; at += 5)
    s.replace(at, 4, "<\\!--");
  return s;
}

}  // namespace

std::string ThreeJsDir() { return SDSLAM_THREE_JS_DIR; }

Status WriteReportPage(const nlohmann::json& data, const std::string& out_path) {
  const std::string page = AssetPath("report/report.html"), app = AssetPath("report/report.js");
  const std::string three = ThreeJsDir() + "/build/three.min.js",
                    orbit = ThreeJsDir() + "/examples/js/controls/OrbitControls.js";
  for (const std::string& f : {three, orbit})
    if (!fs::is_regular_file(f))
      return Status::Error(f +
                           ": missing; the report inlines three.js from Debian's libjs-three "
                           "(apt-get install libjs-three, or scripts/install_deps.sh)");
  // Never over a file sdslam did not write: an existing page must be one of ours.
  if (fs::exists(out_path)) {
    std::string old;
    SDSLAM_RETURN_IF_ERROR(ReadFileToString(out_path, &old));
    if (old.substr(0, 200).find(kReportMarker) == std::string::npos)
      return Status::Error(out_path + ": exists and is not an sdslam report; not overwritten");
  }
  std::string html, three_js, orbit_js, app_js;
  SDSLAM_RETURN_IF_ERROR(ReadFileToString(page, &html));
  SDSLAM_RETURN_IF_ERROR(ReadFileToString(three, &three_js));
  SDSLAM_RETURN_IF_ERROR(ReadFileToString(orbit, &orbit_js));
  SDSLAM_RETURN_IF_ERROR(ReadFileToString(app, &app_js));
  // The data last: it is the largest, and may hold any text.
  SDSLAM_RETURN_IF_ERROR(ReplaceMarker(page, "/*SDSLAM_THREE*/", ScriptSafe(three_js), &html));
  SDSLAM_RETURN_IF_ERROR(ReplaceMarker(page, "/*SDSLAM_ORBIT*/", ScriptSafe(orbit_js), &html));
  SDSLAM_RETURN_IF_ERROR(ReplaceMarker(page, "/*SDSLAM_APP*/", ScriptSafe(app_js), &html));
  SDSLAM_RETURN_IF_ERROR(ReplaceMarker(page, "/*SDSLAM_DATA*/", ScriptSafe(data.dump()), &html));
  return WriteFileAtomic(out_path, html);
}

Status BuildSweepReport(const SweepReportInput& in, nlohmann::json* data) {
  const std::string results = in.dir + "/results.csv";
  if (!fs::is_regular_file(in.dir + "/sweep.yaml") || !fs::is_regular_file(results))
    return Status::Error(in.dir + ": not a sweep folder (no sweep.yaml and results.csv)");
  CsvTable t;
  SDSLAM_RETURN_IF_ERROR(t.Read(results));
  nlohmann::json& d = *data;
  d = nlohmann::json::object();
  d["format"] = "sdslam sweep report 1";
  d["dir"] = in.dir;
  nlohmann::json columns = nlohmann::json::array(), rows = nlohmann::json::array();
  int c_name = -1;
  SDSLAM_RETURN_IF_ERROR(t.Column("name", &c_name));
  std::vector<std::string> names;
  {
    std::string header;
    SDSLAM_RETURN_IF_ERROR(ReadFileToString(results, &header));
    header = header.substr(0, header.find('\n'));
    size_t a = 0;
    while (a <= header.size()) {
      const size_t b = std::min(header.find(',', a), header.size());
      columns.push_back(header.substr(a, b - a));
      a = b + 1;
    }
  }
  for (size_t i = 0; i < t.num_rows(); ++i) {
    nlohmann::json row = nlohmann::json::array();
    for (size_t c = 0; c < columns.size(); ++c)
      row.push_back(std::string(t.Field(i, static_cast<int>(c))));
    rows.push_back(row);
    names.emplace_back(t.Field(i, c_name));
  }
  d["columns"] = columns;
  d["rows"] = rows;
  std::string summary;
  if (fs::is_regular_file(in.dir + "/summary.md"))
    SDSLAM_RETURN_IF_ERROR(ReadFileToString(in.dir + "/summary.md", &summary));
  d["summary_md"] = summary;
  nlohmann::json figures = nlohmann::json::array();
  if (fs::is_directory(in.dir + "/figures")) {
    std::vector<std::string> pngs;
    for (const auto& e : fs::directory_iterator(in.dir + "/figures"))
      if (e.path().extension() == ".png") pngs.push_back(e.path().string());
    std::sort(pngs.begin(), pngs.end());
    for (const std::string& p : pngs) {
      std::string bytes;
      SDSLAM_RETURN_IF_ERROR(ReadFileToString(p, &bytes));
      figures.push_back(
          {{"name", fs::path(p).filename().string()}, {"png", Base64(bytes.data(), bytes.size())}});
    }
  }
  d["figures"] = figures;
  // A page per cell whose run folder is there (its sequence, when kept, gives the truth).
  nlohmann::json cells = nlohmann::json::object();
  int done = 0;
  for (const std::string& name : names) {
    if (name.empty() || name.find('/') != std::string::npos || name.find("..") != std::string::npos)
      return Status::Error(results + ": cell name '" + name + "' is not a folder name");
    const std::string run = in.dir + "/cells/" + name + "/run";
    nlohmann::json cell = {{"report", nullptr}, {"has_truth", false}};
    if (fs::is_regular_file(run + "/frames.csv")) {
      const std::string page = run + "/report.html";
      std::string sequence;
      try {
        const YAML::Node y = YAML::LoadFile(run + "/run.yaml");
        sequence = y["config"]["input"]["sequence"].as<std::string>("");
      } catch (const YAML::Exception&) {
        sequence.clear();
      }
      const bool truth = !sequence.empty() && fs::is_directory(sequence + "/groundtruth");
      if (in.cell_reports && !fs::is_regular_file(page)) {
        RunReportInput r;
        r.run = run;
        r.sequence = truth ? sequence : "";
        r.quiet = true;
        nlohmann::json cell_data;
        Status st = BuildRunReport(r, &cell_data);
        if (st.ok()) st = WriteReportPage(cell_data, page);
        if (!st.ok()) cell["error"] = st.message();
      }
      if (fs::is_regular_file(page)) {
        cell["report"] = "cells/" + name + "/run/report.html";
        cell["has_truth"] = truth;
      }
    }
    cells[name] = cell;
    ++done;
    if (!in.quiet) std::fprintf(stderr, "\rreport: cell pages %d/%zu", done, names.size());
  }
  if (!in.quiet && !names.empty()) std::fprintf(stderr, "\n");
  d["cells"] = cells;
  return Status::Ok();
}

}  // namespace sdslam
