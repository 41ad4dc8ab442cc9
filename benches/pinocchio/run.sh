#!/usr/bin/env bash
# Side by side with Pinocchio: eomgen's generated forward dynamics, mass
# matrix and inverse dynamics against Pinocchio's ABA, CRBA and RNEA (C++,
# -O3) on the bundled models and real URDF robots, same states, one pinned
# core, one run. Optional: not a test, not part of `cargo test`.
#
#   benches/pinocchio/run.sh                 # time; prints a Markdown table
#   benches/pinocchio/run.sh --callgrind     # instructions per call instead (valgrind)
#   benches/pinocchio/run.sh --only ur5,g1   # some models (names as in the table; only
#                                            # these are generated and built)
#   benches/pinocchio/run.sh -- --perturb 1e-6   # arguments after -- go to bench
#                                            # (this one must make every model disagree)
#
# Environment: CARGO_TARGET_DIR (default <repo>/target; outputs go to its
# pinocchio-bench/), EOMGEN_PINOCCHIO_VENV (Python venv holding the `pin`
# and `example-robot-data` wheels; default ~/.cache/eomgen-pinocchio-venv,
# created and filled with pip when missing), BENCH_CPU (core to pin, default
# 1), BENCH_REPS (7), BENCH_STATES (256), BENCH_MIN_MS (per repetition, 40),
# BENCH_CLOCK (thread: the thread's CPU time, default, which leaves out the
# time spent waiting for the core on a shared machine; wall: monotonic).
set -euo pipefail

HERE=$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)
ROOT=$(cd "$HERE/../.." && pwd)
VENV=${EOMGEN_PINOCCHIO_VENV:-$HOME/.cache/eomgen-pinocchio-venv}
TARGET=${CARGO_TARGET_DIR:-$ROOT/target}
OUT=$TARGET/pinocchio-bench
CPU=${BENCH_CPU:-1}
MODE=time
ONLY=()
ONLY_NAMES=
EXTRA=()
COMMAND="benches/pinocchio/run.sh $*"
while [ $# -gt 0 ]; do
    case $1 in
        --callgrind) MODE=callgrind ;;
        --only) ONLY=(--only "$2"); ONLY_NAMES=",$2,"; shift ;;
        --) shift; EXTRA=("$@"); break ;;
        *) echo "run.sh: unknown argument $1 (see the header of $0)" >&2; exit 2 ;;
    esac
    shift
done
mkdir -p "$OUT"
log() { echo "[pinocchio-bench] $*" >&2; }

# 1. Pinocchio and the robots, from PyPI.
PY=$VENV/bin/python
if [ ! -x "$PY" ]; then
    log "creating $VENV"
    python3 -m venv "$VENV"
fi
PREFIX=$("$PY" -c 'import sysconfig; print(sysconfig.get_paths()["purelib"])')/cmeel.prefix
for need in include/pinocchio include/eigen3 lib/libpinocchio_default.so share/example-robot-data/robots; do
    if [ ! -e "$PREFIX/$need" ]; then
        log "pip install pin example-robot-data cmeel-eigen (no $PREFIX/$need)"
        "$VENV/bin/pip" install --quiet pin example-robot-data cmeel-eigen
        break
    fi
done
ROBOTS=$PREFIX/share/example-robot-data/robots
PIN_VERSION=$("$PY" -c 'import pinocchio; print(pinocchio.__version__)')

# 2. The model files: the bundled ones and the imported robots. Written only
# when changed, so that cargo regenerates nothing on a rerun.
log "importing robots"
# EOMGEN=path/to/eomgen uses an existing binary instead of building one.
if [ -z "${EOMGEN:-}" ]; then
    (cd "$ROOT" && nice -n 10 cargo build --quiet -p eomgen --bin eomgen)
    EOMGEN=$TARGET/debug/eomgen
fi
STAGE=$OUT/models.new
rm -rf "$STAGE" && mkdir -p "$STAGE" "$OUT/models"
for f in "$ROOT"/models/*.toml; do
    [ "$(basename "$f")" = Cargo.toml ] || cp "$f" "$STAGE/"
done
: > "$OUT/robots.tsv"
while read -r name base urdf; do
    case $name in ''|'#'*) continue ;; esac
    flag=(); [ "$base" = floating ] && flag=(--floating)
    if "$EOMGEN" import "$ROBOTS/$urdf" -o "$STAGE/$name.toml" --name "$name" --gravity 0,0,-9.81 "${flag[@]}" \
        > "$OUT/import-$name.log" 2>&1; then
        printf '%s\t%s\t%s\timported\n' "$name" "$base" "$urdf" >> "$OUT/robots.tsv"
    else
        reason=$(grep '×' "$OUT/import-$name.log" | tail -1 | sed 's/^[ ]*× *//' | tr '\t' ' ' || true)
        printf '%s\t%s\t%s\trefused: %s\n' "$name" "$base" "$urdf" "$reason" >> "$OUT/robots.tsv"
        rm -f "$STAGE/$name.toml"
        log "import of $name refused (see $OUT/import-$name.log)"
    fi
done < "$HERE/robots.txt"
# With --only, the other models are neither generated nor built (the
# derivatives of a 35-DoF humanoid take a while).
if [ -n "$ONLY_NAMES" ]; then
    for f in "$STAGE"/*.toml; do
        case $ONLY_NAMES in *",$(basename "$f" .toml),"*) ;; *) rm "$f" ;; esac
    done
fi
for f in "$STAGE"/*.toml; do
    cmp -s "$f" "$OUT/models/$(basename "$f")" || cp "$f" "$OUT/models/"
done
for f in "$OUT"/models/*.toml; do
    [ -e "$STAGE/$(basename "$f")" ] || rm "$f"
done

# 3. The eomgen side: generated at build time by eomgen::Builder (crate/build.rs).
log "building the generated models (release)"
[ -e "$HERE/crate/Cargo.lock" ] || cp "$ROOT/Cargo.lock" "$HERE/crate/Cargo.lock"
if ! EOMGEN_BENCH_MODELS=$OUT/models CARGO_TARGET_DIR=$TARGET nice -n 10 \
    cargo build --release --manifest-path "$HERE/crate/Cargo.toml" > "$OUT/cargo.log" 2>&1; then
    tail -n 60 "$OUT/cargo.log" >&2
    log "FAILED: the generated models do not build (full log: $OUT/cargo.log)"
    exit 1
fi
LIB=$TARGET/release/libeomgen_pinocchio_bench.a
# Generation times, and models left out (build.rs: "generation failed<TAB>name<TAB>error").
grep -E 'generated .* in [0-9.]+ s' "$OUT/cargo.log" | sed 's/^warning: [^:]*: //' | sort -u >&2 || true
grep -E 'generation failed' "$OUT/cargo.log" | sed 's/^warning: [^:]*: generation failed.//' | sort -u \
    > "$OUT/generation-failures.tsv" || true
# Models without a Pinocchio counterpart (build.rs: "left out<TAB>name<TAB>reason").
grep -E 'left out' "$OUT/cargo.log" | sed 's/^warning: [^:]*: left out.//' | sort -u > "$OUT/left-out.tsv" || true

# 4. The Pinocchio side: g++ -O3 against the wheel's headers and libraries.
CXXFLAGS=(-std=c++17 -O3 -DNDEBUG -DPINOCCHIO_ENABLE_TEMPLATE_INSTANTIATION
    -DBOOST_MPL_LIMIT_LIST_SIZE=30 -DBOOST_MPL_LIMIT_VECTOR_SIZE=30
    -DBOOST_MPL_CFG_NO_PREPROCESSED_HEADERS -DBOOST_FUSION_INVOKE_MAX_ARITY=12
    -I"$PREFIX/include" -I"$PREFIX/include/eigen3")
OBJ=$OUT/bench.o
STAMP="$(g++ --version | head -1) ${CXXFLAGS[*]}"
if [ ! -e "$OBJ" ] || [ "$HERE/bench.cpp" -nt "$OBJ" ] || [ "$(cat "$OBJ.flags" 2>/dev/null)" != "$STAMP" ]; then
    log "compiling bench.cpp (a few minutes: Pinocchio's headers)"
    nice -n 10 g++ "${CXXFLAGS[@]}" -c "$HERE/bench.cpp" -o "$OBJ"
    echo "$STAMP" > "$OBJ.flags"
fi
g++ "$OBJ" "$LIB" -o "$OUT/bench" -L"$PREFIX/lib" -lpinocchio_default -Wl,-rpath,"$PREFIX/lib" -lpthread -ldl -lm

# 5. Run, pinned, and print the table.
LOAD=$(cut -d' ' -f1-3 /proc/loadavg)
CLOCK=${BENCH_CLOCK:-thread}
ARGS=(--reps "${BENCH_REPS:-7}" --states "${BENCH_STATES:-256}" --min-ms "${BENCH_MIN_MS:-40}" "${ONLY[@]}" "${EXTRA[@]}")
[ "$CLOCK" = wall ] && ARGS+=(--wall)
RESULTS=$OUT/results-$MODE.jsonl
status=0
if [ "$MODE" = callgrind ]; then
    rm -rf "$OUT/callgrind" && mkdir -p "$OUT/callgrind"
    log "running under callgrind"
    valgrind --tool=callgrind --callgrind-out-file="$OUT/callgrind/out.%p" \
        "$OUT/bench" --callgrind --states "${BENCH_STATES:-16}" "${ONLY[@]}" "${EXTRA[@]}" > "$RESULTS" 2> "$OUT/callgrind.log" || status=$?
    grep -E 'DISAGREEMENT|bench:' "$OUT/callgrind.log" >&2 || true
else
    log "timing on core $CPU"
    taskset -c "$CPU" "$OUT/bench" "${ARGS[@]}" > "$RESULTS" || status=$?
fi
"$PY" "$HERE/table.py" --mode "$MODE" --results "$RESULTS" --robots "$OUT/robots.tsv" \
    --generation-failures "$OUT/generation-failures.tsv" --left-out "$OUT/left-out.tsv" \
    --callgrind-dir "$OUT/callgrind" --pinocchio "$PIN_VERSION" --clock "$CLOCK" --load "$LOAD" --cpu "$CPU" \
    --states "${BENCH_STATES:-$([ "$MODE" = callgrind ] && echo 16 || echo 256)}" --command "$COMMAND"
if [ "$status" -ne 0 ]; then
    log "FAILED: bench exited with status $status (a model disagrees with Pinocchio, see above)"
fi
exit "$status"
