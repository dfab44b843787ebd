// `sdslam report`: one self-contained HTML page (three.js inlined, the data embedded) that shows
// what a run did: its estimated surface and points against the ground truth in 3D, the input
// frames with what was tracked, and the per-frame figures; or a sweep's tables and figures with
// a link to each cell's page (docs/report.md).
#pragma once

#include <string>

#include <nlohmann/json.hpp>

#include "core/status.h"

namespace sdslam {

struct RunReportInput {
  std::string run;       // run folder (docs/formats.md)
  std::string sequence;  // its sequence, for the ground truth; empty: a page without it
  // Without a sequence, the frames come from the run's own input (run.yaml) when it can still
  // be read; these override it.
  std::string images, video, calib;
  bool thumbnails = true;
  int thumb_width = 256;  // pixels; the thumbnails keep the image's aspect
  int jpeg_quality = 60;
  int truth_wireframe_vertices = 450;  // the true surface's wireframe, coarsened to about this
  bool quiet = false;
  bool any_sequence = false;  // skip CheckRunMadeOn (experiments/run_folder.h)
};

// The page's data (docs/report.md lists the keys). Errors name the file that is wrong.
Status BuildRunReport(const RunReportInput& in, nlohmann::json* data);

// A sweep folder's page: results.csv as tables, summary.md, the figures (embedded), and a
// link to each cell's report (relative paths, made when `cells` is true and the cell's run
// folder is there).
struct SweepReportInput {
  std::string dir;
  bool cell_reports = true;  // write RUN/report.html for cells that have none
  bool quiet = false;
};
Status BuildSweepReport(const SweepReportInput& in, nlohmann::json* data);

// The HTML page: assets/report/report.html with three.js (Debian's libjs-three), its
// OrbitControls, assets/report/report.js and `data` inlined; written atomically.
Status WriteReportPage(const nlohmann::json& data, const std::string& out_path);

// Where three.js is read from (SDSLAM_THREE_JS_DIR, Debian's /usr/share/javascript/three).
std::string ThreeJsDir();

}  // namespace sdslam
