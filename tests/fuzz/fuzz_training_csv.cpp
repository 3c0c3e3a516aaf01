// Fuzz target: the ProMP trainer's demonstration reader
// (host/promp/training.cpp readDemo, its rows by host/common/csv.hpp, the
// reader fuzz_demo_csv also reaches). The first input byte picks the
// header rows (0-2); the rest is the file. Invariants: only CodegenError
// naming the file; a demo read is rectangular and finite, and with header
// rows it returns one header name per column.
#include "fuzz_common.hpp"
#include "host_reader.hpp"
#include "common/output.hpp"
#include "promp/training.hpp"

using namespace prescient;

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  if (size == 0) return 0;
  const int header_rows = data[0] % 3;
  const std::string path = fuzz::writeInputFile(".demo.csv", data + 1, size - 1);
  promp::training::Demo d;
  std::vector<std::string> header;
  if (!fuzz::expectOnlyDocumentedErrors<codegen::CodegenError>(
          path, [&] { d = promp::training::readDemo(path, "demo.csv", header_rows, header_rows > 0 ? &header : nullptr); }))
    return 0;
  FUZZ_CHECK(d.rows.allFinite(), "non-finite value read");
  FUZZ_CHECK(d.sha256.size() == 64, "sha256 '%s'", d.sha256.c_str());
  // N1 (found by this target, fixed): a header row with fewer names than the data has columns was accepted.
  if (header_rows > 0 && d.rows.rows() > 0)
    FUZZ_CHECK(header.size() == static_cast<std::size_t>(d.rows.cols()), "%zu header names for %ld columns", header.size(),
               (long)d.rows.cols());
  return 0;
}
