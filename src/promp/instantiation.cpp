// Compiles the engine on the committed PutasideBox set with the firmware flags
// (-fno-exceptions -fno-rtti -Werror -fstack-usage), so a change that would not
// build for the robot fails here and its stack usage is reported.
#include "prescient/promp/engine.hpp"
#include "prescient/putaside_box/promp_tables.hpp"

namespace prescient::promp {
template class Engine<generated::putaside_box::Sizes>;
}  // namespace prescient::promp
