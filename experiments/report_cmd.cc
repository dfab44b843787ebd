// sdslam report: a run's (or a sweep's) self-contained HTML page (docs/report.md).
#include <cstdio>
#include <filesystem>
#include <string>

#include "experiments/command_line.h"
#include "experiments/commands.h"
#include "experiments/report.h"

namespace sdslam {

int ReportCommand(int argc, char** argv) {
  RunReportInput in;
  std::string sweep, out;
  bool no_thumbnails = false, no_cell_reports = false;
  CommandLine cl(
      "report",
      "sdslam report --run RUN [--sequence SEQ] [--out FILE] | sdslam report --sweep DIR [--out "
      "FILE]",
      "One self-contained HTML page (three.js inlined, no network needed) of what a run did: its "
      "estimated\nsurface and points in 3D against the ground truth (with --sequence), the input "
      "frames with the\ntracked points, and per-frame plots; default RUN/report.html. With "
      "--sweep, "
      "the sweep's tables and\nfigures and a page per cell (DIR/report.html). docs/report.md.");
  cl.Plain("run", &in.run, "run folder (sdslam run)");
  cl.Plain("sequence", &in.sequence, "the run's sequence: the ground truth parts of the page");
  cl.PlainSwitch("any-sequence", &in.any_sequence,
                 "show the run against --sequence even when its run.yaml says it was made on "
                 "another sequence");
  cl.Plain("images", &in.images,
           "without --sequence: the run's image folder (default: run.yaml's)");
  cl.Plain("video", &in.video, "without --sequence: the run's video (default: run.yaml's)");
  cl.Plain("calib", &in.calib, "with --images / --video: the calibration (default: run.yaml's)");
  cl.Plain("sweep", &sweep, "sweep folder (sdslam sweep) instead of a run");
  cl.Plain("out", &out, "the page to write (default RUN/report.html or DIR/report.html)");
  cl.Plain("thumb-width", &in.thumb_width, "width of the frame thumbnails, pixels");
  cl.Plain("jpeg-quality", &in.jpeg_quality, "thumbnail JPEG quality, 1..100");
  cl.PlainSwitch("no-thumbnails", &no_thumbnails, "no input frames in the page (smaller)");
  cl.PlainSwitch("no-cell-reports", &no_cell_reports,
                 "--sweep: link only the cell pages that exist, make none");
  cl.PlainSwitch("quiet", &in.quiet, "no progress output");
  if (const int code = cl.Parse(argc, argv); code >= 0) return code;
  if (in.run.empty() == sweep.empty())
    return ReportError("report", "give exactly one of --run and --sweep", 2);
  if (in.thumb_width < 16 || in.thumb_width > 4096)
    return ReportError("report", "thumb-width must be within 16..4096 (--thumb-width)", 2);
  if (in.jpeg_quality < 1 || in.jpeg_quality > 100)
    return ReportError("report", "jpeg-quality must be within 1..100 (--jpeg-quality)", 2);
  if (!sweep.empty() && !in.sequence.empty())
    return ReportError("report", "--sequence is for --run (a sweep's cells name their own)", 2);
  in.thumbnails = !no_thumbnails;
  nlohmann::json data;
  Status st;
  if (!in.run.empty()) {
    if (out.empty()) out = in.run + "/report.html";
    st = BuildRunReport(in, &data);
  } else {
    if (out.empty()) out = sweep + "/report.html";
    SweepReportInput s;
    s.dir = sweep;
    s.cell_reports = !no_cell_reports;
    s.quiet = in.quiet;
    st = BuildSweepReport(s, &data);
  }
  if (st.ok()) st = WriteReportPage(data, out);
  if (!st.ok()) return ReportError("report", st.message(), 1);
  std::error_code ec;
  const auto bytes = std::filesystem::file_size(out, ec);
  std::printf("report: wrote %s (%.1f MB)\n", out.c_str(), ec ? 0.0 : bytes / 1e6);
  for (const auto& note : data.value("notes", nlohmann::json::array()))
    std::fprintf(stderr, "report: note: %s\n", note.get<std::string>().c_str());
  return 0;
}

}  // namespace sdslam
