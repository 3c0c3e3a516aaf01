#!/usr/bin/env bash
# Self-test of toolchain/stack-usage.sh on fabricated .su files: it must pass a
# clean runtime, fail (1) on unbounded dynamic stack and above the threshold,
# accept dynamic,bounded, and refuse (2) objects without stack usage data.
set -euo pipefail
script="$1"
tmp="$(mktemp -d)"
trap 'rm -rf "$tmp"' EXIT
failures=0

# make_build <name> <su content>: a fake build folder with one runtime object.
make_build() {
  local d="$tmp/$1/CMakeFiles/prescient_runtime.dir/src/m"
  mkdir -p "$d"
  : > "$d/a.cpp.o"
  printf '%b' "$2" > "$d/a.cpp.su"
  echo "$tmp/$1"
}
expect() {  # expect <rc> <description> <command...>
  local want="$1" what="$2"; shift 2
  local rc=0
  "$@" > "$tmp/out" 2>&1 || rc=$?
  if [ "$rc" -ne "$want" ]; then
    echo "FAIL: $what: exit $rc, expected $want"; cat "$tmp/out"; failures=$((failures + 1))
  else
    echo "ok: $what (exit $rc)"
  fi
}

clean=$(make_build clean '/src/m/a.cpp:3:5:int f(int)\t48\tstatic\n/src/m/a.cpp:9:6:void g()\t4096\tstatic\n/src/m/a.cpp:12:6:void h()\t64\tdynamic,bounded\n')
expect 0 "clean runtime passes" "$script" "$clean"
grep -q '^largest: 4096 bytes (static) in void g() (/src/m/a.cpp:9)$' "$tmp/out" \
  || { echo "FAIL: largest line wrong:"; cat "$tmp/out"; failures=$((failures + 1)); }
expect 1 "threshold below the largest frame fails" "$script" --threshold 4095 "$clean"
expect 0 "threshold equal to the largest frame passes" "$script" --threshold 4096 "$clean"

dyn=$(make_build dyn '/src/m/a.cpp:3:5:int f(int)\t48\tstatic\n/src/m/a.cpp:7:6:void v(int)\t32\tdynamic\n')
expect 1 "unbounded dynamic stack fails" "$script" "$dyn"
grep -q 'void v(int).*unbounded' "$tmp/out" || { echo "FAIL: dynamic function not named"; failures=$((failures + 1)); }

big=$(make_build big '/src/m/a.cpp:3:5:int f(int)\t20000\tstatic\n')
expect 1 "default threshold (16384) fails a 20000-byte frame" "$script" "$big"

nosu=$(make_build nosu '')
rm "$nosu/CMakeFiles/prescient_runtime.dir/src/m/a.cpp.su"
expect 2 "object without .su is refused" "$script" "$nosu"
expect 2 "missing build folder is refused" "$script" "$tmp/absent"

[ "$failures" -eq 0 ] && echo "stack-usage self-test: all passed"
exit "$failures"
