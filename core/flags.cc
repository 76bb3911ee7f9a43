#include "core/flags.h"

#include <cctype>
#include <cstdio>
#include <cstdlib>
#include <sstream>

#include "core/error.h"

namespace pse {
namespace {

bool ParsesAs(const std::string& text, bool integer) {
  if (text.empty()) return false;
  char* end = nullptr;
  if (integer) {
    std::strtoll(text.c_str(), &end, 10);
  } else {
    std::strtod(text.c_str(), &end);
  }
  return end != nullptr && *end == '\0';
}

}  // namespace

Flags::Flags(std::string usage, std::string summary)
    : usage_(std::move(usage)), summary_(std::move(summary)) {}

Flags& Flags::Add(const std::string& name, Kind kind, std::string value, const std::string& help) {
  specs_[name] = Spec{kind, std::move(value), help};
  order_.push_back(name);
  return *this;
}

Flags& Flags::String(const std::string& name, const std::string& default_value,
                     const std::string& help) {
  return Add(name, Kind::kString, default_value, help);
}
Flags& Flags::Int(const std::string& name, int64_t default_value, const std::string& help) {
  return Add(name, Kind::kInt, std::to_string(default_value), help);
}
Flags& Flags::Double(const std::string& name, double default_value, const std::string& help) {
  std::ostringstream out;
  out << default_value;
  return Add(name, Kind::kDouble, out.str(), help);
}
Flags& Flags::Bool(const std::string& name, const std::string& help) {
  return Add(name, Kind::kBool, "false", help);
}

bool Flags::Parse(const std::vector<std::string>& args) {
  for (size_t i = 0; i < args.size(); ++i) {
    const std::string& arg = args[i];
    if (arg == "--help" || arg == "-h") {
      std::fputs(Usage().c_str(), stdout);
      return false;
    }
    if (arg.rfind("--", 0) != 0 || arg.size() == 2) {
      positional_.push_back(arg);
      continue;
    }
    std::string name = arg.substr(2);
    std::string value;
    bool has_value = false;
    if (const size_t eq = name.find('='); eq != std::string::npos) {
      value = name.substr(eq + 1);
      name = name.substr(0, eq);
      has_value = true;
    }
    auto it = specs_.find(name);
    if (it == specs_.end()) throw Error("unknown flag --" + name + " (see " + usage_ + " --help)");
    Spec& spec = it->second;
    if (spec.kind == Kind::kBool) {
      if (has_value && value != "true" && value != "false") {
        throw Error("flag --" + name + " takes true or false, got '" + value + "'");
      }
      spec.value = has_value ? value : "true";
    } else {
      if (!has_value) {
        if (i + 1 >= args.size()) throw Error("flag --" + name + " needs a value");
        value = args[++i];
      }
      if (spec.kind == Kind::kInt && !ParsesAs(value, true)) {
        throw Error("flag --" + name + " takes an integer, got '" + value + "'");
      }
      if (spec.kind == Kind::kDouble && !ParsesAs(value, false)) {
        throw Error("flag --" + name + " takes a number, got '" + value + "'");
      }
      spec.value = value;
    }
    spec.set = true;
  }
  return true;
}

const Flags::Spec& Flags::Find(const std::string& name) const {
  auto it = specs_.find(name);
  if (it == specs_.end()) throw Error("internal: flag --" + name + " was never declared");
  return it->second;
}

std::string Flags::GetString(const std::string& name) const { return Find(name).value; }
int64_t Flags::GetInt(const std::string& name) const { return std::strtoll(Find(name).value.c_str(), nullptr, 10); }
double Flags::GetDouble(const std::string& name) const { return std::strtod(Find(name).value.c_str(), nullptr); }
bool Flags::GetBool(const std::string& name) const { return Find(name).value == "true"; }
bool Flags::WasSet(const std::string& name) const { return Find(name).set; }

std::string Flags::Usage() const {
  std::ostringstream out;
  out << "usage: " << usage_ << "\n\n" << summary_ << "\n";
  if (!order_.empty()) out << "\nflags:\n";
  for (const auto& name : order_) {
    const Spec& spec = specs_.at(name);
    std::string left = "  --" + name + (spec.kind == Kind::kBool ? "" : " VALUE");
    if (left.size() < 28) left.resize(28, ' ');
    out << left << " " << spec.help;
    if (spec.kind != Kind::kBool && !spec.value.empty()) out << " (default: " << spec.value << ")";
    out << "\n";
  }
  std::string help = "  --help";
  help.resize(28, ' ');
  out << help << " show this help\n";
  return out.str();
}

std::vector<std::string> ListFlagItems(const std::string& value) {
  std::vector<std::string> items;
  std::istringstream in(value);
  for (std::string item; std::getline(in, item, ',');) {
    if (!item.empty()) items.push_back(item);
  }
  return items;
}

std::string EnumFlagName(std::string value) {
  for (char& c : value) c = static_cast<char>(std::toupper(static_cast<unsigned char>(c)));
  return value;
}

}  // namespace pse
