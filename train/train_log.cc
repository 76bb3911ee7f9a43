#include "train/train_log.h"

#include <chrono>
#include <cstdio>
#include <fstream>
#include <numeric>
#include <sstream>

#include "core/error.h"
#include "core/random_text.h"
#include "learner/checkpoint/checkpoint_files.h"
#include "sim/make_env.h"

namespace pse::train {

// What the trainers compose from the learners.
using learner::NewestCheckpoint;
using learner::ReadCheckpoint;

namespace {
constexpr size_t kReturnWindow = 100;
}  // namespace

void TruncateCsv(const std::string& csv, uint64_t iteration) {
  std::ifstream in(csv);
  std::ostringstream kept;
  std::string line;
  for (int n = 0; std::getline(in, line); ++n) {
    if (n == 0 || (!line.empty() && std::stoull(line.substr(0, line.find(','))) <= iteration)) kept << line << "\n";
  }
  in.close();
  std::ofstream(csv) << kept.str();
}

std::ofstream OpenRunCsv(const std::string& csv_path, const char* header, bool resume, uint64_t resumed_at) {
  if (resume) {
    TruncateCsv(csv_path, resumed_at);
  } else {
    std::ofstream(csv_path) << header << "\n";
  }
  std::ofstream csv(csv_path, std::ios::app);
  if (!csv) throw Error("train: cannot write " + csv_path);
  return csv;
}

proto::Checkpoint ReadResumeCheckpoint(const std::string& dir, std::string* path, std::mt19937_64* rng,
                                       uint64_t* env_steps, uint64_t* episodes, std::deque<double>* window) {
  *path = NewestCheckpoint(dir);
  if (path->empty()) throw Error("train: --resume: no checkpoint in " + dir);
  proto::Checkpoint c = ReadCheckpoint(*path);
  RestoreRandomState(c.trainer_rng_state(), "train: checkpoint " + *path, rng);
  *env_steps = c.env_steps();
  *episodes = c.episodes();
  window->assign(c.recent_returns().begin(), c.recent_returns().end());
  return c;
}

std::string FormatDuration(double s) {
  char buf[32];
  if (s >= 3600) {
    std::snprintf(buf, sizeof(buf), "%dh%02dm", int(s / 3600), int(s / 60) % 60);
  } else if (s >= 60) {
    std::snprintf(buf, sizeof(buf), "%dm%02ds", int(s / 60), int(s) % 60);
  } else {
    std::snprintf(buf, sizeof(buf), "%ds", int(s));
  }
  return buf;
}

void PrintRunHeader(const proto::ExperimentConfig& config, const std::string& shape, const std::string& symmetry,
                    double d, const std::vector<double>& d_per_element,
                    const std::vector<symmetry::GroupElement>& elements, bool per_element) {
  std::printf("[train] %s level %g, %s%s, seed %llu: %s, budget %llu env steps; %s (%.4f)\n",
              sim::TaskName(config.task()).c_str(), config.level(),
              config.algorithm() == proto::MAPPO ? "" : (proto::Algorithm_Name(config.algorithm()) + " ").c_str(),
              proto::Variant_Name(config.variant()).c_str(), static_cast<unsigned long long>(config.seed()),
              shape.c_str(), static_cast<unsigned long long>(config.total_env_steps()), symmetry.c_str(), d);
  if (!d_per_element.empty()) {
    std::printf("[train] D per element:");
    for (size_t k = 0; k < d_per_element.size() && k < elements.size(); ++k) {
      std::printf(" %s %.4f", elements[k].Label().c_str(), d_per_element[k]);
    }
    std::printf("%s\n", per_element ? " (λ per element)" : "");
  }
  std::fflush(stdout);
}

std::optional<double> WindowMean(const std::deque<double>& w) {
  if (w.empty()) return std::nullopt;
  return std::accumulate(w.begin(), w.end(), 0.0) / static_cast<double>(w.size());
}

std::string ReturnCell(std::optional<double> mean, double divisor) {
  if (!mean) return "";
  std::ostringstream cell;
  cell << *mean / divisor;
  return cell.str();
}

std::string ReturnText(std::optional<double> mean) {
  if (!mean) return "-- (no episode has ended)";
  char text[32];
  std::snprintf(text, sizeof(text), "%.2f", *mean);
  return text;
}

void PushReturn(double ret, std::deque<double>* w) {
  w->push_back(ret);
  if (w->size() > kReturnWindow) w->pop_front();
}

void FleetReturnWindow::Observe(const std::string& actor, int incarnation, double episodes, double return_sum) {
  Seen& seen = last_[actor];
  // A new incarnation counts from 0 (and so does one whose counts fell: restarted between two scrapes).
  if (incarnation != seen.incarnation || episodes < seen.totals.episodes) seen = Seen{incarnation, Totals{}};
  row_.episodes += episodes - seen.totals.episodes;
  row_.return_sum += return_sum - seen.totals.return_sum;
  seen.totals = Totals{episodes, return_sum};
}

std::optional<double> FleetReturnWindow::EndRow() {
  if (row_.episodes > 0) rows_.push_back(row_);
  row_ = Totals{};
  Totals covered;
  size_t keep = 0;
  for (auto it = rows_.rbegin(); it != rows_.rend() && covered.episodes < kReturnWindow; ++it, ++keep) {
    covered.episodes += it->episodes;
    covered.return_sum += it->return_sum;
  }
  while (rows_.size() > keep) rows_.pop_front();
  if (covered.episodes == 0) return std::nullopt;
  return covered.return_sum / covered.episodes;
}

void FillTrainerState(const proto::ExperimentConfig& config, const std::string& rng_text, uint64_t env_steps,
                      uint64_t episodes, const std::deque<double>& window, proto::Checkpoint* c) {
  *c->mutable_config() = config;
  c->set_trainer_rng_state(rng_text);
  c->set_env_steps(env_steps);
  c->set_episodes(episodes);
  c->clear_recent_returns();
  for (double r : window) c->add_recent_returns(r);
  c->set_created_unix_ms(std::chrono::duration_cast<std::chrono::milliseconds>(
                             std::chrono::system_clock::now().time_since_epoch()).count());
}

}  // namespace pse::train
