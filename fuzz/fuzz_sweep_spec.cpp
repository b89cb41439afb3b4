// libFuzzer target: bytes -> bounded JSON parse (key order kept) -> parse_sweep_spec (which
// validates the base scenario and plans the cells).
#include <cstddef>
#include <cstdint>
#include <stdexcept>
#include <string>

#include "app/sweep_spec.hpp"
#include "fuzz_common.hpp"
#include "scenario/json_input.hpp"
#include "scenario/scenario_error.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  using namespace flockbox;
  const std::string text(reinterpret_cast<const char*>(data), size);
  try {
    const nlohmann::ordered_json doc = parse_ordered_json_bounded(text, "fuzz_sweep.json");
    if (fuzz::too_heavy(doc)) return 0;
    if (doc.is_object() && doc.contains("seeds") && doc["seeds"].is_object()) return 0;  // {"count": N} plans N runs
    const SweepSpec s = parse_sweep_spec(doc, "fuzz_sweep.json");
    for (const SweepCell& c : s.cells) (void)cell_scenario(s, c);
    (void)plan_to_json(s).dump();
  } catch (const ScenarioError& e) {
    fuzz::check_message(e.what(), text);
  } catch (const std::invalid_argument& e) {
    fuzz::check_message(e.what(), text);
  }
  return 0;
}
