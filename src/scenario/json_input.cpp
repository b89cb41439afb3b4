#include "scenario/json_input.hpp"

#include <cerrno>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <set>
#include <sstream>
#include <vector>

#include "scenario/json_reader.hpp"
#include "scenario/scenario_error.hpp"

namespace flockbox {
namespace {

namespace fs = std::filesystem;

// Forwards every event to nlohmann's DOM builder after checking depth, array length, string size
// and duplicate keys, and keeps the key path of the value being parsed for messages. nlohmann's SAX
// driver is iterative, so a deep document costs no stack before it is refused.
template <class Json>
class BoundedSax {
 public:
  using number_integer_t = typename Json::number_integer_t;
  using number_unsigned_t = typename Json::number_unsigned_t;
  using number_float_t = typename Json::number_float_t;
  using string_t = typename Json::string_t;
  using binary_t = typename Json::binary_t;

  BoundedSax(Json& root, const std::string& source, const JsonInputLimits& limits)
      : dom_(root, true), source_(source), limits_(limits) {}

  bool null() { return value(nullptr) && dom_.null(); }
  bool boolean(bool b) { return value(b) && dom_.boolean(b); }
  bool number_integer(number_integer_t x) { return value(x) && dom_.number_integer(x); }
  bool number_unsigned(number_unsigned_t x) { return value(x) && dom_.number_unsigned(x); }
  bool number_float(number_float_t x, const string_t& s) { return value(x) && dom_.number_float(x, s); }
  bool string(string_t& s) {
    if (s.size() > limits_.max_string_bytes)
      fail(nlohmann::json(s.substr(0, 40) + "..."),
           "a string longer than " + std::to_string(limits_.max_string_bytes) + " bytes");
    return value(s) && dom_.string(s);
  }
  bool binary(binary_t& b) { return value(nullptr) && dom_.binary(b); }
  bool start_object(std::size_t n) {
    value(nlohmann::json::object());
    open(true);
    return dom_.start_object(n);
  }
  bool key(string_t& k) {
    Frame& f = frames_.back();
    f.key = k;
    f.has_key = true;
    if (!f.keys.insert(k).second)
      throw ScenarioError(source_ + ": key '" + path() + "' appears twice in one object: duplicate keys are refused "
                                                        "(one scenario must mean one thing)");
    return dom_.key(k);
  }
  bool end_object() {
    frames_.pop_back();
    return dom_.end_object();
  }
  bool start_array(std::size_t n) {
    value(nlohmann::json::array());
    open(false);
    return dom_.start_array(n);
  }
  bool end_array() {
    frames_.pop_back();
    return dom_.end_array();
  }
  template <class Exception>
  bool parse_error(std::size_t position, const std::string& last_token, const Exception& ex) {
    // nlohmann's what() is "[json.exception.parse_error.101] parse error at line 1, column 6: ...":
    // keep the position and the reason, drop the library's prefix.
    std::string what = ex.what();
    if (const auto at = what.find("parse error"); at != std::string::npos) what = what.substr(at);
    if (ex.id == 406 || what.find("number overflow") != std::string::npos)
      throw ScenarioError(source_ + ": key '" + path_of_next() + "' = " + last_token +
                          ": number out of range (a JSON number must be a finite double, |x| <= 1.8e308)");
    (void)position;
    throw ScenarioError(source_ + ": JSON syntax error: " + what);
  }

 private:
  struct Frame {
    bool object = false;
    std::string key;
    bool has_key = false;
    std::size_t count = 0;  // array elements so far
    std::set<std::string> keys;
  };

  // A value starts in the current container: count array elements before anything is built.
  template <class V>
  bool value(const V&) {
    if (!frames_.empty() && !frames_.back().object) {
      Frame& f = frames_.back();
      if (++f.count > limits_.max_array_length)
        fail(nlohmann::json("[...]"), "an array longer than " + std::to_string(limits_.max_array_length) + " elements",
             /*parent=*/true);
    }
    return true;
  }
  void open(bool object) {
    if (static_cast<int>(frames_.size()) + 1 > limits_.max_depth)
      fail(nlohmann::json(object ? "{...}" : "[...]"),
           "nested deeper than " + std::to_string(limits_.max_depth) + " levels (refused before parsing on)");
    Frame f;
    f.object = object;
    frames_.push_back(std::move(f));
  }
  [[noreturn]] void fail(const nlohmann::json& v, const std::string& rule, bool parent = false) const {
    const std::string p = parent ? path(frames_.size() - 1) : path();
    throw ScenarioError(source_ + ": key '" + (p.empty() ? "<root>" : p) + "' = " + short_json(v) + ": " + rule);
  }
  // The dotted path of the value being parsed (through `depth` frames).
  std::string path(std::size_t depth) const {
    std::string out;
    for (std::size_t i = 0; i < depth && i < frames_.size(); ++i) {
      const Frame& f = frames_[i];
      if (f.object) {
        if (!f.has_key) break;
        if (!out.empty()) out += '.';
        out += f.key;
      } else {
        out += '[';
        out += std::to_string(f.count == 0 ? 0 : f.count - 1);
        out += ']';
      }
    }
    return out;
  }
  std::string path() const { return path(frames_.size()); }
  // The value that failed to parse has not been counted yet in an array.
  std::string path_of_next() const {
    if (!frames_.empty() && !frames_.back().object) {
      std::string p = path(frames_.size() - 1);
      return (p.empty() ? "<root>" : p) + "[" + std::to_string(frames_.back().count) + "]";
    }
    const std::string p = path();
    return p.empty() ? "<root>" : p;
  }

  nlohmann::detail::json_sax_dom_parser<Json> dom_;
  std::string source_;
  JsonInputLimits limits_;
  std::vector<Frame> frames_;
};

template <class Json>
Json parse_bounded(const std::string& text, const std::string& source, const JsonInputLimits& limits) {
  Json root;
  BoundedSax<Json> sax(root, source, limits);
  Json::sax_parse(text, &sax, nlohmann::json::input_format_t::json, /*strict=*/true, /*ignore_comments=*/false);
  return root;
}

}  // namespace

JsonInputLimits DefaultJsonInputLimits() { return {}; }

std::string read_json_file_text(const std::string& path, const std::string& what, const JsonInputLimits& limits) {
  std::error_code ec;
  const fs::file_status st = fs::status(path, ec);
  if (ec && ec != std::errc::no_such_file_or_directory) {  // a symlink loop (ELOOP), a denied folder: say which
    const std::string why = ec == std::errc::too_many_symbolic_link_levels ? "a symlink loop" : ec.message();
    throw ScenarioError(path + ": cannot open the " + what + ": " + why);
  }
  if (ec || !fs::exists(st)) throw ScenarioError(path + ": cannot open the " + what + ": no such file");
  if (fs::is_directory(st)) throw ScenarioError(path + ": cannot read the " + what + ": it is a directory, not a JSON file");
  if (!fs::is_regular_file(st)) throw ScenarioError(path + ": cannot read the " + what + ": not a regular file");
  const std::uintmax_t size = fs::file_size(path, ec);
  if (ec) throw ScenarioError(path + ": cannot read the " + what + ": " + ec.message());
  if (size > limits.max_file_bytes)
    throw ScenarioError(path + ": the " + what + " is " + std::to_string(size) + " bytes: at most " +
                        std::to_string(limits.max_file_bytes) + " bytes are read");
  std::ifstream in(path, std::ios::binary);
  if (!in) throw ScenarioError(path + ": cannot open the " + what + ": " + std::strerror(errno));
  std::ostringstream buf;
  buf << in.rdbuf();
  if (in.bad()) throw ScenarioError(path + ": cannot read the " + what);
  std::string text = buf.str();
  if (text.size() > limits.max_file_bytes)
    throw ScenarioError(path + ": the " + what + " is over " + std::to_string(limits.max_file_bytes) +
                        " bytes: at most that many are read");
  return text;
}

nlohmann::json parse_json_bounded(const std::string& text, const std::string& source, const JsonInputLimits& limits) {
  return parse_bounded<nlohmann::json>(text, source, limits);
}

nlohmann::ordered_json parse_ordered_json_bounded(const std::string& text, const std::string& source,
                                                  const JsonInputLimits& limits) {
  return parse_bounded<nlohmann::ordered_json>(text, source, limits);
}

}  // namespace flockbox
