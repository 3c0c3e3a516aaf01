#!/usr/bin/env bash
# The scale sweep (bench/scale/bench_scale) in instructions (callgrind's Ir:
# the same on every run, unlike the us of a shared machine): runs it under
# callgrind, one replay per config, each ProMP observe() / query(), collision
# update(), IK step() and controller tick() between a zero and a named dump;
# the IK ticks also split at their own stage clock reads (as
# toolchain/callgrind-ticks.sh --stages); the controller tick in total.
# Prints the median and max Ir per call of every case and stage, then the
# fitted exponents (bench_scale --fit: ProMP against K, N, m and K N m^2,
# collision against close pairs, IK and tick against the IK variables n).
# Two valgrind runs, ~4 min on the 2-core VM at load 8 (the native run: ~8 s).
# KEEP=1 keeps the work dir.
#   toolchain/callgrind-scale.sh [--build DIR]
set -euo pipefail
build=build
[ "${1:-}" = --build ] && { build=$2; shift 2; }
driver=$build/bench/scale/bench_scale
command -v valgrind >/dev/null || { echo "skipped: valgrind not found"; exit 3; }
[ -x "$driver" ] || { echo "error: $driver not built (cmake --build $build --target bench_scale)" >&2; exit 2; }
tmp=$(mktemp -d "${TMPDIR:-/tmp}/callgrind-scale.XXXXXX")
trap '[ -n "${KEEP:-}" ] && echo "kept $tmp" >&2 || rm -rf "$tmp"' EXIT
# Run 1: everything but the IK ticks; run 2 (--ik-only): the IK ticks with a
# dump at every steady_clock::now(), i.e. at the IK's stage clock reads (one
# run would dump at every clock read of the controller replays too: ~1 GB).
opts=(--tool=callgrind --combine-dumps=yes --dump-instr=no --dump-line=no --compress-pos=no)
valgrind "${opts[@]}" --callgrind-out-file="$tmp/cg1.out" "$driver" > "$tmp/driver.log" 2> "$tmp/valgrind.log" || {
  cat "$tmp/driver.log" "$tmp/valgrind.log" >&2; echo "error: bench_scale failed under valgrind" >&2; exit 1; }
valgrind "${opts[@]}" "--dump-before=*steady_clock::now*" --callgrind-out-file="$tmp/cg2.out" "$driver" --ik-only \
  >> "$tmp/driver.log" 2>> "$tmp/valgrind.log" || {
  cat "$tmp/driver.log" "$tmp/valgrind.log" >&2; echo "error: bench_scale --ik-only failed under valgrind" >&2; exit 1; }
# One line per call: "stage a b c cost" (ProMP: a b c = K N m; collision,
# ik, tick: IK variables, pairs, 0). In run 2 the parts before a named dump
# are the segments at the IK's clock reads: pre tasks collision qp integrate | post.
awk '
  function flush() {
    if (!inpart) return
    inpart = 0
    if (desc ~ /Client Request: scale /) {
      d = desc; sub(/.*Client Request: scale /, "", d); split(d, f, " ")
      key = f[1] " " f[2] " " f[3] " " f[4]; args = f[2] " " f[3] " " f[4]
      if (f[1] == "ik") {
        if (nseg != 5) { printf("error: %s: %d clock-read segments, expected 5\n", d, nseg) > "/dev/stderr"; bad = 1; exit 1 }
        print "ik " args " " seg[1] + seg[2] + seg[3] + seg[4] + seg[5] + cost
        print "ik.tasks " args " " seg[2]; print "ik.collision " args " " seg[3]
        print "ik.qp " args " " seg[4]; print "ik.integrate " args " " seg[5]; print "ik.other " args " " seg[1] + cost
      } else {
        if (nseg != 0) { printf("error: %s: %d unexpected clock reads\n", d, nseg) > "/dev/stderr"; bad = 1; exit 1 }
        print key " " cost
      }
      nseg = 0
    } else if (desc ~ /Program termination/) {
      nseg = 0
    } else {
      seg[++nseg] = cost
    }
  }
  /^part:/ { flush(); inpart = 1; desc = ""; cost = 0; next }
  /^desc: Trigger:/ { desc = $0; next }
  /^(totals|summary):/ { cost = $2; next }
  END { if (!bad) flush() }' "$tmp/cg1.out" "$tmp/cg2.out" | sort -k1,1 -k2,2n -k3,3n -k4,4n -k5,5n > "$tmp/calls.txt"
# Per case: median and max over its calls, and the covariate the driver printed (close pairs).
grep '^covariate ' "$tmp/driver.log" | awk '{ print $2, $3, $4, $5, $7 }' > "$tmp/covariates.txt" || true
awk '
  NR == FNR { cov[$1 " " $2 " " $3 " " $4] = $5; next }
  function flush() { if (key == "") return; print key, v[int((n - 1) / 2)], v[n - 1], (key in cov) ? cov[key] : 0, n }
  { k = $1 " " $2 " " $3 " " $4 }
  k != key { flush(); key = k; n = 0 }
  { v[n++] = $5 }
  END { flush() }' "$tmp/covariates.txt" "$tmp/calls.txt" > "$tmp/cases.txt"
echo "instructions per call (Ir), median / max over the calls of each case (stage, K N m or n pairs 0):"
awk '$1 != "idle" && $1 != "query-idle" { printf("  %-14s %3d %3d %3d  median %10d  max %10d  (%d calls)\n", $1, $2, $3, $4, $5, $6, $8) }' "$tmp/cases.txt"
"$driver" --fit "$tmp/cases.txt"
