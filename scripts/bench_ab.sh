#!/usr/bin/env bash
# Same-run A/B of the library benches: an older commit against the working tree, each on
# its fastest code path and on the baseline path, alternated round by round so that the
# machine's drift falls on both sides alike.
#
#   scripts/bench_ab.sh OLD_COMMIT [ROUNDS] [OUT]
#
# OLD_COMMIT is checked out in target/bench-ab/old (a git worktree) and its benches are
# built there; the working tree's are built in target/. OUT (default
# target/bench-ab/raw.txt) collects divan's output, one block per variant, bench file and
# round; `python3 scripts/bench_ab_table.py OUT` turns it into the medians and ratios.
#
# The baseline path of the working tree is forced with HEXABOT_KERNEL=baseline. An older
# commit without that variable runs its own choice twice; give it a second checkout
# patched to its baseline as OLD_BASE_TARGET (a target directory) to compare baselines.
# AB_FILTER (optional) holds divan name filters, space-separated, passed to every bench
# file: only benchmarks whose name contains one of them run (fewer, so more rounds fit).
set -euo pipefail
old=${1:?usage: scripts/bench_ab.sh OLD_COMMIT [ROUNDS] [OUT]}
rounds=${2:-5}
root=$(git rev-parse --show-toplevel)
out=${3:-$root/target/bench-ab/raw.txt}
benches="kinematics control dynamics gait ik"
mkdir -p "$root/target/bench-ab"
if [ ! -d "$root/target/bench-ab/old" ]; then
    git -C "$root" worktree add --detach "$root/target/bench-ab/old" "$old"
else
    git -C "$root/target/bench-ab/old" checkout --detach "$old"
fi
(cd "$root/target/bench-ab/old" && cargo bench -p hexabot --no-run)
(cd "$root" && cargo bench -p hexabot --no-run)
declare -A dir=([old]="$root/target/bench-ab/old/target" [new]="$root/target" [newbase]="$root/target")
[ -n "${OLD_BASE_TARGET:-}" ] && dir[oldbase]=$OLD_BASE_TARGET
bin() { ls -t "$1"/release/deps/"$2"-* | grep -v '\.d$' | head -1; }
: > "$out"
for r in $(seq 1 "$rounds"); do
    variants="${!dir[*]}"
    [ $((r % 2)) = 0 ] && variants=$(echo "$variants" | tr ' ' '\n' | tac | tr '\n' ' ')
    for v in $variants; do
        for b in $benches; do
            echo "### variant=$v bench=$b round=$r" >> "$out"
            # shellcheck disable=SC2086 # the filters are words
            if [ "$v" = newbase ]; then
                HEXABOT_KERNEL=baseline "$(bin "${dir[$v]}" "$b")" --bench ${AB_FILTER:-} >> "$out" 2>&1
            else
                "$(bin "${dir[$v]}" "$b")" --bench ${AB_FILTER:-} >> "$out" 2>&1
            fi
        done
    done
    echo "round $r of $rounds done" >&2
done
echo "raw output: $out" >&2
