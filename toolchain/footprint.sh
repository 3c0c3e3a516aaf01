#!/usr/bin/env bash
# Memory footprint of the runtime on a build (issue 15): the sections of the
# runtime library and of one controller configuration
# (tests/controller/controller_footprint: the Multiple Tasks set, the iCub IK,
# the link; the Controller in .bss), grouped as text / rodata / data / bss,
# the configuration's largest stack frames (its -fstack-usage output), and,
# when the program can run (host, or qemu-aarch64 with the cross sysroot),
# sizeof(Controller) against its 512 KiB budget. Cheap: no build, reads files.
#
#   toolchain/footprint.sh [--size TOOL] [--run PREFIX] [--top N] <build dir>
#
# --size: the `size` of the build's target (default: aarch64-linux-gnu-size
# when the build is a cross build, else size). --run: a command prefix to run
# the target program (e.g. "qemu-aarch64 -L /usr/aarch64-linux-gnu").
set -euo pipefail
usage() { echo "usage: $0 [--size TOOL] [--run PREFIX] [--top N] <build dir>" >&2; exit 2; }
size_tool=""
run=""
top=8
build=""
while [ $# -gt 0 ]; do
  case "$1" in
    --size) [ $# -ge 2 ] || usage; size_tool="$2"; shift ;;
    --run) [ $# -ge 2 ] || usage; run="$2"; shift ;;
    --top) [ $# -ge 2 ] || usage; top="$2"; shift ;;
    -h|--help) usage ;;
    -*) usage ;;
    *) [ -z "$build" ] || usage; build="$1" ;;
  esac
  shift
done
[ -n "$build" ] || usage
lib=$(find "$build" -maxdepth 2 -name libprescient_runtime.a -print -quit)
prog="$build/tests/controller/controller_footprint"
[ -n "$lib" ] || { echo "footprint: no libprescient_runtime.a in $build" >&2; exit 2; }
[ -x "$prog" ] || { echo "footprint: $prog not built" >&2; exit 2; }
if [ -z "$size_tool" ]; then
  if grep -q 'CMAKE_SYSTEM_PROCESSOR:.*aarch64\|aarch64-linux-gnu-g++' "$build/CMakeCache.txt" 2>/dev/null; then size_tool=aarch64-linux-gnu-size; else size_tool=size; fi
fi
command -v "$size_tool" >/dev/null || { echo "footprint: $size_tool not found" >&2; exit 2; }

# size -A lists every section of every member; group them.
sections() {  # file label
  "$size_tool" -A "$1" | awk -v label="$2" '
    $1 ~ /^\.(text|init|fini|plt)/ { t += $2 }
    $1 ~ /^\.(rodata|eh_frame|gcc_except_table)/ { r += $2 }
    $1 ~ /^\.(data|init_array|fini_array|got|dynamic)/ { d += $2 }
    $1 ~ /^\.(bss|tbss)/ { b += $2 }
    END { printf("%-34s text %9d  rodata %9d  data %7d  bss %9d  (bytes)\n", label, t, r, d, b) }'
}
echo "footprint ($size_tool, $(basename "$build")):"
sections "$lib" "runtime library (all objects)"
sections "$prog" "controller configuration (program)"
echo "largest stack frames of the controller configuration (bytes, -fstack-usage):"
find "$build/tests/controller/CMakeFiles/controller_footprint.dir" -name '*.su' -exec cat {} + |
  awk -F'\t' '{ n = $1; sub(/^[^:]*:[0-9]+:[0-9]+:/, "", n); sub(/ \[with .*/, "", n); print $2 "\t" $3 "\t" n }' |
  sort -t$'\t' -k1,1nr | awk -v n="$top" 'NR <= n' | awk -F'\t' '{ printf("  %7d %-16s %s\n", $1, $2, $3) }'
if [ -n "$run" ] || [ "$size_tool" = size ]; then
  $run "$prog"
else
  echo "(sizeof(Controller): run $prog on the target, or pass --run \"qemu-aarch64 -L SYSROOT\")"
fi
