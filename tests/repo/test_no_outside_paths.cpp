// Nothing in the repository may refer to a path outside it: a user has only the checkout. Fails
// naming each file and line that mentions a sibling checkout, a home folder or an absolute
// machine path (docs may not point at /tmp either: use a path inside the run folder).
#include <gtest/gtest.h>

#include <fstream>
#include <string>
#include <vector>

#include "repo_files.hpp"

namespace {

// Built from pieces so that this file does not match itself.
std::vector<std::string> forbidden_everywhere() {
  const std::string dd = "..", sl = "/";
  return {dd + sl + "shared", sl + "work" + sl, sl + "home" + sl, sl + "root" + sl, sl + "Users" + sl,
          std::string("file:") + sl + sl};
}
std::vector<std::string> forbidden_in_docs() { return {std::string("/") + "tmp" + "/"}; }

bool is_text(const std::string& bytes) { return bytes.find('\0') == std::string::npos; }

bool ends_with(const std::string& s, const std::string& suffix) {
  return s.size() >= suffix.size() && s.compare(s.size() - suffix.size(), suffix.size(), suffix) == 0;
}

}  // namespace

TEST(Repository, NoReferenceToAPathOutsideTheRepository) {
  const auto files = fbtest::repository_files();
  ASSERT_GT(files.size(), 50u) << "could not list the repository under " << fbtest::source_dir();
  std::vector<std::string> hits;
  for (const std::string& f : files) {
    std::ifstream in(fbtest::source_dir() / f, std::ios::binary);
    const std::string bytes((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
    if (!is_text(bytes)) continue;
    auto patterns = forbidden_everywhere();
    if (ends_with(f, ".md")) {
      const auto more = forbidden_in_docs();
      patterns.insert(patterns.end(), more.begin(), more.end());
    }
    std::size_t line = 1, start = 0;
    while (start <= bytes.size()) {
      const std::size_t end = std::min(bytes.find('\n', start), bytes.size());
      const std::string text = bytes.substr(start, end - start);
      for (const auto& p : patterns)
        if (text.find(p) != std::string::npos) hits.push_back(f + ":" + std::to_string(line) + ": '" + p + "' in: " + text);
      start = end + 1;
      ++line;
    }
  }
  std::string all;
  for (const auto& h : hits) all += h + "\n";
  EXPECT_TRUE(hits.empty()) << hits.size() << " reference(s) to paths outside the repository:\n" << all;
}
