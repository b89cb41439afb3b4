// docs/results.md against the tests that pin its numbers: every count the safety property tests pin
// (tests/sim/test_safety_properties.cpp, Pinned{broken, initial_broken, below, contacts, ...}) must be the row
// of the filter and law in docs/results.md's property table, so the document cannot drift from the tests.
#include <gtest/gtest.h>

#include <fstream>
#include <map>
#include <regex>
#include <sstream>
#include <string>

#include "test_paths.hpp"

namespace {

std::string read(const std::string& relative) {
  std::ifstream in(fbtest::source_dir() / relative);
  std::ostringstream s;
  s << in.rdbuf();
  return s.str();
}

std::string law_name(const std::string& k) { return k == "OrientationFree" ? "orientation-free" : "orientation-based"; }

// (filter, law) → the four pinned counts, from the test's calls check_paper/check_off/check_measured.
std::map<std::pair<std::string, std::string>, std::string> pinned_counts() {
  const std::string src = read("tests/sim/test_safety_properties.cpp");
  std::map<std::pair<std::string, std::string>, std::string> pins;
  const std::regex call(
      R"re(check_(paper|off|measured)\((?:"(\w+)", )?PropertyLaw::k(\w+), Pinned\{(\d+), (\d+), (\d+), (\d+))re");
  for (std::sregex_iterator it(src.begin(), src.end(), call), end; it != end; ++it) {
    const std::smatch& m = *it;
    const std::string filter = m[1] == "measured" ? m[2].str() : m[1].str();
    pins[{filter, law_name(m[3])}] = m[4].str() + " | " + m[5].str() + " | " + m[6].str() + " | " + m[7].str();
  }
  return pins;
}

TEST(ResultsTables, ThePropertyTableIsWhatTheSafetyPropertyTestsPin) {
  const auto pins = pinned_counts();
  ASSERT_EQ(pins.size(), 8u) << "the four pinned filters x two laws";
  const std::string doc = read("docs/results.md");
  for (const auto& [key, counts] : pins) {
    const std::string row = "| " + key.first + " | " + key.second + " | " + counts + " |";
    std::printf("pinned: %s\n", row.c_str());
    EXPECT_NE(doc.find(row), std::string::npos) << "docs/results.md lacks the pinned row " << row;
  }
}

}  // namespace
