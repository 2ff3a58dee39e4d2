#!/usr/bin/env bash
# Golden outputs: runs every bundled case and the quick validation campaigns with the binary
# of two revisions and shows every difference between their reports. A change meant to keep
# behaviour (a file moved, a module split) must show none, or explain each.
#
#   validation/golden.sh OLD_REV [NEW_REV]     # NEW_REV defaults to the work tree as it is
#
# Each revision is built in a git worktree under target/golden/ (one shared target folder, so
# the dependencies build once); the outputs go to target/golden/out/{old,new}/ and are compared with
# `diff -r`. Lock files, which name the process that held them, are left out.
# Exit 0 when the outputs are byte-identical, 1 with the differences listed.
set -euo pipefail
cd "$(dirname "$0")/.."
ROOT=$PWD
OLD=${1:?usage: validation/golden.sh OLD_REV [NEW_REV]}
NEW=${2:-WORKTREE}
G=$ROOT/target/golden
mkdir -p "$G"
export CARGO_TARGET_DIR=$G/target

build() { # REV -> path of its binary
    local rev=$1 dir
    if [ "$rev" = WORKTREE ]; then
        dir=$ROOT
    else
        dir=$G/trees/$(git rev-parse --short "$rev")
        if [ ! -d "$dir" ]; then
            git worktree add -f --detach "$dir" "$rev" >/dev/null
        fi
    fi
    (cd "$dir" && cargo build --release --bin spanwind -q)
    local bin=$G/bin-$(basename "$dir")
    cp "$CARGO_TARGET_DIR/release/spanwind" "$bin"
    echo "$bin"
}

suite() { # BIN OUT
    local bin=$1 out=$2 d=data
    rm -rf "$out"
    mkdir -p "$out"
    # Every case: its check, its flutter table (JSON) and its sweep's report folder.
    for c in flat-plate/case.toml typical-section/case.toml box-girder-section/section_case.toml \
        suspension-12-modes/case.toml suspension-12-modes/uniform.toml karkinen-bridge/case.toml \
        raippaluoto-bridge/case.toml karkinen-viv/case.toml; do
        local n=${c//\//_}
        n=${n%.toml}
        "$bin" check "$d/$c" >"$out/$n.check.txt" 2>&1 || true
        "$bin" flutter "$d/$c" --json >"$out/$n.flutter.json" 2>"$out/$n.flutter.err" || true
        "$bin" run "$d/$c" --out "$out/$n.run" >"$out/$n.run.txt" 2>/dev/null || true
    done
    "$bin" viv "$d/karkinen-section/section.toml" --out "$out/viv" >"$out/viv.txt" 2>&1 || true
    "$bin" synth "$d/flat-plate/case.toml" --speed 40 --duration 600 --format bin \
        --out "$out/synth.bin" --check >"$out/synth.txt" 2>&1 || true
    "$bin" rig "$d/karkinen-rig/rig.toml" --speeds 10,20 --repeats 2 --record 3 \
        --out "$out/rig" >/dev/null 2>&1 || true
    "$bin" identify "$out/rig" >"$out/identify.txt" 2>&1 || true
    "$bin" verify "$d/flat-plate/case.toml" --speeds 40 --seeds 8 --record 600 \
        --out "$out/verify" >"$out/verify.txt" 2>&1 || true
    "$bin" validate --out "$out/validate" >"$out/validate.txt" 2>&1 || true
    # Paths of the run folders are printed; make them relative to the output folder.
    find "$out" -name '*.txt' -o -name '*.err' -o -name '*.md' -o -name '*.json' | while read -r f; do
        sed -i "s#$out#OUT#g" "$f"
    done
    find "$out" -name "*.lock" -delete
}

old_bin=$(build "$OLD")
new_bin=$(build "$NEW")
suite "$old_bin" "$G/out/old"
suite "$new_bin" "$G/out/new"
if diff -r "$G/out/old" "$G/out/new" >"$G/diff.txt"; then
    echo "golden outputs of $OLD and $NEW: identical ($(find "$G/out/new" -type f | wc -l) files)"
else
    echo "golden outputs of $OLD and $NEW differ (target/golden/diff.txt):"
    grep -E '^(diff|Only|Binary)' "$G/diff.txt" | sed 's#'"$G"'/out/##g'
    exit 1
fi
