// Command-line flags of one (sub)command: `--name value`, `--name=value`,
// `--flag` for booleans, positional arguments, and a generated --help.
//
// Flags are for process knobs (ports, paths, durations); experiment settings
// belong in the config file. Parse throws pse::Error naming the bad flag.
#pragma once

#include <cstdint>
#include <map>
#include <string>
#include <vector>

namespace pse {

class Flags {
 public:
  // `usage` is the synopsis line, e.g. "pse config check FILE".
  Flags(std::string usage, std::string summary);

  Flags& String(const std::string& name, const std::string& default_value, const std::string& help);
  Flags& Int(const std::string& name, int64_t default_value, const std::string& help);
  Flags& Double(const std::string& name, double default_value, const std::string& help);
  Flags& Bool(const std::string& name, const std::string& help);  // Defaults to false.

  // Parses `args` (no program name). Returns false if --help was given (the
  // usage has then been printed to stdout). Throws pse::Error on a bad flag.
  bool Parse(const std::vector<std::string>& args);

  std::string GetString(const std::string& name) const;
  int64_t GetInt(const std::string& name) const;
  double GetDouble(const std::string& name) const;
  bool GetBool(const std::string& name) const;
  bool WasSet(const std::string& name) const;
  const std::vector<std::string>& positional() const { return positional_; }

  std::string Usage() const;

 private:
  enum class Kind { kString, kInt, kDouble, kBool };
  struct Spec {
    Kind kind;
    std::string value;
    std::string help;
    bool set = false;
  };
  Flags& Add(const std::string& name, Kind kind, std::string value, const std::string& help);
  const Spec& Find(const std::string& name) const;

  std::string usage_;
  std::string summary_;
  std::map<std::string, Spec> specs_;
  std::vector<std::string> order_;
  std::vector<std::string> positional_;
};

// The items of a comma-separated flag value ("0,4,8"), empty ones skipped.
std::vector<std::string> ListFlagItems(const std::string& value);

// The proto enum name a lower-case flag value stands for: "state_change" →
// "STATE_CHANGE" (pass it to the enum's _Parse).
std::string EnumFlagName(std::string value);

}  // namespace pse
