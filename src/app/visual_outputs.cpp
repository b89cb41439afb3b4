#include "app/visual_outputs.hpp"

namespace flockbox {

void attach_visual_outputs(RunOptions&, const VisualOptions&) {}

}  // namespace flockbox
