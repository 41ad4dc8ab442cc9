#!/usr/bin/env bash
# Operations of the generated `forward_dynamics_derivatives` against those of
# `forward_dynamics`, from the op counts in the header of each generated
# module (`eomgen generate --functions default,forward_dynamics_derivatives`;
# each shared subexpression counted once per function). Prints a Markdown
# table; the issue-16 target is a ratio of at most 4.
#
#   benches/pinocchio/ops.sh                      # the bundled models/*.toml
#   benches/pinocchio/ops.sh path/to/model.toml   # these model files
#
# EOMGEN=path/to/eomgen uses an existing binary instead of building one
# (CARGO_TARGET_DIR as for cargo).
set -euo pipefail

HERE=$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)
ROOT=$(cd "$HERE/../.." && pwd)
if [ -z "${EOMGEN:-}" ]; then
    (cd "$ROOT" && nice -n 10 cargo build --quiet --release -p eomgen --bin eomgen)
    EOMGEN=${CARGO_TARGET_DIR:-$ROOT/target}/release/eomgen
fi
if [ $# -eq 0 ]; then
    set -- "$ROOT"/models/*.toml
fi

echo "| model | nv | route of forward_dynamics | forward_dynamics ops | forward_dynamics_derivatives ops | ratio |"
echo "|---|---|---|---|---|---|"
for f in "$@"; do
    [ "$(basename "$f")" = Cargo.toml ] && continue
    module=$("$EOMGEN" generate "$f" --functions default,forward_dynamics_derivatives)
    header=$(sed '/^$/q' <<< "$module")
    nv=$(sed -n 's|^// nq = [0-9]*, nv = \([0-9]*\),.*|\1|p' <<< "$header")
    # `forward_dynamics` calls the route the generator chose (direct or recursive).
    route=$(sed -n '/fn forward_dynamics(/,/}/p' <<< "$module" | grep -o 'forward_dynamics_[a-z]*' | head -1)
    total() { sed -n "s|^//   $1 .*(\([0-9]*\) total).*|\1|p" <<< "$header"; }
    fd=$(total "$route") dfd=$(total forward_dynamics_derivatives)
    if [ -z "$fd" ] || [ -z "$dfd" ]; then
        echo "ops.sh: no op counts for $f" >&2
        exit 1
    fi
    printf '| %s | %s | %s | %d | %d | %s |\n' "$(basename "$f" .toml)" "$nv" "${route#forward_dynamics_}" "$fd" "$dfd" \
        "$(awk -v a="$dfd" -v b="$fd" 'BEGIN { printf "%.1fx", a / b }')"
done
