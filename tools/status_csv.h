// Reading pse up's OUT/status.csv by column name (seconds, env_steps,
// learner_version, …; the header line up.cc writes), for pse bench pipeline
// and the tests. Header-only: tests include it without linking the tool.
#pragma once

#include <fstream>
#include <map>
#include <sstream>
#include <string>
#include <vector>

namespace pse::tools {

using StatusRow = std::map<std::string, double>;

// One map per data row; empty if the file is missing. An empty cell (train.csv's
// eval_* between evaluations) is left out of its row.
inline std::vector<StatusRow> ReadStatusCsv(const std::string& path) {
  std::ifstream in(path);
  std::string header;
  std::getline(in, header);
  std::vector<std::string> names;
  std::istringstream h(header);
  for (std::string n; std::getline(h, n, ',');) names.push_back(n);
  std::vector<StatusRow> rows;
  for (std::string line; std::getline(in, line);) {
    std::istringstream r(line);
    StatusRow row;
    size_t i = 0;
    for (std::string cell; std::getline(r, cell, ',') && i < names.size(); ++i) {
      if (!cell.empty()) row[names[i]] = std::stod(cell);
    }
    rows.push_back(row);
  }
  return rows;
}

}  // namespace pse::tools
