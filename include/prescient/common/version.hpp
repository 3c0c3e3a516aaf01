#pragma once

namespace prescient {

/// The runtime's version string ("MAJOR.MINOR.PATCH").
const char* version() noexcept;

}  // namespace prescient
