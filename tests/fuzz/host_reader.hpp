#pragma once
// The host readers' contract (codegen/, hil/): bad input throws the one
// documented error type whose message is one line naming the file; any other
// exception (std::bad_alloc, std::out_of_range, ...) escapes the tools' error
// handling as a crash or an unexplained error, and is a finding.
#include <exception>
#include <string>
#include <typeinfo>

#include "fuzz_common.hpp"

namespace prescient::fuzz {

template <class Error, class F>
bool expectOnlyDocumentedErrors(const std::string& path, F&& f) {
  try {
    f();
    return true;
  } catch (const Error& e) {
    const std::string what = e.what();
    // N2 (found by fuzz_urdf): urdfdom's messages quote the input, newlines included.
    if (!masked("N2")) FUZZ_CHECK(what.find('\n') == std::string::npos, "error message is not one line: %s", what.c_str());
    FUZZ_CHECK(what.find(path) != std::string::npos, "error message does not name the file: %s", what.c_str());
    return false;
  } catch (const std::exception& e) {
    FUZZ_CHECK(false, "undocumented exception %s: %s", typeid(e).name(), e.what());
  }
  return false;
}

}  // namespace prescient::fuzz
