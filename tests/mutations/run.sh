#!/bin/sh
# Mutation check: each patch in tests/mutations/ breaks the code one way (a
# sign, a dropped term, a skipped branch); the test named for it in MANIFEST
# must then fail. The patches are applied one at a time to a scratch copy of
# the working tree (never to the tree itself), built with the `mutants`
# profile (release with incremental builds) in target/mutants.
#
#   tests/mutations/run.sh [FILTER]     # only patches whose name contains FILTER
#
# First every named test is run on the unmutated copy and must pass; then each
# patch is applied, its test run, the patch reverted. Prints one line per patch
# (CAUGHT or SURVIVED) and exits 1 if any mutation survived or a baseline failed.
set -u
ROOT=$(cd "$(dirname "$0")/../.." && pwd)
MUT=$ROOT/tests/mutations
SCRATCH=${RODNET_MUTANTS_SRC:-$ROOT/target/mutants-src}
export CARGO_TARGET_DIR=$ROOT/target/mutants
FILTER=${1:-}

mkdir -p "$SCRATCH"
# copy the working tree (tracked and untracked, not ignored), keeping mtimes
# of unchanged files so that the scratch build stays incremental; files gone
# from the tree are removed from the copy
FILES=$(cd "$ROOT" && git ls-files -co --exclude-standard)
echo "$FILES" | while read -r f; do
    [ -f "$ROOT/$f" ] || continue
    mkdir -p "$SCRATCH/$(dirname "$f")"
    cmp -s "$ROOT/$f" "$SCRATCH/$f" || cp -p "$ROOT/$f" "$SCRATCH/$f"
done
(cd "$SCRATCH" && find . -type f -not -name last.log | sed 's|^\./||') | while read -r f; do
    echo "$FILES" | grep -qxF "$f" || rm -f "$SCRATCH/$f"
done

# MANIFEST: one line per mutation: PATCH TARGET TEST
# (TARGET: lib for the library's unit tests, otherwise the tests/ file stem)
entries=$(grep -v '^#' "$MUT/MANIFEST" | grep -v '^[[:space:]]*$' | grep -- "$FILTER")

run_test() { # TARGET TEST
    if [ "$1" = lib ]; then sel="--lib"; else sel="--test $1"; fi
    (cd "$SCRATCH" && cargo test --profile mutants $sel -- --exact "$2") >"$SCRATCH/last.log" 2>&1
}

status=0
echo "$entries" | while read -r patch target test; do
    if ! run_test "$target" "$test"; then
        echo "BASELINE FAILS  $target::$test (see $SCRATCH/last.log)"
        exit 1
    fi
done || status=1
[ $status -eq 0 ] || exit 1

caught=0
survived=0
echo "$entries" | {
while read -r patch target test; do
    if ! (cd "$SCRATCH" && patch -s -p1 <"$MUT/$patch"); then
        echo "DOES NOT APPLY  $patch"
        survived=$((survived + 1))
        continue
    fi
    if run_test "$target" "$test"; then
        echo "SURVIVED  $patch  ($target::$test passed)"
        survived=$((survived + 1))
    elif grep -q "error\[E\|could not compile" "$SCRATCH/last.log"; then
        echo "NO BUILD  $patch  (the mutant does not compile)"
        survived=$((survived + 1))
    else
        echo "CAUGHT    $patch  by $target::$test"
        caught=$((caught + 1))
    fi
    (cd "$SCRATCH" && patch -s -R -p1 <"$MUT/$patch")
done
echo "$caught caught, $survived not caught"
[ "$survived" -eq 0 ]
}
