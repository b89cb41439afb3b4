#include "safety/safety_filter_registry.hpp"

#include <stdexcept>

namespace flockbox {

#define FLOCKBOX_SAFETY_FILTER(name, factory, traits) std::unique_ptr<SafetyFilter> factory(const SafetyFilterDef& def);
#include "safety/safety_filters.def"
#undef FLOCKBOX_SAFETY_FILTER

namespace {

struct Entry {
  const char* name;
  std::unique_ptr<SafetyFilter> (*make)(const SafetyFilterDef&);
  SafetyFilterTraits traits;
};

constexpr Entry kEntries[] = {
#define FLOCKBOX_SAFETY_FILTER(name, factory, traits) {#name, &factory, traits},
#include "safety/safety_filters.def"
#undef FLOCKBOX_SAFETY_FILTER
};

}  // namespace

const std::vector<std::string>& safety_filter_names() {
  static const std::vector<std::string> names = [] {
    std::vector<std::string> v;
    for (const Entry& e : kEntries) v.emplace_back(e.name);
    return v;
  }();
  return names;
}

bool is_safety_filter(std::string_view name) {
  for (const Entry& e : kEntries)
    if (name == e.name) return true;
  return false;
}

namespace {

const Entry& entry(std::string_view name) {
  for (const Entry& e : kEntries)
    if (name == e.name) return e;
  std::string list;
  for (const Entry& e : kEntries) list += std::string(list.empty() ? "" : ", ") + "\"" + e.name + "\"";
  throw std::invalid_argument("unknown safety filter \"" + std::string(name) + "\" (registered: " + list + ")");
}

}  // namespace

const SafetyFilterTraits& safety_filter_traits(std::string_view name) { return entry(name).traits; }

std::unique_ptr<SafetyFilter> make_safety_filter(std::string_view name, const SafetyFilterDef& def) {
  return entry(name).make(def);
}

}  // namespace flockbox
