#include "prescient/common/version.hpp"

namespace prescient {

const char* version() noexcept { return "0.1.0"; }

}  // namespace prescient
