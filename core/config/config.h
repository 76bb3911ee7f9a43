// Loads and validates the experiment configuration (protobuf text format).
//
// Defaults are the [default = …] values in proto/config.proto; a file sets only
// what differs. Any problem — unknown field, wrong type, out-of-range value —
// throws ConfigError whose message names the file, the 1-based line and the
// field, e.g.
//   configs/navigation.pbtxt:7: field 'mappo.actor_lr' must be > 0, got -0.001
// Thread-safe (no shared state).
#pragma once

#include <string>
#include <string_view>

#include "core/error.h"
#include "proto/config.pb.h"

namespace pse::config {

class ConfigError : public Error {
 public:
  ConfigError(std::string file, int line, std::string field, const std::string& what);

  const std::string& file() const { return file_; }
  int line() const { return line_; }  // 1-based; 0 when the error has no line.
  const std::string& field() const { return field_; }  // Dotted path; may be empty.

 private:
  std::string file_;
  int line_;
  std::string field_;
};

// Reads, parses and validates `path`.
proto::ExperimentConfig LoadConfig(const std::string& path);

// Parses and validates `text`; `filename` is used in error messages only.
proto::ExperimentConfig ParseConfig(std::string_view text, std::string_view filename);

// Throws pse::Error if the distributed services cannot run `config`: the
// MPN / EQ-MPN networks train with `pse train` only (actors run the Eigen
// MLP path, which has no convolutions or messages between drones).
void CheckServicesCanRun(const proto::ExperimentConfig& config);

// Why `learners` data-parallel learner processes cannot train `config`, or ""
// if they can: more than one trains MAPPO only, and with mappo.batch FIXED
// (FRESH takes whatever is queued, and the ranks' batches must match in size).
std::string LearnerGroupRefusal(const proto::ExperimentConfig& config, int64_t learners);

// The built-in configuration: every field at its default.
proto::ExperimentConfig DefaultConfig();

// `config` in text format with every field shown, defaults included.
std::string EffectiveConfigText(const proto::ExperimentConfig& config);

}  // namespace pse::config
