#!/usr/bin/env bash
# naming_style_test: one naming style across the runtime's modules (include/,
# src/, generated/): types PascalCase, functions camelCase, constants kName,
# data members, variables and parameters snake_case (private members end in _).
# Exempt: the QP's matrix symbols (H, Aeq, lA, uA: qpOASES-style notation of
# the math, not words).
set -euo pipefail
root=${1:?usage: naming_style.sh SOURCE_DIR | --selftest}
if [ "$root" = --selftest ]; then
  # The check must fail on each kind of camelCase name and pass on snake_case.
  t=$(mktemp -d); trap 'rm -rf "$t"' EXIT
  mkdir -p "$t/include/prescient" "$t/src" "$t/generated/prescient"
  for bad in '  double onsetSpeed = 0.1;' '  int handDims[6];' '  Vector muHat_;' \
             '    const double tStar = t - t0_;' 'void f(const Vector& ticksPerUnit) noexcept;'; do
    printf 'struct S {\n%s\n};\n' "$bad" > "$t/include/prescient/x.hpp"
    if bash "$0" "$t" > /dev/null; then echo "naming_style selftest: not caught: $bad"; exit 1; fi
  done
  printf 'struct S {\n  double onset_speed = 0.1;\n  static constexpr int kTasks = 9;\n  int bestPair(int a_b) const;\n};\n' \
    > "$t/include/prescient/x.hpp"
  bash "$0" "$t" > /dev/null || { echo "naming_style selftest: snake_case rejected"; exit 1; }
  echo "naming_style selftest: ok"; exit 0
fi
cd "$root"
type='(?:[A-Za-z_][A-Za-z0-9_:]*(?:<[^()]*>)?(?:::[A-Za-z_][A-Za-z0-9_]*)*)'
camel='(?!k[A-Z])([a-z][a-z0-9]*[A-Z][A-Za-z0-9]*_?)'
declaration="^\s*(?:(?:static|constexpr|const|inline|mutable)\s+)*${type}[ *&]+${camel}\s*(?:=[^=]|;|\[|\{|,)"
parameter="[(,]\s*(?:const\s+)?${type}[ *&]+${camel}(?=\s*[,)=])"
files=$(find include/prescient src generated/prescient -name '*.hpp' -o -name '*.cpp' | sort)
[ -n "$files" ] || { echo "naming_style: no sources under $root"; exit 1; }
bad=$( { grep -nP "$declaration" $files | grep -vP '^\S+:\d+:\s*(return|using|case|else|typedef)\b' || true;
         grep -nP "$parameter" $files || true; } | grep -vP 'IneqVector lA, uA;' || true)
if [ -n "$bad" ]; then
  echo "naming_style: camelCase data member, variable or parameter (use snake_case):"
  echo "$bad"
  exit 1
fi
echo "naming_style: ok ($(echo $files | wc -w) files)"
