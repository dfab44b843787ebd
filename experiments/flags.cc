#include "experiments/flags.h"

#include <cstdio>
#include <sstream>

#include "core/io/text_io.h"

namespace sdslam {

void FlagSet::String(const std::string& name, std::string* v, const std::string& help) {
  flags_.push_back({name, help, v->empty() ? "\"\"" : *v, "TEXT", false, false, false,
                    [v](const std::string& s) {
                      *v = s;
                      return true;
                    }});
}
void FlagSet::Int(const std::string& name, int* v, const std::string& help) {
  flags_.push_back(
      {name, help, std::to_string(*v), "N", false, false, false, [v](const std::string& s) {
         long x;
         if (!ParseInt(s, &x) || x < -2147483647L || x > 2147483647L) return false;
         *v = static_cast<int>(x);
         return true;
       }});
}
void FlagSet::Uint64(const std::string& name, uint64_t* v, const std::string& help) {
  flags_.push_back(
      {name, help, std::to_string(*v), "N", false, false, false, [v](const std::string& s) {
         long x;
         if (!ParseInt(s, &x) || x < 0) return false;
         *v = static_cast<uint64_t>(x);
         return true;
       }});
}
void FlagSet::Double(const std::string& name, double* v, const std::string& help) {
  flags_.push_back(
      {name, help, FormatDouble(*v, 6), "X", false, false, false, [v](const std::string& s) {
         double x;
         if (!ParseDouble(s, &x)) return false;
         *v = x;
         return true;
       }});
}
void FlagSet::Bool(const std::string& name, bool* v, const std::string& help) {
  flags_.push_back(
      {name, help, *v ? "true" : "false", "", true, false, false, [v](const std::string& s) {
         if (s == "true" || s == "1" || s == "yes") {
           *v = true;
           return true;
         }
         if (s == "false" || s == "0" || s == "no") {
           *v = false;
           return true;
         }
         return false;
       }});
}
void FlagSet::Require(const std::string& name) {
  if (Flag* f = Find(name)) f->required = true;
}

FlagSet::Flag* FlagSet::Find(const std::string& name) {
  for (auto& f : flags_)
    if (f.name == name) return &f;
  return nullptr;
}

bool FlagSet::was_set(const std::string& name) const {
  for (const auto& f : flags_)
    if (f.name == name) return f.set;
  return false;
}

Status FlagSet::Parse(int argc, char** argv, int first) {
  for (int i = first; i < argc; ++i) {
    std::string arg = argv[i];
    if (arg == "--help" || arg == "-h") {
      help_ = true;
      return Status::Ok();
    }
    if (arg.rfind("--", 0) != 0)
      return Status::Error("unexpected argument '" + arg + "' (options start with --; see --help)");
    std::string name = arg.substr(2), value;
    bool has_value = false;
    if (const size_t eq = name.find('='); eq != std::string::npos) {
      value = name.substr(eq + 1);
      name = name.substr(0, eq);
      has_value = true;
    }
    Flag* f = Find(name);
    if (!f) return Status::Error("unknown option --" + name + " (see --help)");
    if (!has_value) {
      if (f->is_bool) {
        value = "true";
      } else {
        if (i + 1 >= argc) return Status::Error("option --" + name + " needs a value");
        value = argv[++i];
      }
    }
    if (!f->assign(value))
      return Status::Error("option --" + name + ": invalid value '" + value + "'");
    f->set = true;
  }
  for (const auto& f : flags_)
    if (f.required && !f.set)
      return Status::Error("missing required option --" + f.name + " (see --help)");
  return Status::Ok();
}

std::string FlagSet::Help() const {
  std::ostringstream s;
  s << "usage: " << usage_ << "\n\n" << summary_ << "\n\noptions:\n";
  for (const auto& f : flags_) {
    std::string left = "  --" + f.name + (f.kind.empty() ? "" : " " + f.kind);
    if (left.size() < 26)
      left += std::string(26 - left.size(), ' ');
    else
      left += "\n" + std::string(26, ' ');
    s << left << f.help << (f.required ? " (required)" : " (default: " + f.default_text + ")")
      << "\n";
  }
  s << "  --help                  print this help\n";
  return s.str();
}

int ParseCommandLine(FlagSet* flags, int argc, char** argv, const std::string& command) {
  const Status parsed = flags->Parse(argc, argv, 1);
  if (flags->help_requested()) {
    std::printf("%s", flags->Help().c_str());
    return 0;
  }
  if (!parsed.ok()) return ReportError(command, parsed.message(), 2);
  return -1;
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
