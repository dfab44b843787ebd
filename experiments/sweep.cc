#include "experiments/sweep.h"

#include <fcntl.h>
#include <spawn.h>
#include <sys/file.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <functional>
#include <set>
#include <sstream>

#include <yaml-cpp/yaml.h>
#include <nlohmann/json.hpp>

#include "experiments/option_fields.h"
#include "experiments/option_table.h"
#include "io/atomic_file.h"

extern char** environ;

namespace sdslam {

namespace fs = std::filesystem;

namespace {

Status ConfigError(const std::string& file, const std::string& key, const std::string& what) {
  return Status::Error(file + ": " + key + ": " + what);
}

// A scalar as text, or a sequence of scalars joined by commas (list options).
bool ValueText(const YAML::Node& n, std::string* text) {
  if (n.IsScalar()) {
    *text = n.Scalar();
    return true;
  }
  if (!n.IsSequence()) return false;
  text->clear();
  for (size_t i = 0; i < n.size(); ++i) {
    if (!n[i].IsScalar()) return false;
    if (i) text->push_back(',');
    text->append(n[i].Scalar());
  }
  return true;
}

// A `system.*` override must name a field of the system's options and hold a value of its
// type: checked when the config is read, not when a cell's run fails on it.
Status CheckSystemOverride(const std::string& file, const std::string& key, const std::string& path,
                           const std::string& value) {
  if (path.rfind("system.", 0) != 0) return Status::Ok();
  SystemOptions scratch;
  OptionTable t;
  AddFields(&t, "system", &scratch);
  if (Status s = t.Set(path, value); !s.ok())
    return ConfigError(file, key + "." + path, s.message());
  return Status::Ok();
}

Status ReadOverrides(const YAML::Node& n, const std::string& file, const std::string& key,
                     Overrides* out) {
  if (!n) return Status::Ok();
  if (!n.IsMap()) return ConfigError(file, key, "expected a map of option paths to values");
  for (const auto& kv : n) {
    const std::string path = kv.first.as<std::string>();
    std::string text;
    if (!ValueText(kv.second, &text))
      return ConfigError(file, key + "." + path, "expected a value or a list of values");
    if (Status s = CheckSystemOverride(file, key, path, text); !s.ok()) return s;
    out->emplace_back(path, text);
  }
  return Status::Ok();
}

template <typename T>
Status ReadList(const YAML::Node& root, const char* key, const std::string& file,
                std::vector<T>* out) {
  const YAML::Node n = root[key];
  if (!n) return Status::Ok();
  std::vector<T> v;
  try {
    if (n.IsScalar()) {
      v.push_back(n.as<T>());
    } else if (n.IsSequence()) {
      for (const auto& e : n) v.push_back(e.as<T>());
    } else {
      return ConfigError(file, key, "expected a value or a list");
    }
  } catch (const YAML::Exception&) {
    return ConfigError(file, key, "a value of the wrong type");
  }
  if (v.empty()) return ConfigError(file, key, "empty list");
  *out = std::move(v);
  return Status::Ok();
}

bool IsRunPath(const std::string& path) {
  return path.rfind("system.", 0) == 0 || path.rfind("input.", 0) == 0;
}

// Concatenation by appends (chains of `+` trip GCC 12's -Wrestrict, a false positive).
std::string Cat(std::initializer_list<std::string> parts) {
  std::string s;
  for (const std::string& p : parts) s.append(p);
  return s;
}

// A short stable hash (FNV-1a) for names of sequences with overrides.
std::string Hash8(const std::string& s) {
  uint32_t h = 2166136261u;
  for (unsigned char c : s) h = (h ^ c) * 16777619u;
  char buf[9];
  std::snprintf(buf, sizeof buf, "%08x", h);
  return buf;
}

// Runs args with stdout and stderr appended to `log`; returns the exit code, or 128 + the
// signal that ended it.
int Spawn(const std::vector<std::string>& args, const std::string& log) {
  const int pid = StartLogged(args, log);
  if (pid < 0) return 127;
  int status = 0;
  while (waitpid(pid, &status, 0) < 0)
    if (errno != EINTR) return 127;
  if (WIFEXITED(status)) return WEXITSTATUS(status);
  if (WIFSIGNALED(status)) return 128 + WTERMSIG(status);
  return 127;
}

// The row's cell columns.
nlohmann::ordered_json CellRow(const SweepConfig& c, const SweepCell& cell) {
  nlohmann::ordered_json row;
  row["cell"] = cell.index;
  row["name"] = cell.name;
  row["scene"] = cell.scene;
  row["level"] = cell.level;
  row["seed"] = cell.seed;
  row["variant"] = cell.variant->name;
  row["mode"] = cell.mode;
  row["frames"] = c.frames;
  row["width"] = c.width;
  row["height"] = c.height;
  return row;
}

// The last line of `path` that names a problem (what a failed command said).
std::string LastErrorLine(const std::string& path) {
  std::ifstream in(path);
  std::string line, last, error;
  while (std::getline(in, line)) {
    if (line.empty()) continue;
    last = line;
    if (line.find("sdslam ") == 0 || line.find("error") != std::string::npos ||
        line.find("rror:") != std::string::npos)
      error = line;
  }
  return error.empty() ? last : error;
}

std::string Quote(const std::vector<std::string>& args) {
  std::string s;
  for (const std::string& a : args) {
    if (!s.empty()) s += ' ';
    s += a.find_first_of(" '\"$") == std::string::npos ? a : "'" + a + "'";
  }
  return s;
}

// Holds an exclusive lock on a file while alive (the sequence being generated).
class FileLock {
 public:
  explicit FileLock(const std::string& path) {
    fd_ = ::open(path.c_str(), O_RDWR | O_CREAT, 0644);
    if (fd_ >= 0)
      while (flock(fd_, LOCK_EX) < 0 && errno == EINTR) {
      }
  }
  ~FileLock() {
    if (fd_ >= 0) ::close(fd_);
  }
  bool ok() const { return fd_ >= 0; }

 private:
  int fd_ = -1;
};

// Columns of a CSV file by header name; rows as text.
struct Csv {
  std::vector<std::string> header;
  std::vector<std::vector<std::string>> rows;
  int Column(const std::string& name) const {
    for (size_t i = 0; i < header.size(); ++i)
      if (header[i] == name) return static_cast<int>(i);
    return -1;
  }
};

std::vector<std::string> SplitCsvLine(const std::string& line) {
  std::vector<std::string> out;
  std::string cur;
  for (char c : line) {
    if (c == ',') {
      out.push_back(cur);
      cur.clear();
    } else if (c != '\r') {
      cur.push_back(c);
    }
  }
  out.push_back(cur);
  return out;
}

bool ReadCsv(const std::string& path, Csv* csv) {
  std::ifstream in(path);
  if (!in) return false;
  std::string line;
  while (std::getline(in, line)) {
    if (line.empty() || line[0] == '#') continue;
    if (csv->header.empty())
      csv->header = SplitCsvLine(line);
    else
      csv->rows.push_back(SplitCsvLine(line));
  }
  return !csv->header.empty();
}

double ToDouble(const std::string& s) {
  char* end = nullptr;
  const double v = std::strtod(s.c_str(), &end);
  return end && *end == '\0' && !s.empty() ? v : NAN;
}

// The per-frame figures of a finished run: latency over the tracked frames (after the first
// initialisation), mean matched and inlier fractions over frames with a local map, and the
// run's result block.
void AddRunFigures(const std::string& run_dir, nlohmann::ordered_json* row) {
  Csv frames, timing;
  if (ReadCsv(run_dir + "/frames.csv", &frames)) {
    const int st = frames.Column("state"), ms = frames.Column("ms_total");
    std::vector<double> t;
    for (const auto& r : frames.rows)
      if (st >= 0 && ms >= 0 && r.size() > static_cast<size_t>(std::max(st, ms)) &&
          r[st] != "NOT_INITIALIZED")
        t.push_back(ToDouble(r[ms]));
    (*row)["ms_per_frame_median"] = Percentile(t, 0.5);
    (*row)["ms_per_frame_p95"] = Percentile(t, 0.95);
  }
  if (ReadCsv(run_dir + "/timing.csv", &timing)) {
    const int lm = timing.Column("local_map"), mf = timing.Column("matched_fraction"),
              inf = timing.Column("inlier_fraction");
    double sm = 0, si = 0;
    int n = 0;
    for (const auto& r : timing.rows)
      if (lm >= 0 && mf >= 0 && inf >= 0 && r.size() > static_cast<size_t>(inf) &&
          ToDouble(r[lm]) > 0) {
        sm += ToDouble(r[mf]);
        si += ToDouble(r[inf]);
        ++n;
      }
    (*row)["matched_fraction_mean"] = n ? sm / n : NAN;
    (*row)["inlier_fraction_mean"] = n ? si / n : NAN;
  }
  try {
    const YAML::Node y = YAML::LoadFile(run_dir + "/run.yaml");
    for (const char* k :
         {"keyframes", "templates", "templates_nrsfm", "lost_frames", "reinitialisations",
          "relocalisations", "mapping_failed", "rigid_rescues", "step2_rescues"})
      if (y["result"][k]) (*row)[std::string("run_") + k] = y["result"][k].as<double>();
  } catch (const YAML::Exception&) {
  }
}

}  // namespace

double Percentile(std::vector<double> v, double q) {
  if (v.empty()) return NAN;
  std::sort(v.begin(), v.end());
  const double x = q * (v.size() - 1);
  const size_t i = static_cast<size_t>(std::floor(x));
  const size_t j = std::min(v.size() - 1, i + 1);
  return v[i] + (x - i) * (v[j] - v[i]);
}

std::string LevelText(int level) { return level < 0 ? "default" : std::to_string(level); }

namespace {
Status ReadSweepConfigUnguarded(const std::string& path, SweepConfig* c);
}  // namespace

// Any yaml-cpp conversion that the checks below did not foresee (a map where a name belongs,
// found by the fuzz suite) is an error naming the file, never an uncaught exception.
Status ReadSweepConfig(const std::string& path, SweepConfig* c) {
  try {
    return ReadSweepConfigUnguarded(path, c);
  } catch (const YAML::Exception& e) {
    return Status::Error(path + ":" + std::to_string(e.mark.line + 1) +
                         ": a value of the wrong kind (" + e.msg + ")");
  }
}

namespace {
Status ReadSweepConfigUnguarded(const std::string& path, SweepConfig* c) {
  *c = SweepConfig();
  std::ifstream in(path);
  if (!in) return Status::Error(path + ": cannot read the sweep config");
  std::stringstream ss;
  ss << in.rdbuf();
  c->file = path;
  c->text = ss.str();
  YAML::Node root;
  try {
    root = YAML::Load(c->text);
  } catch (const YAML::Exception& e) {
    return Status::Error(path + ": not valid YAML: " + e.what());
  }
  if (!root.IsMap()) return Status::Error(path + ": expected a map (name, scenes, levels, ...)");
  if (Status s = RefuseRepeatedKeys(root, path); !s.ok()) return s;
  static const std::set<std::string> kKeys = {
      "name",  "frames",   "width",    "height", "scenes", "levels",     "modes",
      "seeds", "variants", "simulate", "run",    "slurm",  "description"};
  for (const auto& kv : root) {
    // A key that is not a scalar ("[a]: 1") cannot be converted: an error, not an exception.
    if (!kv.first.IsScalar())
      return Status::Error(path + ":" + std::to_string(kv.first.Mark().line + 1) +
                           ": a key must be a name, not a list or a map");
    if (!kKeys.count(kv.first.Scalar()))
      return ConfigError(path, kv.first.Scalar(),
                         "unknown key (name, frames, width, height, scenes, levels, modes, "
                         "seeds, variants, simulate, run, slurm, description)");
  }
  try {
    c->name = root["name"] ? root["name"].as<std::string>() : fs::path(path).stem().string();
    if (root["frames"]) c->frames = root["frames"].as<int>();
    if (root["width"]) c->width = root["width"].as<int>();
    if (root["height"]) c->height = root["height"].as<int>();
  } catch (const YAML::Exception&) {
    return ConfigError(path, "name/frames/width/height", "a value of the wrong type");
  }
  if (c->frames < 1) return ConfigError(path, "frames", "must be >= 1");
  if (c->width < 16 || c->height < 16) return ConfigError(path, "width/height", "must be >= 16");
  if (Status s = ReadList(root, "scenes", path, &c->scenes); !s.ok()) return s;
  if (c->scenes.empty()) return ConfigError(path, "scenes", "missing: at least one scene");
  if (Status s = ReadList(root, "levels", path, &c->levels); !s.ok()) return s;
  if (Status s = ReadList(root, "modes", path, &c->modes); !s.ok()) return s;
  for (const std::string& m : c->modes)
    if (m != "sd" && m != "defslam")
      return ConfigError(path, "modes", "'" + m + "' is not sd or defslam");
  if (Status s = ReadList(root, "seeds", path, &c->seeds); !s.ok()) return s;
  if (Status s = ReadOverrides(root["simulate"], path, "simulate", &c->simulate); !s.ok()) return s;
  if (Status s = ReadOverrides(root["run"], path, "run", &c->run); !s.ok()) return s;
  for (const auto& [k, v] : c->simulate)
    if (IsRunPath(k)) return ConfigError(path, "simulate." + k, "a run option: put it in run:");
  for (const auto& [k, v] : c->run)
    if (!IsRunPath(k))
      return ConfigError(path, "run." + k, "run options start with system. or input.");
  if (const YAML::Node v = root["variants"]) {
    if (!v.IsSequence() || v.size() == 0)
      return ConfigError(path, "variants", "expected a list of {name, set}");
    c->variants.clear();
    std::set<std::string> names;
    for (size_t i = 0; i < v.size(); ++i) {
      const std::string key = "variants[" + std::to_string(i) + "]";
      if (!v[i].IsMap() || !v[i]["name"])
        return ConfigError(path, key, "expected a map with a name");
      SweepVariant var;
      var.name = v[i]["name"].as<std::string>();
      if (var.name.empty() || var.name.find_first_of("/ \t,") != std::string::npos)
        return ConfigError(path, key + ".name", "a name without spaces, commas or slashes");
      if (!names.insert(var.name).second)
        return ConfigError(path, key + ".name", "'" + var.name + "' twice");
      if (Status s = ReadOverrides(v[i]["set"], path, key + ".set", &var.set); !s.ok()) return s;
      for (const auto& kv : v[i])
        if (const std::string k = kv.first.as<std::string>();
            k != "name" && k != "set" && k != "scenes")
          return ConfigError(path, key + "." + k, "unknown key (name, set, scenes)");
      if (Status s = ReadList(v[i], "scenes", path, &var.scenes); !s.ok()) return s;
      c->variants.push_back(std::move(var));
    }
  }
  if (const YAML::Node s = root["slurm"]) {
    if (!s.IsMap()) return ConfigError(path, "slurm", "expected a map");
    try {
      if (s["partition"]) c->slurm.partition = s["partition"].as<std::string>();
      if (s["time"]) c->slurm.time = s["time"].as<std::string>();
      if (s["mem"]) c->slurm.mem = s["mem"].as<std::string>();
      if (s["cpus"]) c->slurm.cpus = s["cpus"].as<int>();
      if (s["max_parallel"]) c->slurm.max_parallel = s["max_parallel"].as<int>();
    } catch (const YAML::Exception&) {
      return ConfigError(path, "slurm", "a value of the wrong type");
    }
  }
  return Status::Ok();
}

}  // namespace

std::vector<SweepCell> ExpandGrid(const SweepConfig& c) {
  std::vector<SweepCell> cells;
  for (const std::string& scene : c.scenes)
    for (int level : c.levels)
      for (unsigned long long seed : c.seeds)
        for (const SweepVariant& v : c.variants)
          for (const std::string& mode : c.modes) {
            if (!v.scenes.empty() &&
                std::find(v.scenes.begin(), v.scenes.end(), scene) == v.scenes.end())
              continue;
            SweepCell cell;
            cell.index = static_cast<int>(cells.size());
            cell.scene = scene;
            cell.level = level;
            cell.seed = seed;
            cell.mode = mode;
            cell.variant = &v;
            cell.simulate_args = c.simulate;
            cell.run_args = c.run;
            for (const auto& kv : v.set)
              (IsRunPath(kv.first) ? cell.run_args : cell.simulate_args).push_back(kv);
            const std::string stem =
                Cat({scene, "_l", LevelText(level), "_s", std::to_string(seed)});
            cell.name = Cat({stem, "_", v.name, "_", mode});
            std::string extra;
            for (const auto& [k, val] : cell.simulate_args) extra.append(Cat({k, "=", val, ";"}));
            cell.sequence = Cat({stem, "_", std::to_string(c.frames), "f_", std::to_string(c.width),
                                 "x", std::to_string(c.height)});
            if (!extra.empty()) cell.sequence.append(Cat({"_", Hash8(extra)}));
            cells.push_back(std::move(cell));
          }
  return cells;
}

std::string CellDir(const std::string& out, const SweepCell& cell) {
  return out + "/cells/" + cell.name;
}
std::string RowPath(const std::string& out, const SweepCell& cell) {
  return CellDir(out, cell) + "/row.json";
}
std::string SequenceDir(const std::string& out, const SweepCell& cell) {
  return out + "/sequences/" + cell.sequence;
}

int StartLogged(const std::vector<std::string>& args, const std::string& log) {
  std::vector<char*> argv;
  for (const std::string& a : args) argv.push_back(const_cast<char*>(a.c_str()));
  argv.push_back(nullptr);
  posix_spawn_file_actions_t fa;
  posix_spawn_file_actions_init(&fa);
  posix_spawn_file_actions_addopen(&fa, 1, log.c_str(), O_WRONLY | O_CREAT | O_APPEND, 0644);
  posix_spawn_file_actions_adddup2(&fa, 1, 2);
  pid_t pid = 0;
  const int rc = posix_spawn(&pid, argv[0], &fa, nullptr, argv.data(), environ);
  posix_spawn_file_actions_destroy(&fa);
  return rc == 0 ? pid : -1;
}

Status WriteFailedRow(const SweepConfig& c, const SweepCell& cell, const std::string& out,
                      const std::string& error) {
  nlohmann::ordered_json row = CellRow(c, cell);
  row["status"] = "failed";
  row["error"] = error;
  return WriteFileAtomic(RowPath(out, cell), row.dump(1) + "\n");
}

Status RunCell(const std::string& exe, const SweepConfig& c, const SweepCell& cell,
               const std::string& out, bool quiet, bool cores_shared) {
  const auto t0 = std::chrono::steady_clock::now();
  const std::string dir = CellDir(out, cell), seq = SequenceDir(out, cell);
  std::error_code ec;
  fs::create_directories(dir, ec);
  fs::create_directories(out + "/sequences", ec);
  if (ec) return Status::Error(dir + ": cannot create: " + ec.message());
  const std::string log = dir + "/cell.log";
  {
    std::ofstream l(log, std::ios::app);
    l << "== cell " << cell.index << " " << cell.name << " start\n";
  }
  nlohmann::ordered_json row = CellRow(c, cell);
  std::string error;
  auto step = [&](const std::string& what, const std::vector<std::string>& args) {
    if (!error.empty()) return;
    {
      std::ofstream l(log, std::ios::app);
      l << "$ " << Quote(args) << "\n";
    }
    const int code = Spawn(args, log);
    if (code != 0)
      error = what + " failed (exit " + std::to_string(code) + "): " + LastErrorLine(log);
  };
  {
    // Generated once per sequence: the first cell to need it holds the lock while it writes.
    // (Not "<seq>.lock": that is simulate's own lock on its output folder.)
    FileLock lock(seq + ".generate-lock");
    if (!lock.ok()) error = seq + ".generate-lock: cannot open";
    if (error.empty() && !fs::exists(seq + "/sequence.yaml")) {
      std::vector<std::string> a = {exe,        "simulate",
                                    "--scene",  cell.scene,
                                    "--seed",   std::to_string(cell.seed),
                                    "--frames", std::to_string(c.frames),
                                    "--width",  std::to_string(c.width),
                                    "--height", std::to_string(c.height),
                                    "--out",    seq,
                                    "--quiet"};
      if (cell.level >= 0) {
        a.push_back("--level");
        a.push_back(std::to_string(cell.level));
      }
      for (const auto& [k, v] : cell.simulate_args) {
        a.push_back("--set");
        a.push_back(k + "=" + v);
      }
      step("simulate", a);
    }
  }
  const std::string run = dir + "/run";
  std::vector<std::string> a = {exe,       "run",   "--sequence", seq,      "--mode",
                                cell.mode, "--out", run,          "--quiet"};
  if (cores_shared) {  // first: the cell's own --set comes after it and wins
    a.push_back("--set");
    a.push_back("system.sft.speculative_attempts=false");
  }
  for (const auto& [k, v] : cell.run_args) {
    a.push_back("--set");
    a.push_back(k + "=" + v);
  }
  step("run", a);
  // --allow-empty: a run that evaluates no frame is a result of the cell (null scores, its
  // tracked_fraction), not a failure of the sweep.
  step("evaluate", {exe, "evaluate", "--run", run, "--sequence", seq, "--quiet", "--allow-empty"});
  if (error.empty()) {
    try {
      std::ifstream m(run + "/metrics.json");
      const nlohmann::json metrics = nlohmann::json::parse(m);
      for (const auto& [k, v] : metrics.items())
        if (v.is_number() || v.is_null()) row[k] = v;
      AddRunFigures(run, &row);
    } catch (const std::exception& e) {
      error = run + "/metrics.json: " + e.what();
    }
  }
  // A cell whose run could not be evaluated at all (it never initialised, or never kept enough
  // points) is not an ok seed with a missing score: the summary must not take the median of
  // the other seeds as if it were all of them.
  std::string status = error.empty() ? "ok" : "failed";
  if (error.empty() && row.contains("frames_evaluated") && row["frames_evaluated"].is_number() &&
      row["frames_evaluated"].get<double>() == 0) {
    status = "not_evaluated";
    error = "no frame could be evaluated (the run never initialised or kept too few points)";
  }
  row["status"] = status;
  row["error"] = error;
  row["seconds"] = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  const Status st = WriteFileAtomic(RowPath(out, cell), row.dump(1) + "\n");
  if (!st.ok()) return st;
  if (!quiet)
    std::printf("cell %d %s: %s\n", cell.index, cell.name.c_str(),
                error.empty() ? "ok" : error.c_str());
  return status == "failed" ? Status::Error(error) : Status::Ok();
}

}  // namespace sdslam
