#!/usr/bin/env bash
# Per-function stack use of the runtime library, from GCC's -fstack-usage
# output (.su files) of the prescient_runtime objects only (not tests, not host
# tools).
#
#   toolchain/stack-usage.sh [--threshold BYTES] [--top N] [--brief] <build dir>
#
# --brief drops GCC's " [with T = ...]" template-argument lists from the
# listing (for quoting in the README); failures always name them in full.
# Prints the top N (default 10) functions by stack bytes and the largest one.
# Fails (exit 1) when a runtime function has 'dynamic' (unbounded) stack use,
# or uses more than BYTES (default 16384). 'dynamic,bounded' is allowed (GCC
# proved a bound) and is listed with its bound. Exit 2: bad usage, or no stack
# usage data (runtime not built, or built without -fstack-usage).
#
# A header-only template counts when a runtime .cpp instantiates it; the same
# function from several objects is listed once, at its largest.
set -euo pipefail

usage() { echo "usage: $0 [--threshold BYTES] [--top N] [--brief] <build dir>" >&2; exit 2; }

threshold=16384
top=10
brief=0
build=""
while [ $# -gt 0 ]; do
  case "$1" in
    --threshold) [ $# -ge 2 ] || usage; threshold="$2"; shift ;;
    --threshold=*) threshold="${1#*=}" ;;
    --top) [ $# -ge 2 ] || usage; top="$2"; shift ;;
    --top=*) top="${1#*=}" ;;
    --brief) brief=1 ;;
    -h|--help) usage ;;
    -*) echo "stack-usage: unknown option '$1'" >&2; usage ;;
    *) [ -z "$build" ] || usage; build="$1" ;;
  esac
  shift
done
[ -n "$build" ] || usage
case "$threshold" in ''|*[!0-9]*) echo "stack-usage: --threshold wants a number of bytes, got '$threshold'" >&2; exit 2 ;; esac
case "$top" in ''|*[!0-9]*) echo "stack-usage: --top wants a count, got '$top'" >&2; exit 2 ;; esac

objdir="$build/CMakeFiles/prescient_runtime.dir"
if [ ! -d "$objdir" ]; then
  echo "stack-usage: $objdir not found (is '$build' a configured and built prescient build folder?)" >&2
  exit 2
fi

source_dir=""
if [ -f "$build/CMakeCache.txt" ]; then
  source_dir="$(sed -n 's/^prescient_SOURCE_DIR:STATIC=//p' "$build/CMakeCache.txt")"
fi

# Every runtime object must have its .su: an object without one was compiled
# without -fstack-usage and would silently escape the check.
mapfile -t objects < <(find "$objdir" -name '*.o' | sort)
if [ "${#objects[@]}" -eq 0 ]; then
  echo "stack-usage: no runtime objects under $objdir (build the runtime first)" >&2
  exit 2
fi
su_files=()
for o in "${objects[@]}"; do
  su="${o%.o}.su"
  if [ ! -f "$su" ]; then
    echo "stack-usage: $o has no stack usage file ${su##*/} (compiled without -fstack-usage?)" >&2
    exit 2
  fi
  su_files+=("$su")
done

# .su line: <file>:<line>:<column>:<function>\t<bytes>\t<static|dynamic|dynamic,bounded>
# -> bytes \t kind \t function \t location, one per function (largest kept).
table="$(awk -F'\t' -v src="$source_dir" -v objdir="$objdir/" '
  FNR == 1 {
    obj = FILENAME
    if (index(obj, objdir) == 1) obj = substr(obj, length(objdir) + 1)
    sub(/\.su$/, "", obj)
  }
  NF >= 3 {
    if (!match($1, /:[0-9]+:[0-9]+:/)) next
    loc = substr($1, 1, RSTART + RLENGTH - 2)
    fn = substr($1, RSTART + RLENGTH)
    sub(/:[0-9]+$/, "", loc)
    if (src != "" && index(loc, src "/") == 1) loc = substr(loc, length(src) + 2)
    key = fn "\t" loc
    if (!(key in bytes) || $2 + 0 > bytes[key]) { bytes[key] = $2 + 0; kind[key] = $3 }
    if (index(" " objs[key] " ", " " obj " ") == 0) objs[key] = (objs[key] == "" ? obj : objs[key] " " obj)
  }
  END { for (k in bytes) printf "%d\t%s\t%s\t%s\n", bytes[k], kind[k], k, objs[k] }
' "${su_files[@]}" | LC_ALL=C sort -t"$(printf '\t')" -k1,1nr -k3,3)"

if [ -z "$table" ]; then
  echo "stack-usage: the .su files under $objdir list no functions" >&2
  exit 2
fi

nfun="$(printf '%s\n' "$table" | wc -l)"
echo "Stack usage of prescient_runtime ($build): ${#su_files[@]} objects, $nfun functions, threshold $threshold bytes"
echo "top $top by stack bytes:"
# awk reads the whole table (no `head`: its early exit would SIGPIPE printf,
# which pipefail turns into a failure of the script).
printf '%s\n' "$table" | awk -F'\t' -v brief="$brief" -v top="$top" '
  NR > top { next }
  { if (brief) gsub(/ \[with [^]]*\]/, "", $3); printf "  %7d  %-16s %s  (%s)\n", $1, $2, $3, $4 }'
printf '%s\n' "$table" | awk -F'\t' -v brief="$brief" '
  NR > 1 { next }
  { if (brief) gsub(/ \[with [^]]*\]/, "", $3); printf "largest: %d bytes (%s) in %s (%s)\n", $1, $2, $3, $4 }'

status=0
while IFS=$'\t' read -r bytes kind fn loc objs; do
  if [ "$kind" = "dynamic" ]; then
    echo "stack-usage: FAIL: $fn ($loc; compiled in $objs) has unbounded dynamic stack use (alloca or a variable-length array?)" >&2
    status=1
  fi
  if [ "$bytes" -gt "$threshold" ]; then
    echo "stack-usage: FAIL: $fn ($loc; compiled in $objs) uses $bytes bytes of stack, more than the $threshold allowed" >&2
    status=1
  fi
done <<< "$table"
if [ "$status" -eq 0 ]; then
  echo "stack-usage: OK: no unbounded frames, none above $threshold bytes"
fi
exit "$status"
