#pragma once
// The host tools' error (the generator, prescient-hil, prescient-qp): a bad
// input or a failed step. Host code may throw it; the runtime never does.
// what() is the single line printed to the user after "error: "; it names the
// file and the element (or line) that is wrong.
#include <stdexcept>

namespace prescient::host {

struct Error : std::runtime_error {
  using std::runtime_error::runtime_error;
};

}  // namespace prescient::host
