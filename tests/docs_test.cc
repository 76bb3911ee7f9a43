// The link checker: every relative link and image in the repository's
// Markdown files resolves to a file, and a link's #fragment to a heading of
// that file (GitHub's anchors). Code spans and fenced blocks are not links.
#include <gtest/gtest.h>

#include <algorithm>
#include <cctype>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <regex>
#include <set>
#include <sstream>
#include <string>
#include <vector>

#include "tests/util/test_util.h"

namespace pse {
namespace {

namespace fs = std::filesystem;

std::string ReadAll(const fs::path& p) {
  std::ifstream in(p);
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

// The text outside ``` fences and `code spans`, line by line.
std::vector<std::string> ProseLines(const std::string& text) {
  std::vector<std::string> out;
  std::istringstream in(text);
  std::string line;
  bool fenced = false;
  while (std::getline(in, line)) {
    if (line.rfind("```", 0) == 0) {
      fenced = !fenced;
      continue;
    }
    if (fenced) continue;
    std::string prose;
    bool span = false;
    for (char c : line) {
      if (c == '`') {
        span = !span;
      } else if (!span) {
        prose += c;
      }
    }
    out.push_back(prose);
  }
  return out;
}

// GitHub's anchor of a heading: lower case, punctuation dropped, spaces to
// hyphens. Non-ASCII letters stay; the punctuation these pages use goes.
std::string Anchor(std::string heading) {
  for (const char* p : {"\u2014", "\u2013", "\u00d7", "\u00b7", "\u2192", "\u2264", "\u2265", "\u2019", "\u2026"}) {
    for (size_t at = heading.find(p); at != std::string::npos; at = heading.find(p)) heading.erase(at, std::strlen(p));
  }
  std::string a;
  for (unsigned char c : heading) {
    if (c >= 0x80 || std::isalnum(c) || c == '-' || c == '_') {
      a += static_cast<char>(c < 0x80 ? std::tolower(c) : c);
    } else if (c == ' ') {
      a += '-';
    }
  }
  return a;
}

std::set<std::string> Anchors(const fs::path& file) {
  std::set<std::string> anchors;
  std::istringstream in(ReadAll(file));
  std::string line;
  bool fenced = false;
  while (std::getline(in, line)) {
    if (line.rfind("```", 0) == 0) fenced = !fenced;
    if (fenced || line.empty() || line[0] != '#') continue;
    const size_t text = line.find_first_not_of('#');
    if (text == std::string::npos || line[text] != ' ') continue;
    anchors.insert(Anchor(line.substr(text + 1)));
  }
  return anchors;
}

std::vector<fs::path> MarkdownFiles(const fs::path& root) {
  std::vector<fs::path> files;
  for (auto it = fs::recursive_directory_iterator(root); it != fs::recursive_directory_iterator(); ++it) {
    const std::string name = it->path().filename().string();
    if (it->is_directory() && (name[0] == '.' || name.rfind("build", 0) == 0 || name == "node_modules" || name == "runs")) {
      it.disable_recursion_pending();
      continue;
    }
    if (it->is_regular_file() && it->path().extension() == ".md") files.push_back(it->path());
  }
  return files;
}

TEST(DocsTest, EveryRelativeLinkAndImageResolves) {
  const fs::path root = testing::SourcePath("");
  const std::vector<fs::path> files = MarkdownFiles(root);
  ASSERT_GE(files.size(), 8u) << "README.md and the docs pages";
  const std::regex link(R"(\]\(([^)\s]+)\))");
  int checked = 0;
  for (const fs::path& file : files) {
    for (const std::string& line : ProseLines(ReadAll(file))) {
      for (auto m = std::sregex_iterator(line.begin(), line.end(), link); m != std::sregex_iterator(); ++m) {
        const std::string target = (*m)[1];
        if (target[0] == '<' || std::regex_search(target, std::regex("^[a-z]+:"))) continue;  // http:, mailto:
        const size_t hash = target.find('#');
        const std::string path = target.substr(0, hash), fragment = hash == std::string::npos ? "" : target.substr(hash + 1);
        const fs::path resolved = path.empty() ? file : file.parent_path() / path;
        ++checked;
        if (!fs::exists(resolved)) {
          ADD_FAILURE() << fs::relative(file, root).string() << ": '" << target << "' does not exist";
          continue;
        }
        if (!fragment.empty() && resolved.extension() == ".md" && Anchors(resolved).count(fragment) == 0) {
          ADD_FAILURE() << fs::relative(file, root).string() << ": '" << target << "' names no heading of "
                        << fs::relative(resolved, root).string();
        }
      }
    }
  }
  EXPECT_GT(checked, 50) << "the pages link each other";
}

TEST(DocsTest, AnchorsAreGitHubs) {
  EXPECT_EQ(Anchor("The experiment grid (the paper's Figure 7)"), "the-experiment-grid-the-papers-figure-7");
  EXPECT_EQ(Anchor("Chaos: killing services at random"), "chaos-killing-services-at-random");
  EXPECT_EQ(Anchor("Learning, shown"), "learning-shown");
  EXPECT_EQ(Anchor("pse \u2014 multi-robot training"), "pse--multi-robot-training");
  EXPECT_EQ(Anchor("Per-element \u03bb"), "per-element-\u03bb");
}

TEST(DocsTest, TheReadmeIsAFrontDoor) {
  const std::string readme = ReadAll(testing::SourcePath("README.md"));
  EXPECT_LE(std::count(readme.begin(), readme.end(), '\n'), 300) << "README.md: at most 300 lines; the rest is docs/";
  EXPECT_EQ(readme.find("../shared"), std::string::npos) << "README.md links outside the repository";
  EXPECT_EQ(readme.rfind("# pse", 0), 0u);
  EXPECT_NE(readme.find("```\nmake run\nmake test\n```"), std::string::npos) << "the two commands come first";
}

}  // namespace
}  // namespace pse
