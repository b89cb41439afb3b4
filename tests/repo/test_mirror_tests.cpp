// "Tests mirror sources": every src/<layer>/<source>.cpp has tests/<layer>/test_<source>.cpp (.py for
// the Python layer), or a
// row in the allow-list table of docs/ARCHITECTURE.md naming the test that covers it instead. Fails
// when a source without a mirror test appears that the table does not list, when a row is stale
// (the source is gone or now has its mirror test), or when a row names a test file that does not exist.
#include <gtest/gtest.h>

#include <fstream>
#include <map>
#include <regex>
#include <set>
#include <string>
#include <vector>

#include "repo_files.hpp"

namespace {

struct Row {
  std::vector<std::string> tests;
  int line = 0;
};

// Rows look like: | `src/app/main.cpp` | `tests/app/test_cli.cpp` | why |
std::map<std::string, Row> allow_list() {
  std::ifstream in(fbtest::source_dir() / "docs" / "ARCHITECTURE.md");
  std::map<std::string, Row> rows;
  const std::regex code("`([^`]+)`");
  std::string line;
  int no = 0;
  while (std::getline(in, line)) {
    ++no;
    if (line.rfind("| `src/", 0) != 0) continue;
    const std::size_t bar = line.find('|', 1), bar2 = line.find('|', bar + 1);
    if (bar == std::string::npos || bar2 == std::string::npos) continue;
    const std::string first = line.substr(1, bar - 1), second = line.substr(bar + 1, bar2 - bar - 1);
    std::smatch m;
    if (!std::regex_search(first, m, code)) continue;
    Row r;
    r.line = no;
    for (auto it = std::sregex_iterator(second.begin(), second.end(), code); it != std::sregex_iterator(); ++it)
      r.tests.push_back((*it)[1].str());
    rows[m[1].str()] = r;
  }
  return rows;
}

}  // namespace

TEST(Repository, EverySourceHasAMirrorTestOrADocumentedCover) {
  namespace fs = std::filesystem;
  const fs::path root = fbtest::source_dir();
  const auto rows = allow_list();
  ASSERT_FALSE(rows.empty()) << "no allow-list rows found in docs/ARCHITECTURE.md";
  const std::regex source_re("src/([a-z_]+)/([a-z0-9_]+)\\.cpp");
  std::set<std::string> sources;
  std::vector<std::string> problems, unmirrored;
  for (const std::string& f : fbtest::repository_files()) {
    std::smatch m;
    if (!std::regex_match(f, m, source_re)) continue;
    sources.insert(f);
    const fs::path mirror = root / "tests" / m[1].str() / ("test_" + m[2].str() + ".cpp");
    // The Python layer's tests are pytest files: tests/python/test_<source>.py.
    const bool mirrored = fs::exists(mirror) || fs::exists(fs::path(mirror).replace_extension(".py"));
    const auto row = rows.find(f);
    if (!mirrored) unmirrored.push_back(f);
    if (!mirrored && row == rows.end())
      problems.push_back(f + ": no tests/" + m[1].str() + "/test_" + m[2].str() +
                         ".cpp and no row in docs/ARCHITECTURE.md naming the test that covers it");
    if (mirrored && row != rows.end())
      problems.push_back("docs/ARCHITECTURE.md:" + std::to_string(row->second.line) + ": " + f +
                         " now has its mirror test; remove the row");
  }
  for (const auto& [src, row] : rows) {
    if (!sources.count(src))
      problems.push_back("docs/ARCHITECTURE.md:" + std::to_string(row.line) + ": " + src + " is not a source");
    if (row.tests.empty())
      problems.push_back("docs/ARCHITECTURE.md:" + std::to_string(row.line) + ": " + src + " names no covering test");
    for (const auto& t : row.tests)
      if (!fs::exists(root / t))
        problems.push_back("docs/ARCHITECTURE.md:" + std::to_string(row.line) + ": " + t + " does not exist");
  }
  std::printf("%zu sources, %zu without a mirror test (all listed with their covering test)\n", sources.size(),
              unmirrored.size());
  std::string all;
  for (const auto& p : problems) all += p + "\n";
  EXPECT_TRUE(problems.empty()) << all;
}
