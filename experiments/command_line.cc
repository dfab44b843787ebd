#include "experiments/command_line.h"

#include <cstdio>
#include <cstring>

#include <yaml-cpp/yaml.h>
#include <CLI/CLI.hpp>

namespace sdslam {

namespace {

// CLI11 names an option by its long flag.
std::string Long(const std::string& flag) { return "--" + flag; }

}  // namespace

CommandLine::CommandLine(std::string command, const std::string& usage, const std::string& summary)
    : command_(std::move(command)), app_(std::make_unique<CLI::App>()) {
  app_->name("sdslam " + command_);
  app_->description("usage: " + usage + "\n\n" + summary);
  app_->option_defaults()->always_capture_default();
  app_->get_formatter()->column_width(34);
  app_->add_option("--config", config_file_,
                   "YAML of this command's options (a run's run.yaml, or a file of its `config:` "
                   "map); flags given with it override it");
  app_->add_option_function<std::vector<std::string>>(
          "--set",
          [this](const std::vector<std::string>& items) {
            for (const std::string& item : items) {
              if (item.find('=') == std::string::npos)
                throw CLI::ValidationError("--set", "expected PATH=VALUE, not '" + item + "'");
              if (!table_.Find(item.substr(0, item.find('='))))
                throw CLI::ValidationError(
                    "--set", "unknown option '" + item.substr(0, item.find('=')) + "'");
              set_items_.push_back(item);
            }
          },
          "set any option by its config path, PATH=VALUE (repeatable; `--help-options` lists "
          "them); applied after every other flag, so it overrides a switch that sets the same "
          "option")
      ->type_name("PATH=VALUE")
      ->allow_extra_args(false);
  app_->add_flag_callback(
      "--help-options",
      [this] {
        for (const OptionTable::Field& f : table_.fields())
          std::printf("  %-58s %-16s %s\n", (f.path + " = " + f.get()).c_str(), f.type.c_str(),
                      f.help.c_str());
        throw CLI::Success();
      },
      "list every option's config path, value, type and meaning, and exit");
}

CommandLine::~CommandLine() = default;

void CommandLine::String(const std::string& flag, const std::string& path, std::string* v,
                         const std::string& help) {
  table_.String(path, v, help);
  Flag(flag, path);
}

void CommandLine::Int(const std::string& flag, const std::string& path, int* v,
                      const std::string& help) {
  table_.Int(path, v, help);
  Flag(flag, path);
}

void CommandLine::Uint64(const std::string& flag, const std::string& path, uint64_t* v,
                         const std::string& help) {
  table_.Uint64(path, v, help);
  Flag(flag, path);
}

void CommandLine::Double(const std::string& flag, const std::string& path, double* v,
                         const std::string& help) {
  table_.Double(path, v, help);
  Flag(flag, path);
}

void CommandLine::Bool(const std::string& flag, const std::string& path, bool* v,
                       const std::string& help) {
  table_.Bool(path, v, help);
  Switch(flag, {{path, "true"}}, help);
}

void CommandLine::Flag(const std::string& flag, const std::string& path, const std::string& help) {
  const OptionTable::Field* f = table_.Find(path);
  if (!f) CheckFailed(__FILE__, __LINE__, "field exists", "flag --" + flag + ": no option " + path);
  bindings_.push_back({flag, path});
  CLI::Option* o = app_->add_option_function<std::string>(
      Long(flag),
      [this, flag, path](const std::string& text) {
        const Status st = table_.Set(path, text);
        if (!st.ok()) throw CLI::ValidationError(Long(flag), "invalid value: " + st.message());
      },
      (help.empty() ? f->help : help) + " [" + path + "]");
  o->default_str(f->get());
  o->type_name(f->list                                   ? "LIST"
               : f->type == "string"                     ? "TEXT"
               : f->type == "int" || f->type == "uint64" ? "INT"
               : f->type == "double"                     ? "NUM"
               : f->type == "bool"                       ? "BOOL"
                                                         : f->type);
}

void CommandLine::Choice(const std::string& flag, const std::string& path,
                         std::vector<std::pair<std::string, std::string>> choices,
                         const std::string& help) {
  const OptionTable::Field* f = table_.Find(path);
  if (!f) CheckFailed(__FILE__, __LINE__, "field exists", "flag --" + flag + ": no option " + path);
  bindings_.push_back({flag, path});
  std::string names, current;
  for (const auto& [name, text] : choices) {
    names += (names.empty() ? "" : "|") + name;
    if (text == f->get()) current = name;
  }
  CLI::Option* o = app_->add_option_function<std::string>(
      Long(flag),
      [this, flag, path, choices, names](const std::string& name) {
        for (const auto& [n, text] : choices)
          if (n == name) {
            const Status st = table_.Set(path, text);
            if (!st.ok()) throw CLI::ValidationError(Long(flag), st.message());
            return;
          }
        throw CLI::ValidationError(Long(flag), "'" + name + "' is not one of " + names);
      },
      help + " [" + path + "]");
  o->default_str(current);
  o->type_name(names);
}

void CommandLine::Custom(const std::string& flag, const std::vector<std::string>& paths,
                         std::function<Status(const std::string&)> apply, const std::string& help,
                         const std::string& default_text) {
  for (const std::string& path : paths) bindings_.push_back({flag, path});
  CLI::Option* o = app_->add_option_function<std::string>(
      Long(flag),
      [flag, apply](const std::string& text) {
        const Status st = apply(text);
        if (!st.ok()) throw CLI::ValidationError(Long(flag), st.message());
      },
      help);
  o->default_str(default_text);
}

void CommandLine::Switch(const std::string& flag,
                         std::vector<std::pair<std::string, std::string>> sets,
                         const std::string& help) {
  for (const auto& [path, text] : sets) {
    if (!table_.Find(path))
      CheckFailed(__FILE__, __LINE__, "field exists", "switch --" + flag + ": no option " + path);
    bindings_.push_back({flag, path});
  }
  app_->add_flag_function(
      Long(flag),
      [this, flag, sets](int64_t count) {
        if (count <= 0) return;  // --flag=false
        for (const auto& [path, text] : sets) {
          const Status st = table_.Set(path, text);
          if (!st.ok()) throw CLI::ValidationError(Long(flag), st.message());
        }
      },
      help);
}

void CommandLine::Plain(const std::string& flag, std::string* value, const std::string& help) {
  app_->add_option(Long(flag), *value, help);
}

void CommandLine::Plain(const std::string& flag, int* value, const std::string& help) {
  app_->add_option(Long(flag), *value, help);
}

void CommandLine::Plain(const std::string& flag, std::vector<std::string>* values,
                        const std::string& help) {
  app_->add_option(Long(flag), *values, help);
}

void CommandLine::PlainSwitch(const std::string& flag, bool* value, const std::string& help) {
  app_->add_flag(Long(flag), *value, help);
}

void CommandLine::Require(const std::string& flag) { required_.push_back(flag); }

bool CommandLine::given(const std::string& flag) const {
  const CLI::Option* o = app_->get_option_no_throw(Long(flag));
  return o && o->count() > 0;
}

int CommandLine::Parse(int argc, char** argv) {
  // --config first, so that the flags override what it sets.
  for (int i = 1; i < argc; ++i) {
    std::string file;
    if (!std::strcmp(argv[i], "--config") && i + 1 < argc)
      file = argv[i + 1];
    else if (!std::strncmp(argv[i], "--config=", 9))
      file = argv[i] + 9;
    else
      continue;
    YAML::Node doc;
    try {
      doc = YAML::LoadFile(file);
    } catch (const YAML::BadFile&) {
      return ReportError(command_, file + ": cannot read the config file", 2);
    } catch (const YAML::Exception& e) {
      return ReportError(command_,
                         file + ": line " + std::to_string(e.mark.line + 1) + ": " + e.msg, 2);
    }
    const YAML::Node map = doc.IsMap() && doc["config"] ? doc["config"] : doc;
    const Status st = table_.Read(map, file);
    if (!st.ok()) return ReportError(command_, st.message(), 2);
    break;
  }
  try {
    app_->parse(argc, argv);
  } catch (const CLI::CallForHelp&) {
    std::printf("%s", app_->help().c_str());
    return 0;
  } catch (const CLI::Success&) {
    return 0;
  } catch (const CLI::ParseError& e) {
    return ReportError(command_, std::string(e.what()) + " (see --help)", 2);
  }
  // `--set` last: CLI11 runs the callbacks in the order the options were declared, so a switch
  // (`--lasting-tracks`) would otherwise override a `--set` of one of its fields, silently.
  for (const std::string& item : set_items_) {
    const size_t eq = item.find('=');
    const Status st = table_.Set(item.substr(0, eq), item.substr(eq + 1));
    if (!st.ok()) return ReportError(command_, "--set: " + st.message() + " (see --help)", 2);
  }
  for (const std::string& flag : required_) {
    bool set = given(flag);
    // A table field may come from the config file: set when it is no longer empty.
    for (const Binding& b : bindings_)
      if (b.flag == flag && !config_file_.empty()) set = set || !table_.Find(b.path)->get().empty();
    if (!set)
      return ReportError(command_, "missing required option --" + flag + " (see --help)", 2);
  }
  return -1;
}

std::string CommandLine::Explain(const std::string& why, const std::string& prefix) const {
  std::string flags;
  for (const Binding& b : bindings_) {
    if (b.path.compare(0, prefix.size(), prefix) != 0) continue;
    const std::string rel = b.path.substr(prefix.size());
    const size_t at = why.find(rel);
    // The path as a whole word: not the prefix of a longer one.
    if (at == std::string::npos) continue;
    const size_t end = at + rel.size();
    if (end < why.size() &&
        (std::isalnum(static_cast<unsigned char>(why[end])) || why[end] == '_' || why[end] == '.'))
      continue;
    if (flags.find(Long(b.flag)) == std::string::npos)
      flags += (flags.empty() ? "" : ", ") + Long(b.flag);
  }
  return flags.empty() ? why : why + " (" + flags + ")";
}

int ReportError(const std::string& command, const std::string& message, int code) {
  std::fprintf(stderr, "sdslam %s: %s\n", command.c_str(), message.c_str());
  return code;
}

std::string JoinCommandLine(int argc, char** argv) {
  std::string out;
  for (int i = 0; i < argc; ++i) {
    std::string a = argv[i];
    if (i) out += ' ';
    if (a.find_first_of(" \t\"'$\\") != std::string::npos || a.empty()) {
      out += '\'';
      for (char c : a) out += c == '\'' ? std::string("'\\''") : std::string(1, c);
      out += '\'';
    } else {
      out += a;
    }
  }
  return out;
}

}  // namespace sdslam
