#!/usr/bin/env bash
# Mutation testing of the core's formula files with cargo-mutants: every
# operator, constant and return value in system, rigid_body, case, the
# integrators and the paper checks is changed in turn, and the core's tests
# must fail for each change. Too slow for CI (each mutant rebuilds and reruns
# the core's tests); run by hand:
#
#   scripts/mutants.sh                 all formula files
#   scripts/mutants.sh --file checks   one file (a substring of its path)
#   scripts/mutants.sh --list          list the mutants without running them
#
# The summary (caught / missed / unviable / timeouts) goes to
# target/mutants/mutants.out/ and is printed at the end; README.md quotes it.
set -euo pipefail
cd "$(dirname "$0")/.."
export PATH="$HOME/.cargo/bin:$PATH"
if ! command -v cargo-mutants >/dev/null; then
  echo "==> installing cargo-mutants (a few minutes, once)"
  cargo install cargo-mutants --locked --quiet
fi
files=(
  crates/casimir-core/src/dissipation/system.rs
  crates/casimir-core/src/systems/rigid_body.rs
  crates/casimir-core/src/systems/case.rs
  crates/casimir-core/src/integrators/mod.rs
  crates/casimir-core/src/integrators/rk4.rs
  crates/casimir-core/src/integrators/dopri.rs
  crates/casimir-core/src/integrators/gauss.rs
  crates/casimir-core/src/verify/checks/mod.rs
  crates/casimir-core/src/base/expr/mod.rs
  crates/casimir-core/src/base/expr/jet.rs
  crates/casimir-core/src/base/expr/parse.rs
  crates/casimir-core/src/base/expr/poly.rs
  crates/casimir-core/src/base/expr/compile.rs
  crates/casimir-core/src/systems/custom/mod.rs
  crates/casimir-core/src/verify/system_checks.rs
)
list=0
only=""
while [ $# -gt 0 ]; do
  case "$1" in
    --list) list=1; shift ;;
    --file) only="${2:?--file needs a name}"; shift 2 ;;
    -h|--help) sed -n '2,13p' "$0"; exit 0 ;;
    *) echo "scripts/mutants.sh: unknown option '$1' (try --help)" >&2; exit 2 ;;
  esac
done
args=()
for f in "${files[@]}"; do
  if [ -z "$only" ] || [[ "$f" == *"$only"* ]]; then args+=(--file "$f"); fi
done
[ ${#args[@]} -gt 0 ] || { echo "scripts/mutants.sh: no formula file matches '$only'" >&2; exit 2; }
if [ "$list" = 1 ]; then
  exec cargo mutants -p casimir-core "${args[@]}" --list
fi
mkdir -p target/mutants
cargo mutants -p casimir-core "${args[@]}" --output target/mutants \
  --timeout-multiplier 3 --jobs 1 || true
echo "==> summary"
for kind in caught missed unviable timeout; do
  printf "%-9s %s\n" "$kind" "$(wc -l < "target/mutants/mutants.out/$kind.txt" 2>/dev/null || echo 0)"
done
echo "missed mutants (each needs a test, or a reason it is equivalent):"
cat target/mutants/mutants.out/missed.txt 2>/dev/null || true
