// What an off-policy replay's log says of its table: the lines
// replay/table_checkpoint.cc writes, read back by pse chaos and the tests
// that kill a replay (a scrape would come too late: the table changes at once).
#pragma once

#include <regex>
#include <string>

namespace pse::replay {

// Episodes of the newest "saved the table (N episodes, …)" line in `log_text`, or -1.
inline int LastSavedEpisodes(const std::string& log_text) {
  static const std::regex saved(R"(saved the table \((\d+) episodes)");
  int episodes = -1;
  for (auto it = std::sregex_iterator(log_text.begin(), log_text.end(), saved); it != std::sregex_iterator(); ++it) {
    episodes = std::stoi((*it)[1]);
  }
  return episodes;
}

// Episodes of the "resumed the table from FILE: N episodes" line in `log_text`, or -1.
inline int ResumedEpisodes(const std::string& log_text) {
  static const std::regex resumed(R"(resumed the table from \S+: (\d+) episodes)");
  std::smatch m;
  return std::regex_search(log_text, m, resumed) ? std::stoi(m[1]) : -1;
}

}  // namespace pse::replay
