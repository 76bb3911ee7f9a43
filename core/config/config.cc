#include "core/config/config.h"

#include <google/protobuf/io/tokenizer.h>
#include <google/protobuf/text_format.h>

#include <algorithm>
#include <cctype>
#include <sstream>
#include <vector>

#include "core/config/validate.h"
#include "core/file_io.h"

namespace pse::config {
namespace {

using google::protobuf::FieldDescriptor;
using google::protobuf::Message;
using google::protobuf::Reflection;
using google::protobuf::TextFormat;

std::string FormatWhere(const std::string& file, int line) {
  return line > 0 ? file + ":" + std::to_string(line) : file;
}

std::vector<std::string> Lines(std::string_view text) {
  std::vector<std::string> lines;
  std::istringstream in{std::string(text)};
  for (std::string line; std::getline(in, line);) lines.push_back(line);
  return lines;
}

// The field name written at the start of a text-format line ("  level: -1" -> "level").
std::string FieldNameOnLine(const std::vector<std::string>& lines, int line_index) {
  if (line_index < 0 || line_index >= static_cast<int>(lines.size())) return "";
  const std::string& line = lines[line_index];
  size_t begin = line.find_first_not_of(" \t");
  if (begin == std::string::npos) return "";
  size_t end = begin;
  while (end < line.size() && (std::isalnum(static_cast<unsigned char>(line[end])) || line[end] == '_')) ++end;
  return line.substr(begin, end - begin);
}

// The field a protobuf parse error names ('... for field "task".', '... no field named "x".').
std::string FieldNamedInMessage(const std::string& message) {
  for (const char* marker : {"for field \"", "field named \""}) {
    const size_t at = message.find(marker);
    if (at == std::string::npos) continue;
    const size_t begin = at + std::string(marker).size();
    const size_t end = message.find('"', begin);
    if (end != std::string::npos) return message.substr(begin, end - begin);
  }
  return "";
}

// Where a parse error is: protobuf sometimes reports the token after the bad
// value, so when the message names a field, walk back to the line that sets it.
void LocateParseError(std::string_view text, const std::string& message, int* line_index,
                      std::string* field) {
  const std::vector<std::string> lines = Lines(text);
  *field = FieldNamedInMessage(message);
  if (field->empty()) {
    *field = FieldNameOnLine(lines, *line_index);
    return;
  }
  for (int i = std::min(*line_index, static_cast<int>(lines.size()) - 1); i >= 0; --i) {
    if (FieldNameOnLine(lines, i) == *field) {
      *line_index = i;
      return;
    }
  }
}

// Keeps the first parse error with its position.
class FirstErrorCollector : public google::protobuf::io::ErrorCollector {
 public:
  void AddError(int line, google::protobuf::io::ColumnNumber column, const std::string& message) override {
    if (has_error_) return;
    has_error_ = true;
    line_ = line;
    column_ = column;
    message_ = message;
  }
  void AddWarning(int, google::protobuf::io::ColumnNumber, const std::string&) override {}

  bool has_error() const { return has_error_; }
  int line() const { return line_; }  // 0-based.
  int column() const { return column_; }
  const std::string& message() const { return message_; }

 private:
  bool has_error_ = false;
  int line_ = 0;
  int column_ = 0;
  std::string message_;
};

void FillDefaults(Message* msg) {
  const Reflection* r = msg->GetReflection();
  const auto* descriptor = msg->GetDescriptor();
  for (int i = 0; i < descriptor->field_count(); ++i) {
    const FieldDescriptor* field = descriptor->field(i);
    if (field->is_repeated()) continue;
    if (field->cpp_type() == FieldDescriptor::CPPTYPE_MESSAGE) {
      // A block whose presence switches a feature on stays absent when absent.
      const bool switches_on = field->message_type() == proto::BusSecurityConfig::descriptor();
      if (!(switches_on && !r->HasField(*msg, field))) FillDefaults(r->MutableMessage(msg, field));
      continue;
    }
    if (r->HasField(*msg, field)) continue;
    switch (field->cpp_type()) {
      case FieldDescriptor::CPPTYPE_DOUBLE: r->SetDouble(msg, field, field->default_value_double()); break;
      case FieldDescriptor::CPPTYPE_FLOAT: r->SetFloat(msg, field, field->default_value_float()); break;
      case FieldDescriptor::CPPTYPE_INT32: r->SetInt32(msg, field, field->default_value_int32()); break;
      case FieldDescriptor::CPPTYPE_INT64: r->SetInt64(msg, field, field->default_value_int64()); break;
      case FieldDescriptor::CPPTYPE_UINT32: r->SetUInt32(msg, field, field->default_value_uint32()); break;
      case FieldDescriptor::CPPTYPE_UINT64: r->SetUInt64(msg, field, field->default_value_uint64()); break;
      case FieldDescriptor::CPPTYPE_BOOL: r->SetBool(msg, field, field->default_value_bool()); break;
      case FieldDescriptor::CPPTYPE_ENUM: r->SetEnum(msg, field, field->default_value_enum()); break;
      case FieldDescriptor::CPPTYPE_STRING: r->SetString(msg, field, field->default_value_string()); break;
      case FieldDescriptor::CPPTYPE_MESSAGE: break;
    }
  }
}

}  // namespace

ConfigError::ConfigError(std::string file, int line, std::string field, const std::string& what)
    : Error(FormatWhere(file, line) + ": " +
            (field.empty() ? "" : "field '" + field + "'" + (what.rfind(":", 0) == 0 ? "" : " ")) + what),
      file_(std::move(file)),
      line_(line),
      field_(std::move(field)) {}

proto::ExperimentConfig ParseConfig(std::string_view text, std::string_view filename) {
  const std::string file(filename);
  proto::ExperimentConfig config;
  TextFormat::ParseInfoTree tree;
  FirstErrorCollector errors;
  TextFormat::Parser parser;
  parser.RecordErrorsTo(&errors);
  parser.WriteLocationsTo(&tree);
  if (!parser.ParseFromString(std::string(text), &config) || errors.has_error()) {
    const std::string message = errors.has_error() ? errors.message() : "cannot parse";
    int line = errors.has_error() ? errors.line() : 0;
    std::string field;
    LocateParseError(text, message, &line, &field);
    throw ConfigError(file, line + 1, field, (field.empty() ? "" : ": ") + message);
  }
  ValidateConfig(config, tree, file);
  return config;
}

proto::ExperimentConfig LoadConfig(const std::string& path) {
  const std::optional<std::string> text = ReadWholeFile(path);
  if (!text) throw ConfigError(path, 0, "", "cannot open the config file");
  return ParseConfig(*text, path);
}

proto::ExperimentConfig DefaultConfig() {
  proto::ExperimentConfig config;
  FillDefaults(&config);
  return config;
}

std::string EffectiveConfigText(const proto::ExperimentConfig& config) {
  proto::ExperimentConfig full = config;
  FillDefaults(&full);
  std::string text;
  TextFormat::PrintToString(full, &text);
  return text;
}

void CheckServicesCanRun(const proto::ExperimentConfig& config) {
  if (config.algorithm() == proto::MAPPO && config.mappo().network() != proto::MLP) {
    throw Error("the " + proto::Network_Name(config.mappo().network()) +
                " network trains with `pse train` (and `pse experiment`) only: actors and robots run the Eigen MLP "
                "path, which has no convolutions or message passing; set mappo.network: MLP to run the services");
  }
}

std::string LearnerGroupRefusal(const proto::ExperimentConfig& config, int64_t learners) {
  if (learners <= 1) return "";
  if (config.algorithm() != proto::MAPPO) return "more than one learner trains MAPPO only (QMIX and MADDPG run one learner)";
  if (config.mappo().batch() == proto::MappoConfig::FRESH) {
    return "more than one learner needs mappo.batch: FIXED (with FRESH each rank takes whatever chunks are queued, "
           "and the ranks' batches must match in size)";
  }
  return "";
}

}  // namespace pse::config
