// Compiles the header-only solver under the firmware flags (-fno-exceptions -fno-rtti -Werror
// -fstack-usage) at a small size, so a violation shows up when the runtime library builds.
#include "prescient/qp/active_set_qp.hpp"

namespace prescient::qp {
template class ActiveSetQp<6, 2, 4>;
template class ActiveSetQp<5, 0, 0>;
}  // namespace prescient::qp
