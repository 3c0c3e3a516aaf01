#!/usr/bin/env bash
# run_fuzzers.sh <build-fuzz dir> [seconds per target, default 20] [parallel jobs, default 2]
# Fuzzes every libFuzzer target of a PRESCIENT_FUZZ=ON build for a bounded
# time, starting from a copy of its committed corpus (the committed files are
# never modified). A crash, sanitizer report, failed invariant, timeout (10 s
# per input) or allocation above 2 GiB fails the run; the input is left in
# <build>/fuzz-findings/<target>/ and the target's log in <build>/fuzz-logs/.
# Known findings (known_findings.cmake) are masked inside the targets.
set -uo pipefail
build=$(cd "$1" && pwd)
seconds=${2:-20}
jobs=${3:-2}
src=$(cd "$(dirname "$0")" && pwd)
targets=()
for exe in "$build"/tests/fuzz/fuzz_*; do
  name=$(basename "$exe")
  [ "$name" = fuzz_make_reproducers ] && continue
  [ -x "$exe" ] && targets+=("${name#fuzz_}")
done
[ "${#targets[@]}" -gt 0 ] || { echo "run_fuzzers: no fuzz targets in $build/tests/fuzz"; exit 2; }
rm -rf "$build/fuzz-work" "$build/fuzz-findings" "$build/fuzz-logs"
mkdir -p "$build/fuzz-work" "$build/fuzz-findings" "$build/fuzz-logs"
run_one() {
  local t=$1
  mkdir -p "$build/fuzz-work/$t" "$build/fuzz-findings/$t"
  cp "$src/corpus/$t"/* "$build/fuzz-work/$t/" 2>/dev/null
  if "$build/tests/fuzz/fuzz_$t" -max_total_time="$seconds" -timeout=10 -rss_limit_mb=2048 -malloc_limit_mb=2048 \
       -max_len=8192 -print_final_stats=1 -artifact_prefix="$build/fuzz-findings/$t/" "$build/fuzz-work/$t" \
       > "$build/fuzz-logs/$t.log" 2>&1; then
    echo "fuzz $t: ok, $(grep -o 'stat::number_of_executed_units: *[0-9]*' "$build/fuzz-logs/$t.log" | grep -o '[0-9]*$') runs in ${seconds} s, corpus $(ls "$build/fuzz-work/$t" | wc -l) inputs"
  else
    echo "fuzz $t: FAILED (log: $build/fuzz-logs/$t.log, input: $(ls "$build/fuzz-findings/$t" | head -1))"
    grep -m3 -E "ERROR|runtime error|fuzz invariant|deadly signal" "$build/fuzz-logs/$t.log" | sed 's/^/    /'
    return 1
  fi
}
export -f run_one
export build src seconds
printf '%s\n' "${targets[@]}" | xargs -P "$jobs" -I{} bash -c 'run_one {}'
status=$?
[ $status -eq 0 ] && echo "run_fuzzers: ${#targets[@]} targets, ${seconds} s each, no finding" || echo "run_fuzzers: FINDINGS (see above)"
exit $status
