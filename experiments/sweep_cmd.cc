// sdslam sweep: a grid of generate / run / evaluate cells on the local cores or as a Slurm job
// array, resumable, with results.csv, summary.md and figures (docs/experiments.md).
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <map>
#include <set>
#include <sstream>
#include <thread>

#include <yaml-cpp/yaml.h>
#include <nlohmann/json.hpp>

#include "experiments/command_line.h"
#include "experiments/commands.h"
#include "experiments/sweep.h"
#include "io/atomic_file.h"

namespace sdslam {

namespace fs = std::filesystem;

namespace {

constexpr const char* kMarker = "sweep.yaml";

std::string ClockText(double s) {
  char b[32];
  const int t = static_cast<int>(s + 0.5);
  if (t >= 3600)
    std::snprintf(b, sizeof b, "%dh%02dm", t / 3600, t / 60 % 60);
  else
    std::snprintf(b, sizeof b, "%dm%02ds", t / 60, t % 60);
  return b;
}

// The sweep folder: new, or one this config started (its sweep.yaml holds the config's text).
Status PrepareOut(const std::string& out, const SweepConfig& c, int cells) {
  std::error_code ec;
  const std::string marker = out + "/" + kMarker;
  if (fs::exists(out)) {
    if (!fs::is_directory(out)) return Status::Error(out + ": exists and is not a folder");
    if (fs::exists(marker)) {
      try {
        const YAML::Node m = YAML::LoadFile(marker);
        if (!m["config_text"] || m["config_text"].as<std::string>() != c.text)
          return Status::Error(
              out + " holds a sweep of another config (" +
              (m["config_file"] ? m["config_file"].as<std::string>() : "?") +
              ", or that file changed since the sweep started; its text then is in " + marker +
              "); resume it with that config or choose another --out");
      } catch (const YAML::Exception& e) {
        return Status::Error(marker + ": " + e.what());
      }
      return Status::Ok();
    }
    if (!fs::is_empty(out, ec))
      return Status::Error(out + ": not empty and not an sdslam sweep (no " + kMarker +
                           "); choose another --out");
  }
  fs::create_directories(out, ec);
  if (ec) return Status::Error(out + ": cannot create: " + ec.message());
  YAML::Emitter y;
  y << YAML::Comment("sdslam sweep: this folder's grid (do not edit; the cells depend on it)");
  y << YAML::BeginMap << YAML::Key << "format_version" << YAML::Value << 1 << YAML::Key
    << "config_file" << YAML::Value << c.file << YAML::Key << "name" << YAML::Value << c.name
    << YAML::Key << "cells" << YAML::Value << cells << YAML::Key << "config_text" << YAML::Value
    << YAML::Literal << c.text << YAML::EndMap;
  return WriteFileAtomic(marker, std::string(y.c_str()) + "\n");
}

// A cell's row, parsed (a discarded value when it is missing or unreadable).
nlohmann::json ReadRow(const std::string& out, const SweepCell& cell) {
  std::ifstream in(RowPath(out, cell));
  if (!in) return nlohmann::json(nlohmann::json::value_t::discarded);
  return nlohmann::json::parse(in, nullptr, false);
}

bool RowDone(const std::string& out, const SweepCell& cell, bool retry_failed) {
  if (!fs::exists(RowPath(out, cell))) return false;
  if (!retry_failed) return true;
  const nlohmann::json row = ReadRow(out, cell);
  return row.is_object() && row.value("status", "") == "ok";
}

// "0-3,7,9-10" for sbatch --array.
std::string Ranges(const std::vector<int>& v) {
  std::string s;
  for (size_t i = 0; i < v.size();) {
    size_t j = i;
    while (j + 1 < v.size() && v[j + 1] == v[j] + 1) ++j;
    if (!s.empty()) s += ",";
    s += std::to_string(v[i]) + (j > i ? "-" + std::to_string(v[j]) : "");
    i = j + 1;
  }
  return s;
}

// Runs a command, returns its exit code and (trimmed) standard output.
int Capture(const std::string& command, std::string* output) {
  output->clear();
  FILE* p = popen(command.c_str(), "r");
  if (!p) return 127;
  char buf[256];
  while (fgets(buf, sizeof buf, p)) *output += buf;
  const int rc = pclose(p);
  while (!output->empty() && (output->back() == '\n' || output->back() == ' ')) output->pop_back();
  return WIFEXITED(rc) ? WEXITSTATUS(rc) : 127;
}

std::string ShellQuote(const std::string& s) {
  std::string q = "'";
  for (char c : s) q += c == '\'' ? std::string("'\\''") : std::string(1, c);
  return q + "'";
}

void MakePlots(const std::string& out, bool quiet) {
  const std::string script = std::string(SDSLAM_SOURCE_DIR) + "/scripts/plot_sweep.py";
  if (!fs::exists(script)) {
    std::printf("sweep: no figures (%s not found)\n", script.c_str());
    return;
  }
  // The first python3 on the PATH with matplotlib, else Debian's (a pyenv or venv python3
  // first on the PATH may not see Debian's python3-matplotlib).
  std::string python, ignored;
  for (const char* p : {"python3", "/usr/bin/python3"})
    if (Capture(std::string(p) + " -c 'import matplotlib' 2>&1", &ignored) == 0) {
      python = p;
      break;
    }
  if (python.empty()) {
    std::printf(
        "sweep: no figures: python3-matplotlib is not installed (apt-get install "
        "python3-matplotlib; then python3 %s %s)\n",
        script.c_str(), out.c_str());
    return;
  }
  std::string log;
  const int rc = Capture(python + " " + ShellQuote(script) + " " + ShellQuote(out) + " 2>&1", &log);
  if (rc != 0)
    std::printf("sweep: plot_sweep.py failed:\n%s\n", log.c_str());
  else if (!quiet)
    std::printf("%s\n", log.c_str());
}

int Finish(const SweepConfig& c, const std::vector<SweepCell>& cells, const std::string& out,
           bool keep_sequences, bool plots, bool quiet) {
  int done = 0, failed = 0;
  if (Status s = CollectSweep(c, cells, out, &done, &failed); !s.ok())
    return ReportError("sweep", s.message(), 1);
  std::error_code ec;
  if (!keep_sequences && done == static_cast<int>(cells.size()))
    fs::remove_all(out + "/sequences", ec);
  if (plots) MakePlots(out, quiet);
  std::printf(
      "sweep: %d of %zu cells done, %d failed or not evaluated; wrote %s/results.csv and "
      "%s/summary.md\n",
      done, cells.size(), failed, out.c_str(), out.c_str());
  if (failed > 0) {
    std::ifstream md(out + "/summary.md");
    std::string line;
    bool in_failed = false;
    while (std::getline(md, line)) {
      if (line == "## Failed and unevaluated cells") in_failed = true;
      if (in_failed && line.rfind("- ", 0) == 0) std::printf("  failed %s\n", line.c_str() + 2);
    }
  }
  return done == static_cast<int>(cells.size()) && failed == 0 ? 0 : 1;
}

int RunLocal(const std::string& exe, const std::string& config_abs, const SweepConfig& c,
             const std::vector<SweepCell>& cells, const std::string& out, int jobs,
             bool keep_sequences, bool retry_failed, bool quiet) {
  std::vector<int> pending;
  std::map<std::string, int> uses;  // cells still to finish per sequence
  for (const SweepCell& cell : cells)
    if (!RowDone(out, cell, retry_failed)) {
      pending.push_back(cell.index);
      ++uses[cell.sequence];
    }
  const int total = static_cast<int>(cells.size());
  int finished = total - static_cast<int>(pending.size()), failed_now = 0, ran = 0;
  std::printf("sweep %s: %d cells, %d done before, %d to run on %d jobs (%s)\n", c.name.c_str(),
              total, finished, static_cast<int>(pending.size()), jobs, out.c_str());
  std::fflush(stdout);
  const auto t0 = std::chrono::steady_clock::now();
  std::map<pid_t, int> running;
  size_t next = 0;
  while (next < pending.size() || !running.empty()) {
    while (next < pending.size() && static_cast<int>(running.size()) < jobs) {
      const SweepCell& cell = cells[pending[next++]];
      std::error_code ec;
      fs::create_directories(CellDir(out, cell), ec);
      fs::remove(RowPath(out, cell), ec);  // a failed row being retried
      const std::string log = CellDir(out, cell) + "/cell.log";
      std::vector<std::string> args = {exe,      "sweep", "--config", config_abs,
                                       "--out",  out,     "--cell",   std::to_string(cell.index),
                                       "--quiet"};
      if (jobs > 1) args.push_back("--cores-shared");
      const int pid = StartLogged(args, log);
      if (pid < 0) return ReportError("sweep", "cannot start " + exe, 1);
      running[pid] = cell.index;
    }
    int status = 0;
    const pid_t pid = waitpid(-1, &status, 0);
    if (pid < 0) {
      if (errno == EINTR) continue;
      break;
    }
    auto it = running.find(pid);
    if (it == running.end()) continue;
    const SweepCell& cell = cells[it->second];
    running.erase(it);
    ++finished;
    ++ran;
    std::string state = "ok";
    std::ifstream row(RowPath(out, cell));
    if (!row) {
      // The cell's process died before writing its row (a crash, a kill): a failed row.
      const std::string why =
          WIFSIGNALED(status)
              ? "the cell's process was ended by signal " + std::to_string(WTERMSIG(status))
              : "the cell's process exited with " + std::to_string(WEXITSTATUS(status)) +
                    " without a row";
      (void)WriteFailedRow(c, cell, out, why + " (see " + CellDir(out, cell) + "/cell.log)");
      state = "failed: " + why;
      ++failed_now;
    } else if (WIFEXITED(status) && WEXITSTATUS(status) != 0) {
      const nlohmann::json r = ReadRow(out, cell);
      state = "failed: " + (r.is_object() ? r.value("error", std::string("see cell.log"))
                                          : std::string("see cell.log"));
      ++failed_now;
    }
    if (--uses[cell.sequence] == 0 && !keep_sequences) {
      std::error_code ec;
      fs::remove_all(SequenceDir(out, cell), ec);
      fs::remove(SequenceDir(out, cell) + ".generate-lock", ec);
    }
    int done = 0, failed = 0;
    (void)CollectSweep(c, cells, out, &done, &failed);
    const double elapsed =
        std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    const double left = elapsed / ran * (total - finished);
    if (!quiet || state != "ok")
      std::printf("sweep [%d/%d] %s %s; %s elapsed, ~%s left\n", finished, total, cell.name.c_str(),
                  state.c_str(), ClockText(elapsed).c_str(), ClockText(left).c_str());
    std::fflush(stdout);
  }
  (void)failed_now;
  return -1;
}

int RunSlurm(const std::string& exe, const std::string& config_abs, const SweepConfig& c,
             const std::vector<SweepCell>& cells, const std::string& out, SlurmResources r,
             bool keep_sequences, bool retry_failed, bool wait, bool no_plots) {
  std::vector<int> pending;
  for (const SweepCell& cell : cells)
    if (!RowDone(out, cell, retry_failed)) pending.push_back(cell.index);
  const std::string dir = out + "/slurm";
  std::error_code ec;
  fs::create_directories(dir, ec);
  if (ec) return ReportError("sweep", dir + ": cannot create: " + ec.message(), 1);
  auto header = [&](const std::string& name, int cpus) {
    std::string s = "#!/bin/bash\n# written by sdslam sweep\n#SBATCH --job-name=" + name + "\n";
    if (!r.partition.empty()) s += "#SBATCH --partition=" + r.partition + "\n";
    s += "#SBATCH --time=" + r.time + "\n#SBATCH --cpus-per-task=" + std::to_string(cpus) +
         "\n#SBATCH --mem=" + r.mem + "\n";
    return s;
  };
  const std::string base = exe + " sweep --config " + ShellQuote(config_abs) + " --out " +
                           ShellQuote(out) + (keep_sequences ? " --keep-sequences" : "") +
                           (no_plots ? " --no-plots" : "");
  std::string job_id;
  if (!pending.empty()) {
    std::string array = header("sdslam-" + c.name, r.cpus);
    array += "#SBATCH --array=" + Ranges(pending) +
             (r.max_parallel > 0 ? "%" + std::to_string(r.max_parallel) : "") + "\n";
    array += "#SBATCH --output=" + dir + "/cell_%a.out\n";
    array += "exec " + base + " --cell \"$SLURM_ARRAY_TASK_ID\" --quiet\n";
    if (Status s = WriteFileAtomic(dir + "/array.sh", array); !s.ok())
      return ReportError("sweep", s.message(), 1);
    if (Capture("sbatch --parsable " + ShellQuote(dir + "/array.sh") + " 2>&1", &job_id) != 0)
      return ReportError("sweep", "sbatch " + dir + "/array.sh failed: " + job_id, 1);
    job_id = job_id.substr(0, job_id.find(';'));
    std::printf("sweep %s: %zu cells as Slurm array job %s (%s/array.sh)\n", c.name.c_str(),
                pending.size(), job_id.c_str(), dir.c_str());
  }
  std::string collect = header("sdslam-" + c.name + "-collect", 1);
  collect += "#SBATCH --output=" + dir + "/collect.out\n";
  collect += "exec " + base + " --collect\n";
  if (Status s = WriteFileAtomic(dir + "/collect.sh", collect); !s.ok())
    return ReportError("sweep", s.message(), 1);
  std::string collect_id;
  const std::string dep = job_id.empty() ? "" : " --dependency=afterany:" + job_id;
  if (Capture("sbatch --parsable" + dep + (wait ? " --wait" : "") + " " +
                  ShellQuote(dir + "/collect.sh") + " 2>&1",
              &collect_id) != 0)
    return ReportError("sweep", "sbatch " + dir + "/collect.sh failed: " + collect_id, 1);
  collect_id = collect_id.substr(0, collect_id.find(';'));
  std::printf("sweep %s: collect job %s after it; results in %s/results.csv (squeue -j %s%s)\n",
              c.name.c_str(), collect_id.c_str(), out.c_str(),
              job_id.empty() ? collect_id.c_str() : job_id.c_str(),
              wait ? "" : "; --wait blocks until done");
  if (wait) {
    std::ifstream log(dir + "/collect.out");
    std::stringstream ss;
    ss << log.rdbuf();
    std::printf("%s", ss.str().c_str());
    int done = 0, failed = 0;
    (void)CollectSweep(c, cells, out, &done, &failed);
    return done == static_cast<int>(cells.size()) && failed == 0 ? 0 : 1;
  }
  return 0;
}

}  // namespace

int SweepCommand(int argc, char** argv) {
  std::string config_path, out, backend = "local";
  int jobs = static_cast<int>(std::max(1u, std::thread::hardware_concurrency()));
  int cell = -1;
  bool collect = false, keep = false, retry = false, quiet = false, no_plots = false, wait = false;
  bool cores_shared = false;
  SlurmResources res;
  std::string partition, time, mem;
  int cpus = 0, max_parallel = -1;
  CommandLine cl("sweep", "sdslam sweep --config FILE --out DIR [--jobs N] [--backend local|slurm]",
                 "A grid of cells (scenes x levels x seeds x variants x modes), each generate, "
                 "run and evaluate,\nmerged into DIR/results.csv and DIR/summary.md with figures "
                 "in DIR/figures/. Resumable:\na cell whose row exists is not run again "
                 "(docs/experiments.md).");
  cl.Plain("out", &out, "sweep folder (results.csv, summary.md, figures/, cells/)");
  cl.Plain("jobs", &jobs, "local backend: cells at once (default: the cores)");
  cl.Plain("backend", &backend, "local (the cores of this machine) | slurm (a job array)");
  cl.Plain("cell", &cell, "run only cell K of the grid (what each Slurm array task does)");
  cl.PlainSwitch("cores-shared", &cores_shared,
                 "with --cell: other cells share this machine's cores (the local backend with "
                 "--jobs > 1 says so): one solver attempt at a time, same results");
  cl.PlainSwitch("collect", &collect,
                 "merge the rows present into results.csv, summary.md, "
                 "figures (the Slurm collect job)");
  cl.PlainSwitch("keep-sequences", &keep,
                 "keep the generated sequences (default: removed "
                 "once every cell that reads them is done)");
  cl.PlainSwitch("retry-failed", &retry, "run failed cells again (default: their row stands)");
  cl.PlainSwitch("no-plots", &no_plots, "no figures");
  cl.PlainSwitch("wait", &wait, "slurm: block until the collect job has finished");
  cl.Plain("partition", &partition, "slurm: partition (default: the config's, else the cluster's)");
  cl.Plain("time", &time, "slurm: time limit per cell (default: the config's, else 01:00:00)");
  cl.Plain("cpus", &cpus, "slurm: CPUs per cell (default: the config's, else 2)");
  cl.Plain("mem", &mem, "slurm: memory per cell (default: the config's, else 2G)");
  cl.Plain("max-parallel", &max_parallel, "slurm: array tasks at once (default: no limit)");
  cl.PlainSwitch("quiet", &quiet, "only failures and the end");
  // The config is the sweep's, not an options table: read here, not by CommandLine's --config.
  std::vector<char*> args(argv, argv + argc);
  for (size_t i = 1; i + 1 < args.size(); ++i)
    if (std::string(args[i]) == "--config") {
      config_path = args[i + 1];
      args.erase(args.begin() + i, args.begin() + i + 2);
      break;
    }
  if (const int code = cl.Parse(static_cast<int>(args.size()), args.data()); code >= 0) return code;
  if (config_path.empty()) return ReportError("sweep", "missing --config FILE (see --help)", 2);
  if (out.empty()) return ReportError("sweep", "missing --out DIR (see --help)", 2);
  if (backend != "local" && backend != "slurm")
    return ReportError("sweep", "--backend must be local or slurm, not '" + backend + "'", 2);
  if (jobs < 1) return ReportError("sweep", "--jobs must be >= 1", 2);
  SweepConfig c;
  if (Status s = ReadSweepConfig(config_path, &c); !s.ok())
    return ReportError("sweep", s.message(), 1);
  const std::vector<SweepCell> cells = ExpandGrid(c);
  std::error_code ec;
  const std::string out_abs = fs::absolute(out, ec).lexically_normal().string();
  const std::string config_abs = fs::absolute(config_path, ec).lexically_normal().string();
  const std::string exe = fs::read_symlink("/proc/self/exe", ec).string();
  if (ec || exe.empty()) return ReportError("sweep", "cannot find the sdslam binary", 1);
  if (cell >= 0) {
    if (cell >= static_cast<int>(cells.size()))
      return ReportError("sweep",
                         "--cell " + std::to_string(cell) + ": the grid has " +
                             std::to_string(cells.size()) + " cells",
                         2);
    // The folder's sweep.yaml holds the config's text the sweep started with: a config edited
    // since (a cell started after the edit would run another grid's cell K, and write its row
    // under that cell's name) is refused, as a new sweep of it would be.
    if (Status s = PrepareOut(out_abs, c, static_cast<int>(cells.size())); !s.ok())
      return ReportError("sweep", s.message(), 1);
    if (RowDone(out_abs, cells[cell], retry)) {
      if (!quiet) std::printf("cell %d %s: done before\n", cell, cells[cell].name.c_str());
      return 0;
    }
    const Status s = RunCell(exe, c, cells[cell], out_abs, quiet, cores_shared);
    return s.ok() ? 0 : 1;
  }
  if (Status s = PrepareOut(out_abs, c, static_cast<int>(cells.size())); !s.ok())
    return ReportError("sweep", s.message(), 1);
  if (collect) return Finish(c, cells, out_abs, keep, !no_plots, quiet);
  if (backend == "slurm") {
    res = c.slurm;
    if (!partition.empty()) res.partition = partition;
    if (!time.empty()) res.time = time;
    if (!mem.empty()) res.mem = mem;
    if (cpus > 0) res.cpus = cpus;
    if (max_parallel >= 0) res.max_parallel = max_parallel;
    std::string ignored;
    if (Capture("command -v sbatch", &ignored) != 0)
      return ReportError("sweep",
                         "--backend slurm: sbatch not found (is Slurm installed? "
                         "scripts/slurm_local.sh start sets up a one-node cluster)",
                         1);
    return RunSlurm(exe, config_abs, c, cells, out_abs, res, keep, retry, wait, no_plots);
  }
  const int code = RunLocal(exe, config_abs, c, cells, out_abs, jobs, keep, retry, quiet);
  if (code >= 0) return code;
  return Finish(c, cells, out_abs, keep, !no_plots, quiet);
}

}  // namespace sdslam
