#!/usr/bin/env bash
# The render farm's end-to-end test (run by .ci/run): a local one-node Slurm cluster renders a
# small scene in tiles through render-farm.sh, and the frames must equal the one-machine render:
# the PNG byte for byte (cmp), the EXR pixel for pixel (cargo xtask exr-pixels, bit for bit), a
# two-frame orbit too; then a tile that fails and an assembly that fails must each leave no
# image, exit non-zero and name the failed task. Each phase (install, build, start, render,
# stop) is timed and printed. The cluster is stopped by its recorded PIDs on every exit, passed
# or failed (trap), and its folder is $SAHARA_SLURM_DIR when set, else one under this test's
# temporary folder.
set -euo pipefail
cd "$(dirname "${BASH_SOURCE[0]}")/../.."
REPO=$(pwd)
SLURM=$REPO/scripts/slurm
TARGET=${CARGO_TARGET_DIR:-$REPO/target}
RENDER=$TARGET/release/render
XTASK=$TARGET/release/xtask
SCENE=$REPO/assets/example.nff

work=$(mktemp -d "${TMPDIR:-/tmp}/sahara-farm-test.XXXXXX")
# munged, running as the munge user, must reach its folder inside.
chmod 755 "$work"
export SAHARA_SLURM_DIR=${SAHARA_SLURM_DIR:-$work/cluster}
export SAHARA_FARM_POLL=0.5
passed=0
declare -a timings=()

# Microseconds since the epoch.
now() { echo "${EPOCHREALTIME/./}"; }
# Run the rest of the arguments as phase $1, timed.
phase() {
    local name=$1 t0 t1
    shift
    echo "== farm test: $name"
    t0=$(now)
    "$@"
    t1=$(now)
    timings+=("$(printf '%-8s %4d.%d s' "$name" $(((t1 - t0) / 1000000)) \
        $(((t1 - t0) / 100000 % 10)))")
}

print_timings() {
    local t
    echo "== farm test timings"
    for t in "${timings[@]}"; do
        echo "   $t"
    done
}

cluster_up=0
finish() {
    local rc=$?
    if ((cluster_up)); then
        phase stop "$SLURM/local-cluster.sh" stop || rc=1
    fi
    print_timings
    if ((rc == 0)); then
        rm -rf "$work"
        echo "farm: $passed passed, 0 failed"
    else
        echo "farm test FAILED (exit $rc); its files are in $work" >&2
        echo "farm: $passed passed, 1 failed"
    fi
    exit "$rc"
}
trap finish EXIT
# Killed or interrupted is failed (the exit trap then stops the cluster all the same).
trap 'exit 143' TERM
trap 'exit 130' INT

check() {
    echo "   ok: $*"
    passed=$((passed + 1))
}

die() {
    echo "farm test: $*" >&2
    exit 1
}

# The ray and hit counts, traversal steps and intersection tests of statistics file $1, sorted.
counts() {
    {
        sed -n '/"rays"/,/}/p; /"hits"/,/}/p' "$1" | sed 's/,$//' | grep -v '[{}]' | sed 's/^ *//'
        grep -E '"(traversal_steps|intersection_tests)"' "$1" | sed 's/,$//; s/^ *//'
    } | sort
}

# The canonical pixels of EXR $1 into file $2.
exr_pixels() { "$XTASK" exr-pixels "$1" >"$2"; }

farm() { "$SLURM/render-farm.sh" --timeout 600 "$@"; }

start_cluster() {
    cluster_up=1
    "$SLURM/local-cluster.sh" start
    eval "$("$SLURM/local-cluster.sh" env)"
}

render_phase() {
    local o="$work/out" image
    mkdir -p "$o"
    # The one-machine renders, all threads.
    "$RENDER" "$SCENE" -q -o "$o/one.png" --stats "$o/one.json"
    "$RENDER" "$SCENE" -q -o "$o/one.exr"
    "$RENDER" "$SCENE" -q --frames 2 --orbit 40 -o "$o/one_%04d.png"

    image=$(farm "$SCENE" "$o/farm4.png" --tiles 4 --stats)
    [[ $image == "$o/farm4.png" ]] || die "render-farm.sh printed '$image', not $o/farm4.png"
    cmp "$o/one.png" "$o/farm4.png"
    check "4 tiles, 1 thread each: the PNG is the one-machine PNG byte for byte"
    counts "$o/one.json" >"$o/one.counts"
    counts "$o/farm4.json" >"$o/farm4.counts"
    local key
    for key in primary shadow reflection refraction traversal_steps intersection_tests; do
        grep -q "^\"$key\":" "$o/one.counts" || die "one.json lacks the count '$key'"
    done
    cmp "$o/one.counts" "$o/farm4.counts"
    grep -q '"tiles": 4' "$o/farm4.json" || die "farm4.json does not say it sums 4 tiles"
    check "--stats: the 4 tiles' rays, hits, steps and tests sum to the one-machine counts"

    farm "$SCENE" "$o/farm7.exr" --tiles 7 --cpus-per-task 2 >/dev/null
    exr_pixels "$o/one.exr" "$o/one.pixels"
    exr_pixels "$o/farm7.exr" "$o/farm7.pixels"
    cmp "$o/one.pixels" "$o/farm7.pixels"
    check "7 tiles, 2 threads each: the EXR's windows, channels and samples equal bit for bit"
    exr_pixels "$o/farm7.farm/tile-3.exr" "$o/tile3.pixels"
    head -n 1 "$o/tile3.pixels" | grep -q '^exr-pixels display=0,0,320,240 data=' ||
        die "tile 3's EXR does not have the full frame as its display window"
    ! cmp -s <(head -n 1 "$o/tile3.pixels") <(head -n 1 "$o/one.pixels") ||
        die "tile 3's EXR covers the whole frame"
    check "a tile's EXR has the frame as display window and a part of it as data window"

    farm "$SCENE" "$o/farm_%04d.png" --tiles 2 --frames 2 --orbit 40 >"$o/seq.out"
    printf '%s\n' "$o/farm_0000.png" "$o/farm_0001.png" | cmp - "$o/seq.out"
    cmp "$o/one_0000.png" "$o/farm_0000.png"
    cmp "$o/one_0001.png" "$o/farm_0001.png"
    if cmp -s "$o/farm_0000.png" "$o/farm_0001.png"; then
        die "the orbit's two frames are the same"
    fi
    check "an orbit of 2 frames in 2 tiles each: both PNGs equal the one-machine sequence's"

    failure_cases
}

# A render binary that breaks one thing, given as $1: tile 2 gets a bad option, or the
# assembly loses its last tile.
breaker() {
    local path="$work/render-$1"
    case $1 in
        bad-tile)
            cat >"$path" <<EOF
#!/usr/bin/env bash
case " \$* " in *" --tile 2 "*) exec "$RENDER" "\$@" --depth 999 ;; esac
exec "$RENDER" "\$@"
EOF
            ;;
        bad-assembly)
            cat >"$path" <<EOF
#!/usr/bin/env bash
[[ \$1 == assemble ]] && set -- "\${@:1:\$#-1}"
exec "$RENDER" "\$@"
EOF
            ;;
    esac
    chmod +x "$path"
    echo "$path"
}

# Expect render-farm.sh with render binary $1 to fail on $2 (OUT), and its messages to match
# the extended regular expression $3.
expect_failure() {
    local render=$1 out=$2 pattern=$3 rc=0
    shift 3
    farm --render "$render" "$SCENE" "$out" "$@" >"$out.stdout" 2>"$out.stderr" || rc=$?
    sed 's/^/   | /' "$out.stderr"
    ((rc != 0)) || die "render-farm.sh exited 0 although a job failed"
    [[ ! -e $out ]] || die "render-farm.sh left an image $out although a job failed"
    [[ ! -s $out.stdout ]] || die "render-farm.sh printed an image path although a job failed"
    grep -Eq "$pattern" "$out.stderr" || die "render-farm.sh's messages do not match /$pattern/"
}

failure_cases() {
    local o="$work/out"
    expect_failure "$(breaker bad-tile)" "$o/bad-tile.png" \
        'failed tasks of array [0-9]+: 2$' --tiles 4
    grep -q 'task 2 of array [0-9]* (tile 2 of 4): FAILED' "$o/bad-tile.png.stderr" ||
        die "the message does not name task 2 as FAILED"
    grep -q -- '--depth' "$o/bad-tile.png.stderr" || die "the task's error is not shown"
    grep -q 'assembly .* did not run: CANCELLED' "$o/bad-tile.png.stderr" ||
        die "the assembly is not reported cancelled"
    check "a tile given a bad option: non-zero exit, no image, task 2 named with its error"

    expect_failure "$(breaker bad-assembly)" "$o/bad-assembly.png" \
        'failed: the assembly \(job [0-9]+\)' --tiles 3
    grep -q 'missing\|cover' "$o/bad-assembly.png.stderr" ||
        die "the assembly's log end (the missing pixels) is not shown"
    check "an assembly missing a tile: non-zero exit, no image, the assembly named"
}

phase install "$SLURM/local-cluster.sh" install
phase build cargo build --release -q -p render -p xtask
phase start start_cluster
phase render render_phase
