#pragma once
// A strict RFC 4180 reader for the tests, independent of io/csv (which writes what it checks):
// quoted fields with "" escapes, commas and line breaks inside quotes, LF or CRLF records. Throws
// std::runtime_error naming the line on a stray or unterminated quote.
#include <stdexcept>
#include <string>
#include <vector>

namespace fbtest {

using CsvRecords = std::vector<std::vector<std::string>>;

inline CsvRecords parse_csv_strict(const std::string& text) {
  CsvRecords records;
  std::vector<std::string> record;
  std::string field;
  bool quoted = false, was_quoted = false;
  long line = 1;
  const auto fail = [&](const char* why) { throw std::runtime_error("line " + std::to_string(line) + ": " + why); };
  for (std::size_t i = 0; i < text.size(); ++i) {
    const char c = text[i];
    if (quoted) {
      if (c == '"' && i + 1 < text.size() && text[i + 1] == '"') {
        field += '"', ++i;
      } else if (c == '"') {
        quoted = false;
      } else {
        line += c == '\n';
        field += c;
      }
      continue;
    }
    if (c == '"') {
      if (!field.empty() || was_quoted) fail("quote inside an unquoted field");
      quoted = was_quoted = true;
    } else if (c == ',') {
      record.push_back(field), field.clear(), was_quoted = false;
    } else if (c == '\n' || (c == '\r' && i + 1 < text.size() && text[i + 1] == '\n')) {
      if (c == '\r') ++i;
      record.push_back(field), field.clear(), was_quoted = false;
      records.push_back(record), record.clear();
      ++line;
    } else {
      if (was_quoted) fail("text after a closing quote");
      field += c;
    }
  }
  if (quoted) fail("unterminated quoted field");
  if (!field.empty() || !record.empty() || was_quoted) record.push_back(field), records.push_back(record);
  return records;
}

}  // namespace fbtest
