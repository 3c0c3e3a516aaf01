#!/usr/bin/env bash
# Per-tick instruction counts (callgrind's Ir, stable across runs) of
#   ik          the IK tick on bench_ik's reaching motion     (tests/ik/ik_tick_instructions)
#   controller  the whole controller tick over replayed Multiple Tasks test
#               motions, compensated          (tests/controller/controller_tick_instructions)
# The driver zeroes callgrind's counters right before each tick and dumps
# right after it; with --stages, callgrind also dumps before every
# std::chrono::steady_clock::now(), i.e. at the code's own stage-timer reads
# (controller: link, promp, blend, ik; IK: tasks, collision, qp, integrate),
# so each tick splits into stages exactly as Output::times / Result::timing do.
# Prints median / p99 / max instructions per tick (and per stage), the
# worst tick and the max/median ratio; --csv FILE writes the per-tick counts.
#
#   toolchain/callgrind-ticks.sh [--build DIR] [--stages] [--csv FILE] ik [TICKS=4000]
#   toolchain/callgrind-ticks.sh [--build DIR] [--stages] [--csv FILE] controller [MOTIONS=all [FIRST=0]]
#   toolchain/callgrind-ticks.sh --ratio-below R ...   exit 1 if max/median >= R (used by ctest)
set -euo pipefail

build=build
stages=0
csv=
ratio_below=
while [[ $# -gt 0 ]]; do
  case "$1" in
    --build) build=$2; shift 2 ;;
    --stages) stages=1; shift ;;
    --csv) csv=$2; shift 2 ;;
    --ratio-below) ratio_below=$2; shift 2 ;;
    -h|--help) sed -n '2,17p' "$0"; exit 0 ;;
    *) break ;;
  esac
done
[[ $# -ge 1 ]] || { echo "usage: $0 [--build DIR] [--stages] [--csv FILE] [--ratio-below R] ik|controller [args]" >&2; exit 2; }
case_=$1; shift
case "$case_" in
  ik) driver=$build/tests/ik/ik_tick_instructions
      # segments per tick at the IK's 5 clock reads: pre, tasks, collision, qp, integrate, post
      segments=6; stage_names="tasks collision qp integrate other" ;;
  controller) driver=$build/tests/controller/controller_tick_instructions
      # the controller's 6 clock reads and the IK's 5 in between:
      # pre, link, promp, blend, ik(pre, tasks, collision, qp, integrate, post), output, timers
      segments=12; stage_names="link promp blend ik ik.tasks ik.collision ik.qp ik.integrate other" ;;
  *) echo "error: unknown case '$case_' (ik | controller)" >&2; exit 2 ;;
esac
command -v valgrind >/dev/null || { echo "skipped: valgrind not found (apt-get install valgrind)"; exit 3; }
[[ -x $driver ]] || { echo "error: $driver not built (cmake --build $build)" >&2; exit 2; }

tmp=$(mktemp -d "${TMPDIR:-/tmp}/callgrind-ticks.XXXXXX")
trap '[[ -n ${KEEP:-} ]] && echo "kept $tmp" >&2 || rm -rf "$tmp"' EXIT
opts=(--tool=callgrind --combine-dumps=yes --dump-instr=no --dump-line=no --compress-pos=no
      --callgrind-out-file="$tmp/callgrind.out")
[[ $stages == 1 ]] && opts+=("--dump-before=*steady_clock::now*")
valgrind "${opts[@]}" "$driver" "$@" >"$tmp/driver.log" 2>"$tmp/valgrind.log" || {
  cat "$tmp/driver.log" "$tmp/valgrind.log" >&2; echo "error: driver failed under valgrind" >&2; exit 1; }
tail -n 1 "$tmp/driver.log"

# One row per tick: name, total, then (with --stages) the stage counts.
awk -v stages="$stages" -v segments="$segments" -v kase="$case_" '
  function flush_part() {
    if (!inpart) return
    nseg++; seg[nseg] = cost
    if (desc ~ /Client Request: tick /) {
      name = desc; sub(/.*Client Request: /, "", name); gsub(/ /, "_", name)
      total = 0; for (i = 1; i <= nseg; i++) total += seg[i]
      line = name "," total
      if (stages) {
        if (nseg != segments) { printf("error: %s has %d segments, expected %d (a stage clock read added or removed?)\n", name, nseg, segments) > "/dev/stderr"; bad = 1; exit 1 }
        # "other": before the first and after the last stage clock read
        # (call, output copy, the stage timers themselves)
        if (kase == "ik") line = line "," seg[2] "," seg[3] "," seg[4] "," seg[5] "," seg[1] + seg[6]
        else {
          ik = 0; for (i = 5; i <= 10; i++) ik += seg[i]
          line = line "," seg[2] "," seg[3] "," seg[4] "," ik "," seg[6] "," seg[7] "," seg[8] "," seg[9] "," seg[1] + seg[11] + seg[12]
        }
      }
      print line
      nseg = 0
    } else if (!stages) {
      nseg = 0  # a dump of callgrind itself (program end): not a tick
    }
    inpart = 0
  }
  /^part:/ { flush_part(); inpart = 1; desc = ""; cost = 0; next }
  /^desc: Trigger:/ { desc = $0; next }
  /^(totals|summary):/ { cost = $2; next }
  END { if (!bad) { flush_part() } }
' "$tmp/callgrind.out" > "$tmp/ticks.csv"

header=tick,total
[[ $stages == 1 ]] && header="$header,${stage_names// /,}"
if [[ -n $csv ]]; then { echo "$header"; cat "$tmp/ticks.csv"; } > "$csv"; fi
n=$(wc -l < "$tmp/ticks.csv")
[[ $n -gt 0 ]] || { echo "error: no tick dumps in the callgrind output" >&2; exit 1; }

# median / p99 / max (0-based index floor(q (n - 1)) of the sorted column).
stats() {  # column number, label
  cut -d, -f"$1" "$tmp/ticks.csv" | sort -n | awk -v label="$2" '
    { v[NR - 1] = $1 }
    END { n = NR; med = v[int(0.5 * (n - 1))]; p99 = v[int(0.99 * (n - 1))]; mx = v[n - 1]
          printf("%-14s median %10d  p99 %10d  max %10d  min %10d  max/median %.3f\n", label, med, p99, mx, v[0], med > 0 ? mx / med : 0) }'
}
echo "instructions per tick (Ir), $n ticks:"
stats 2 total
if [[ $stages == 1 ]]; then
  col=3
  for s in $stage_names; do stats $col "$s"; col=$((col + 1)); done
fi
max_row=$(sort -t, -k2,2n -s "$tmp/ticks.csv" | tail -n 1)
echo "worst tick: ${max_row%%,*} ($header: $max_row)"
if [[ -n $ratio_below ]]; then
  cut -d, -f2 "$tmp/ticks.csv" | sort -n | awk -v bound="$ratio_below" '
    { v[NR - 1] = $1 }
    END { r = v[NR - 1] / v[int(0.5 * (NR - 1))]
          if (r < bound) { printf("OK: max/median %.3f < %g\n", r, bound); exit 0 }
          printf("FAIL: max/median %.3f >= %g\n", r, bound); exit 1 }'
fi
