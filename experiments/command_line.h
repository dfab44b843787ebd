// The command line of one subcommand, parsed by CLI11: flags are bound to fields of an
// OptionTable (experiments/option_table.h) or to plain variables (the output folder, --quiet).
// `--config FILE` (every command) reads a YAML map of the table's fields first, so that flags
// given with it override it; a file with a `config:` map (a run's run.yaml) is read from that
// map. `--help` lists every flag with its default.
#pragma once

#include <functional>
#include <memory>
#include <string>
#include <utility>
#include <vector>

#include "experiments/option_table.h"

namespace CLI {
class App;
}

namespace sdslam {

class CommandLine {
 public:
  // `usage` is the synopsis line, `summary` what the command does.
  CommandLine(std::string command, const std::string& usage, const std::string& summary);
  ~CommandLine();
  CommandLine(const CommandLine&) = delete;
  CommandLine& operator=(const CommandLine&) = delete;

  OptionTable& table() { return table_; }
  const std::string& command() const { return command_; }

  // A new field of the table at `path` and its flag, in one call.
  void String(const std::string& flag, const std::string& path, std::string* v,
              const std::string& help);
  void Int(const std::string& flag, const std::string& path, int* v, const std::string& help);
  void Uint64(const std::string& flag, const std::string& path, uint64_t* v,
              const std::string& help);
  void Double(const std::string& flag, const std::string& path, double* v, const std::string& help);
  // ... a boolean field set true by the switch `--flag`.
  void Bool(const std::string& flag, const std::string& path, bool* v, const std::string& help);

  // `--flag VALUE` sets the table's field at `path` (help: the field's, unless given here).
  void Flag(const std::string& flag, const std::string& path, const std::string& help = "");
  // `--flag NAME` sets the field at `path` to the text `choices` gives NAME (`--init plane`
  // sets mapping.initial_plane to true).
  void Choice(const std::string& flag, const std::string& path,
              std::vector<std::pair<std::string, std::string>> choices, const std::string& help);
  // `--flag VALUE` handed to `apply`, which sets fields itself (a flag for part of a field:
  // `--w-camera-rot` sets three weights of sft.camera_prior); `paths` name those fields.
  void Custom(const std::string& flag, const std::vector<std::string>& paths,
              std::function<Status(const std::string&)> apply, const std::string& help,
              const std::string& default_text);
  // `--flag` (no value) sets each listed field to its text.
  void Switch(const std::string& flag, std::vector<std::pair<std::string, std::string>> sets,
              const std::string& help);
  // Flags that are not options of the run (the output folder, --quiet).
  void Plain(const std::string& flag, std::string* value, const std::string& help);
  void Plain(const std::string& flag, int* value, const std::string& help);
  void Plain(const std::string& flag, std::vector<std::string>* values, const std::string& help);
  void PlainSwitch(const std::string& flag, bool* value, const std::string& help);
  // A flag that must be given (on the command line or, for a table field, by --config).
  void Require(const std::string& flag);

  // Parses argv[0..argc) (argv[0] is the command's name). Returns -1 to go on, else the exit
  // code after printing: 0 after --help, 2 after a usage error.
  int Parse(int argc, char** argv);
  // Whether the flag was given on the command line.
  bool given(const std::string& flag) const;
  // The config file read, or "".
  const std::string& config_file() const { return config_file_; }
  // An options check's message (it names fields relative to the options struct checked,
  // `step2.max_px must be > 0`, whose table paths start with `prefix`, `system.`), with the
  // flags that set those fields added: "... (--local-map-max-px)".
  std::string Explain(const std::string& why, const std::string& prefix = "") const;

 private:
  struct Binding {
    std::string flag, path;
  };
  std::string command_;
  OptionTable table_;
  std::unique_ptr<CLI::App> app_;
  std::vector<Binding> bindings_;
  std::vector<std::string> required_;
  std::string config_file_;
  std::vector<std::string> set_items_;  // --set PATH=VALUE, applied after the other flags
};

// Prints "sdslam COMMAND: message" to stderr and returns `code`.
int ReportError(const std::string& command, const std::string& message, int code);

// The exact command line, quoted for a shell, for run.yaml and reports.
std::string JoinCommandLine(int argc, char** argv);

}  // namespace sdslam
