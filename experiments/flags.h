// FlagSet: the command line of one subcommand. Every option has a default and a help line;
// `--help` prints them all. Accepts "--name value" and "--name=value".
#pragma once

#include <cstdint>
#include <functional>
#include <string>
#include <vector>

#include "core/status.h"

namespace sdslam {

class FlagSet {
 public:
  FlagSet(std::string usage, std::string summary)
      : usage_(std::move(usage)), summary_(std::move(summary)) {}
  void String(const std::string& name, std::string* value, const std::string& help);
  void Int(const std::string& name, int* value, const std::string& help);
  void Uint64(const std::string& name, uint64_t* value, const std::string& help);
  void Double(const std::string& name, double* value, const std::string& help);
  // A switch: "--name" sets it to true ("--name=false" also accepted).
  void Bool(const std::string& name, bool* value, const std::string& help);
  // Marks an option as required (no default).
  void Require(const std::string& name);

  // Parses argv[first..argc). Unknown options, missing values and malformed numbers are errors.
  Status Parse(int argc, char** argv, int first);
  bool help_requested() const { return help_; }
  bool was_set(const std::string& name) const;
  std::string Help() const;

 private:
  struct Flag {
    std::string name, help, default_text, kind;
    bool is_bool = false, required = false, set = false;
    std::function<bool(const std::string&)> assign;
  };
  Flag* Find(const std::string& name);
  std::string usage_, summary_;
  std::vector<Flag> flags_;
  bool help_ = false;
};

// The usual handling of a subcommand's command line: parses, prints the help or the error.
// Returns -1 to go on, else the exit code (0 after --help, 2 on a usage error).
int ParseCommandLine(FlagSet* flags, int argc, char** argv, const std::string& command);
// Prints "sdslam COMMAND: message" to stderr and returns `code`.
int ReportError(const std::string& command, const std::string& message, int code);

// The exact command line, quoted for a shell, for run.yaml and reports.
std::string JoinCommandLine(int argc, char** argv);

}  // namespace sdslam
