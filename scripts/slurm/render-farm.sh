#!/usr/bin/env bash
# Render one frame, or a sequence, as a Slurm job array of tiles, then assemble the tiles.
#
#   render-farm.sh [options] SCENE OUT --tiles N [--frames F --orbit DEG] [-- RENDER_OPTIONS]
#
# Task I of the array (sbatch --array=0-(F*N-1)) renders tile I%N of frame I/N:
#   render SCENE [--frames F --orbit DEG --frame I/N] --tiles N --tile I%N \
#          --threads $SLURM_CPUS_PER_TASK -o WORK/[f%04d-]tile-(I%N).exr RENDER_OPTIONS
# and one assembly job, submitted with --dependency=afterok:ARRAY --kill-on-invalid-dep=yes so
# that it is cancelled rather than left pending when a tile fails, runs `render assemble` for
# each frame. The script then polls `scontrol show job` (bounded by --timeout) until every job
# has ended, checks each job's JobState and ExitCode (sbatch --wait would return 0 for a
# cancelled job), and prints the image paths, one a line; or names the failed tasks with the
# end of their logs and exits 1, no image written. A sequence (OUT holding one %d or %0Nd, the
# frame number K from 0) is one array of F*N tasks and one assembly job for all its frames;
# --tiles 1 makes it one task per frame.
#
# Options:
#   --tiles N            tiles per frame, near-equal parts as `render --tiles` splits it (required)
#   --frames F --orbit DEG   F frames with the camera turned DEG degrees in all about its target
#   --cpus-per-task C    CPUs per tile task, and so render threads (default 1)
#   --render PATH        the render binary (default $SAHARA_RENDER, else `render` on PATH, else
#                        target/release/render of this checkout)
#   --workdir DIR        tiles, job scripts and logs (default OUT without extension + .farm);
#                        it and every path given must be the same on the compute nodes
#   --stats              each tile writes tile-I.json, each frame's assembly sums them into OUT
#                        with extension .json
#   --sbatch ARG         one more argument for both sbatch calls (repeat), e.g. --sbatch=-pgpu
#   --timeout S          give up after S seconds, cancelling the jobs (default
#                        $SAHARA_FARM_TIMEOUT, else 86400)
#   --poll S             seconds between polls (default $SAHARA_FARM_POLL, else 2)
#
# Exit status: 0 the images written; 1 a task or the assembly failed, or the timeout; 2 bad
# arguments; 130 interrupted (the jobs are cancelled).
set -euo pipefail

PROG="render-farm.sh"
REPO=$(cd "$(dirname "${BASH_SOURCE[0]}")/../.." && pwd)

usage() {
    echo "usage: $PROG [options] SCENE OUT --tiles N [--frames F --orbit DEG] [-- RENDER_OPTIONS]" >&2
    echo "       (the options are described at the top of $0)" >&2
    exit 2
}

bad() {
    echo "$PROG: $*" >&2
    exit 2
}

fail() {
    echo "$PROG: $*" >&2
    exit 1
}

is_count() { [[ $1 =~ ^[1-9][0-9]*$ ]]; }

scene="" out="" tiles="" frames="" orbit="" cpus=1 render="" workdir="" stats=0
timeout="${SAHARA_FARM_TIMEOUT:-86400}" poll="${SAHARA_FARM_POLL:-2}"
sbatch_args=() render_opts=() positional=()
# Options take their value as the next word or after `=`.
while (($#)); do
    arg=$1
    shift
    value=""
    if [[ $arg == --*=* ]]; then
        value=${arg#*=}
        arg=${arg%%=*}
        set -- "$value" "$@"
    fi
    case $arg in
        --tiles | --frames | --orbit | --cpus-per-task | --render | --workdir | --sbatch | \
            --timeout | --poll)
            (($#)) || bad "$arg: expected a value"
            value=$1
            shift
            ;;
    esac
    case $arg in
        --tiles) tiles=$value ;;
        --frames) frames=$value ;;
        --orbit) orbit=$value ;;
        --cpus-per-task) cpus=$value ;;
        --render) render=$value ;;
        --workdir) workdir=$value ;;
        --sbatch) sbatch_args+=("$value") ;;
        --timeout) timeout=$value ;;
        --poll) poll=$value ;;
        --stats) stats=1 ;;
        -h | --help) usage ;;
        --)
            render_opts=("$@")
            break
            ;;
        -*) bad "unknown option $arg (render's options go after --)" ;;
        *) positional+=("$arg") ;;
    esac
done

((${#positional[@]} == 2)) || usage
scene=${positional[0]} out=${positional[1]}
[[ -n $tiles ]] || bad "--tiles N is required (1 renders each frame as one task)"
is_count "$tiles" || bad "--tiles: expected a whole number of at least 1, got '$tiles'"
is_count "$cpus" || bad "--cpus-per-task: expected a whole number of at least 1, got '$cpus'"
is_count "$timeout" || bad "--timeout: expected whole seconds, got '$timeout'"
[[ $poll =~ ^[0-9]+(\.[0-9]+)?$ ]] || bad "--poll: expected seconds, got '$poll'"
if [[ -n $frames || -n $orbit ]]; then
    is_count "$frames" || bad "--frames: expected a whole number of at least 1, got '$frames'"
    [[ $orbit =~ ^-?[0-9]+(\.[0-9]+)?$ ]] || bad "--orbit: expected degrees, got '$orbit'"
    # What render's frame patterns are (crates/render/src/frames.rs): %d, or %0 and digits
    # padding to at most 9 (%04d; %4d, %0d and %010d are not).
    [[ $(basename "$out") =~ ^[^%]*%(0+[0-9])?d[^%]*$ ]] ||
        bad "OUT '$out': a sequence needs one %d or %0Nd (N of 1 to 9) in the file name (e.g." \
            "out_%04d.png)"
fi
for o in "${render_opts[@]}"; do
    case $o in
        -o | --output | --output=* | --tiles | --tiles=* | --tile | --tile=* | --threads | \
            --threads=* | --frame | --frame=* | --frames | --frames=* | --orbit | --orbit=* | \
            --stats | --stats=*)
            bad "RENDER_OPTIONS: $o is set by $PROG (use its own options)"
            ;;
        --crop | --crop=* | --pixel-bounds | --pixel-bounds=*)
            bad "RENDER_OPTIONS: $o cannot be used: each task renders one of $PROG's --tiles," \
                "and the frame is assembled whole"
            ;;
    esac
done
case $out in
    *.png | *.exr) ;;
    *) bad "OUT '$out': expected a .png or .exr file" ;;
esac
[[ -r $scene && -f $scene ]] || bad "SCENE '$scene': no such readable file"
[[ -d $(dirname "$out") ]] || bad "OUT '$out': its folder does not exist"

# The render binary, as an absolute path: the jobs may start in another folder.
render=${render:-${SAHARA_RENDER:-}}
if [[ -z $render ]]; then
    render=$(command -v render || true)
    [[ -n $render ]] || render=$REPO/target/release/render
fi
[[ $render == */* ]] || render=$(command -v "$render" || echo "$render")
[[ -x $render && -f $render ]] ||
    bad "render binary '$render' is not an executable file (set --render or SAHARA_RENDER)"
render=$(readlink -f "$render")
scene=$(readlink -f "$scene")
out="$(readlink -f "$(dirname "$out")")/$(basename "$out")"
if [[ -z $workdir ]]; then
    workdir=${out%.*}
    [[ $workdir =~ ^(.*)%0?[0-9]*d(.*)$ ]] && workdir=${BASH_REMATCH[1]}${BASH_REMATCH[2]}
    workdir+=.farm
fi
mkdir -p "$workdir" || bad "--workdir '$workdir': cannot create it"
workdir=$(readlink -f "$workdir")
command -v sbatch >/dev/null || fail "sbatch not found: is this a Slurm submit host?"

# The frames: their image paths and their tiles' folders.
nframes=${frames:-1}
images=() tile_prefix=()
for ((k = 0; k < nframes; k++)); do
    if [[ -n $frames ]]; then
        name=$(basename "$out")
        # shellcheck disable=SC2059 # the pattern is the user's, checked above to be one %d.
        printf -v name "$name" "$k"
        images+=("$(dirname "$out")/$name")
        printf -v prefix '%s/f%04d-' "$workdir" "$k"
    else
        images+=("$out")
        prefix=$workdir/
    fi
    tile_prefix+=("$prefix")
done
ntasks=$((nframes * tiles))

# A fresh work folder: no tile or log of an earlier run may be taken for this one's.
rm -rf "$workdir/log"
rm -f "$workdir"/tile-*.exr "$workdir"/tile-*.json "$workdir"/f[0-9]*-tile-*.{exr,json}
mkdir -p "$workdir/log"

q() { printf '%q' "$1"; }
# Each argument quoted for the shell, each after a space (nothing for none).
qargs() {
    local a
    for a in "$@"; do
        printf ' %q' "$a"
    done
}

# The job scripts: what is in single quotes is for the job's shell to expand.
# shellcheck disable=SC2016
{
    echo '#!/usr/bin/env bash'
    echo "# A tile task of $PROG: task I renders tile I%$tiles of frame I/$tiles."
    echo 'set -eu'
    echo 't=$SLURM_ARRAY_TASK_ID'
    echo "frame=\$((t / $tiles)) tile=\$((t % $tiles))"
    if [[ -n $frames ]]; then
        # render puts the frame's number in place of %04d.
        echo "tile_out=$(q "$workdir")/f%04d-tile-\$tile.exr"
        seq=(--frames "$frames" --orbit "$orbit")
        seq_frame='--frame "$frame" '
    else
        echo "tile_out=$(q "$workdir")/tile-\$tile.exr"
        seq=()
        seq_frame=''
    fi
    stats_arg=''
    ((stats)) && stats_arg='--stats "${tile_out%.exr}.json" '
    echo "exec $(q "$render") $(q "$scene")$(qargs "${seq[@]}") ${seq_frame}--tiles $tiles \\"
    echo "    --tile \"\$tile\" --threads \"\${SLURM_CPUS_PER_TASK:-1}\" -o \"\$tile_out\" ${stats_arg}\\"
    echo "   $(qargs "${render_opts[@]}")"
} >"$workdir/tile.sbatch"

{
    echo '#!/usr/bin/env bash'
    echo "# The assembly job of $PROG: each frame from its $tiles tile EXRs."
    echo 'set -eu'
    for ((k = 0; k < nframes; k++)); do
        stats_arg=''
        ((stats)) && stats_arg=" --stats $(q "${images[k]%.*}.json")"
        printf '%q assemble -o %q%s' "$render" "${images[k]}" "$stats_arg"
        for ((i = 0; i < tiles; i++)); do
            printf ' %q' "${tile_prefix[k]}tile-$i.exr"
        done
        echo
    done
} >"$workdir/assemble.sbatch"

array="" assembly=""
cancel_all() {
    local ids=()
    [[ -n $array ]] && ids+=("$array")
    [[ -n $assembly ]] && ids+=("$assembly")
    if ((${#ids[@]})); then
        scancel "${ids[@]}" 2>/dev/null || true
    fi
}
trap 'cancel_all; echo "$PROG: interrupted: cancelled jobs ${array:-} ${assembly:-}" >&2; exit 130' INT TERM

submitted=$(sbatch --parsable --job-name=sahara-tiles --array="0-$((ntasks - 1))" \
    --cpus-per-task="$cpus" --ntasks=1 --chdir="$workdir" --output="$workdir/log/tile-%a.log" \
    "${sbatch_args[@]}" "$workdir/tile.sbatch") || fail "sbatch refused the tile array"
array=${submitted%%;*}
submitted=$(sbatch --parsable --job-name=sahara-assemble --dependency="afterok:$array" \
    --kill-on-invalid-dep=yes --cpus-per-task=1 --ntasks=1 --chdir="$workdir" \
    --output="$workdir/log/assemble.log" "${sbatch_args[@]}" "$workdir/assemble.sbatch") ||
    { cancel_all; fail "sbatch refused the assembly job (tile array $array cancelled)"; }
assembly=${submitted%%;*}
echo "$PROG: job array $array ($ntasks tasks: $nframes frame(s) x $tiles tile(s)," \
    "$cpus CPU(s) each), assembly job $assembly; work folder $workdir" >&2

# The last state seen of each task and of the assembly: JobState, ExitCode and Reason.
declare -A state=() code=() reason=()
terminal() {
    case $1 in
        COMPLETED | FAILED | CANCELLED | TIMEOUT | NODE_FAIL | OUT_OF_MEMORY | PREEMPTED | \
            BOOT_FAIL | DEADLINE | UNKNOWN*) return 0 ;;
    esac
    return 1
}

# Read the records of job $1 into state/code/reason under the key of each (the array task id,
# or "assembly" for $2). A record that is gone (past MinJobAge, or the controller restarted)
# falls back to sacct where the cluster keeps accounting.
read_job() {
    local job=$1 key=$2 text line id
    if text=$(scontrol show job -o "$job" 2>/dev/null) && [[ -n $text ]]; then
        while IFS= read -r line; do
            if [[ $key == tasks ]]; then
                [[ $line =~ \ ArrayTaskId=([0-9]+)\  ]] || continue # a pending range
                id=${BASH_REMATCH[1]}
            else
                id=$key
            fi
            [[ $line =~ \ JobState=([A-Z_]+) ]] && state[$id]=${BASH_REMATCH[1]}
            [[ $line =~ \ ExitCode=([0-9:]+) ]] && code[$id]=${BASH_REMATCH[1]}
            [[ $line =~ \ Reason=([^ ]+) ]] && reason[$id]=${BASH_REMATCH[1]}
        done <<<"$text"
        return
    fi
    if text=$(sacct -n -X -P -j "$job" -o JobID,State,ExitCode 2>/dev/null) && [[ -n $text ]]; then
        while IFS='|' read -r id st ec; do
            if [[ $key == tasks ]]; then
                [[ $id =~ _([0-9]+)$ ]] || continue
                id=${BASH_REMATCH[1]}
            else
                id=$key
            fi
            state[$id]=${st%% *} code[$id]=$ec reason[$id]=sacct
        done <<<"$text"
        return
    fi
    # Neither knows the job any more: whatever was not seen ending is unknown.
    if [[ $key == tasks ]]; then
        for ((id = 0; id < ntasks; id++)); do
            terminal "${state[$id]:-PENDING}" || state[$id]=UNKNOWN reason[$id]=record-gone
        done
    else
        terminal "${state[$key]:-PENDING}" || state[$key]=UNKNOWN reason[$key]=record-gone
    fi
}

ok() { [[ ${state[$1]:-} == COMPLETED && ${code[$1]:-} == 0:0 ]]; }

start=$SECONDS
while :; do
    read_job "$array" tasks
    read_job "$assembly" assembly
    terminal "${state[assembly]:-PENDING}" && break
    tiles_done=1 tiles_failed=0
    for ((i = 0; i < ntasks; i++)); do
        s=${state[$i]:-PENDING}
        terminal "$s" || tiles_done=0
        terminal "$s" && ! ok "$i" && tiles_failed=1
    done
    # A scheduler that ignores --kill-on-invalid-dep leaves the assembly pending for ever.
    if ((tiles_done && tiles_failed)) || [[ ${reason[assembly]:-} == DependencyNeverSatisfied ]]; then
        scancel "$assembly" 2>/dev/null || true
        state[assembly]=CANCELLED reason[assembly]=DependencyNeverSatisfied
        break
    fi
    if ((SECONDS - start >= timeout)); then
        cancel_all
        pending=()
        for ((i = 0; i < ntasks; i++)); do
            terminal "${state[$i]:-PENDING}" || pending+=("$i")
        done
        fail "timed out after $timeout s: cancelled array $array and assembly $assembly;" \
            "tasks not finished: ${pending[*]:-none} (the assembly had not run)"
    fi
    sleep "$poll"
done
trap - INT TERM

# The task's log, last lines, indented.
log_tail() {
    [[ -f $1 ]] || { echo "    (no log at $1)"; return; }
    tail -n 5 "$1" | sed 's/^/    /'
}

failed=()
for ((i = 0; i < ntasks; i++)); do
    ok "$i" && continue
    failed+=("$i")
    what="tile $((i % tiles)) of $tiles"
    [[ -n $frames ]] && what+=", frame $((i / tiles))"
    echo "$PROG: task $i of array $array ($what): ${state[$i]:-UNKNOWN}, exit code" \
        "${code[$i]:-?} (${reason[$i]:-?}); $workdir/log/tile-$i.log ends:" >&2
    log_tail "$workdir/log/tile-$i.log" >&2
done
if ((${#failed[@]})); then
    echo "$PROG: the assembly (job $assembly) did not run: ${state[assembly]:-?}" \
        "(${reason[assembly]:-?}); no image written" >&2
    fail "failed tasks of array $array: ${failed[*]}"
fi
if ! ok assembly; then
    echo "$PROG: the assembly (job $assembly): ${state[assembly]:-UNKNOWN}, exit code" \
        "${code[assembly]:-?} (${reason[assembly]:-?}); $workdir/log/assemble.log ends:" >&2
    log_tail "$workdir/log/assemble.log" >&2
    fail "failed: the assembly (job $assembly)"
fi
for image in "${images[@]}"; do
    [[ -f $image ]] || fail "the assembly (job $assembly) ended well but wrote no $image"
done
echo "$PROG: done in $((SECONDS - start)) s" >&2
printf '%s\n' "${images[@]}"
