#!/usr/bin/env bash
# The scale sweep (tests/scale/bench_scale) in instructions: runs it under
# callgrind (one replay per config; each observe(), query() and collision
# update() between a zero and a named dump) and prints, per stage and size,
# the median and max instructions (Ir) per call. ~10-20 min.
#   toolchain/callgrind-scale.sh [--build DIR]
set -euo pipefail
build=build
[ "${1:-}" = --build ] && { build=$2; shift 2; }
driver=$build/tests/scale/bench_scale
command -v valgrind >/dev/null || { echo "skipped: valgrind not found"; exit 3; }
[ -x "$driver" ] || { echo "error: $driver not built (cmake --build $build --target bench_scale)" >&2; exit 2; }
tmp=$(mktemp -d "${TMPDIR:-/tmp}/callgrind-scale.XXXXXX")
trap 'rm -rf "$tmp"' EXIT
valgrind --tool=callgrind --combine-dumps=yes --dump-instr=no --dump-line=no --compress-pos=no \
  --callgrind-out-file="$tmp/cg.out" "$driver" > "$tmp/driver.log" 2> "$tmp/valgrind.log" || {
  cat "$tmp/driver.log" "$tmp/valgrind.log" >&2; exit 1; }
# part -> "stage K N M" , cost
awk '
  /^part:/ { if (desc != "") print desc "," cost; desc = ""; cost = 0; next }
  /^desc: Trigger: Client Request: scale / { d = $0; sub(/.*Client Request: scale /, "", d); n = split(d, f, " "); desc = f[1] " " f[2] " " f[3] " " f[4]; next }
  /^(totals|summary):/ { cost = $2; next }
  END { if (desc != "") print desc "," cost }' "$tmp/cg.out" | sort -t, -k1,1 -k2,2n > "$tmp/rows.csv"
echo "instructions per call (Ir), median / max over the calls of each case:"
awk -F, '
  function flush() { if (key == "") return; printf("  %-28s median %10d  max %10d  (%d calls)\n", key, v[int((n - 1) / 2)], v[n - 1], n) }
  $1 != key { flush(); key = $1; n = 0 }
  { v[n++] = $2 }
  END { flush() }' "$tmp/rows.csv"
