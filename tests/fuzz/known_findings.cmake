# Findings of issue 13 that today's code still has. The fuzz targets steer
# clear of a listed finding's inputs (see fuzz_common.hpp, masked()), so the
# CI fuzz stage looks for new bugs, and the corpus regression tests pass.
#
# THE FIX OF A FINDING REMOVES ITS LINE HERE. From then on the fuzzers and the
# corpus tests exercise it unmasked, including its reproducers
# corpus/<target>/repro-<F>-*. In sanitizer builds (PRESCIENT_SANITIZE or
# PRESCIENT_FUZZ) the test fuzz_known_<F> runs the reproducers unmasked and
# fails as soon as they stop failing: the reminder to remove the line.
set(PRESCIENT_FUZZ_KNOWN_FINDINGS
  # Found by these fuzzers (not in issue 13): none left (N1, a training
  # header with fewer names than columns, was fixed by the one CSV reader).
)
