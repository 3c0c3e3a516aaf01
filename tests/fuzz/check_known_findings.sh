#!/usr/bin/env bash
# check_known_findings.sh <finding> <fuzz binary> <reproducer>...
# Runs each reproducer of a finding listed in known_findings.cmake with that
# finding unmasked (PRESCIENT_FUZZ_UNMASK). Each must still fail (crash,
# sanitizer report or failed invariant); one that passes means the finding
# is fixed and its line in tests/fuzz/known_findings.cmake must go.
set -uo pipefail
finding=$1 exe=$2
shift 2
status=0
for f in "$@"; do
  if PRESCIENT_FUZZ_UNMASK=$finding "$exe" -runs=0 "$f" > /dev/null 2>&1; then
    echo "FIXED? $finding: $(basename "$f") passes unmasked: remove $finding from tests/fuzz/known_findings.cmake"
    status=1
  else
    echo "still failing (known): $finding $(basename "$f")"
  fi
done
exit $status
