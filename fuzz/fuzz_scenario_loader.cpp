// libFuzzer target: bytes -> bounded JSON parse -> load_scenario -> warnings -> resolved document.
#include <cstddef>
#include <cstdint>
#include <string>

#include "fuzz_common.hpp"
#include "scenario/json_input.hpp"
#include "scenario/scenario_error.hpp"
#include "scenario/scenario_loader.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  using namespace flockbox;
  const std::string text(reinterpret_cast<const char*>(data), size);
  try {
    nlohmann::json doc = parse_json_bounded(text, "fuzz.json");
    if (!doc.is_object() || fuzz::too_heavy(doc)) return 0;
    if (doc.contains("agents") && doc["agents"].is_object() && doc["agents"].contains("random") &&
        doc["agents"]["random"].is_object() && !doc["agents"]["random"].contains("max_attempts"))
      doc["agents"]["random"]["max_attempts"] = 20000;  // the default 200000 is slow under ASan
    const Scenario s = load_scenario(doc, "fuzz.json");
    (void)scenario_warnings(s);
    (void)s.json.dump();
  } catch (const ScenarioError& e) {
    fuzz::check_message(e.what(), text);
  }
  return 0;
}
