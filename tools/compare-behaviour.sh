#!/bin/sh
# Behaviour check for refactors: runs every shipped scene (scenes/*.json and
# scenes/studies/*.json when present) and the test-like scenes of
# tools/compare-scenes/ (the paths the shipped scenes do not take: a plug-in
# term, joints in a network, point loads, L-BFGS with and without a symmetry
# cell) with the binary of an earlier commit and
# with the working tree's, one thread each, and compares results.json step by
# step (tools/compare_results.py): lambda, force, energy, negative and zero
# eigenvalues identical or within REL (default 1e-12) relative; residuals and
# constraint violations below the tolerance in both; Newton iterations and
# factorizations side by side.
#
#   tools/compare-behaviour.sh OLD_REV [REL]
set -eu
ROOT=$(cd "$(dirname "$0")/.." && pwd)
OLD=$1
REL=${2:-1e-12}
WORK=$ROOT/target/compare
mkdir -p "$WORK"
if [ ! -d "$WORK/old-src" ]; then
    git -C "$ROOT" worktree add --detach "$WORK/old-src" "$OLD" >/dev/null
else
    git -C "$WORK/old-src" checkout -q --detach "$OLD"
fi
(cd "$WORK/old-src" && CARGO_TARGET_DIR=$WORK/old-target cargo build --release -q)
(cd "$ROOT" && cargo build --release -q)
OLD_BIN=$WORK/old-target/release/rodnet
NEW_BIN=$ROOT/target/release/rodnet
status=0
for scene in "$ROOT"/scenes/*.json "$ROOT"/scenes/studies/*.json "$ROOT"/tools/compare-scenes/*.json; do
    [ -f "$scene" ] || continue
    name=$(basename "$scene" .json)
    rm -rf "$WORK/out-old/$name" "$WORK/out-new/$name"
    "$OLD_BIN" run "$scene" --out "$WORK/out-old/$name" --quiet --threads 1 || true
    "$NEW_BIN" run "$scene" --out "$WORK/out-new/$name" --quiet --threads 1 || true
    python3 "$ROOT/tools/compare_results.py" "$name" \
        "$WORK/out-old/$name/results.json" "$WORK/out-new/$name/results.json" "$REL" || status=1
done
exit $status
