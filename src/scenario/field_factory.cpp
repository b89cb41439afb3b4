#include "scenario/field_factory.hpp"

#include "field/log_cosh_field.hpp"
#include "field/quadratic_field.hpp"

namespace flockbox {

std::unique_ptr<SignalField> make_field(const FieldSpec& spec) {
  if (spec.type == "log_cosh") {
    std::vector<LogCoshTerm> terms;
    for (const auto& t : spec.terms) terms.push_back(LogCoshTerm{t.w, t.s});
    return std::make_unique<LogCoshField>(spec.H, spec.center, spec.beta, terms);
  }
  return std::make_unique<QuadraticField>(spec.H, spec.center);
}

}  // namespace flockbox
