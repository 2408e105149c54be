#!/usr/bin/env bash
# A gaitopt sweep as a Slurm array job plus a dependent merge job.
#
# Submit from the repository root (the script submits the merge itself):
#   launch_scripts/slurm_sweep.sbatch SWEEP_DIR -- SWEEP_FLAGS...
# e.g.
#   SHARDS=8 launch_scripts/slurm_sweep.sbatch /scratch/vmap -- \
#       --grid speed=0.1:2.0:40 --grid stride_length=0.2:3.0:40 --structures all
#
# Each array task i runs `gaitopt sweep --out SWEEP_DIR/shard-i FLAGS...`;
# its shard i/N comes from SLURM_ARRAY_TASK_ID and SLURM_ARRAY_TASK_COUNT
# (0-based array 0..N-1; in a Kubernetes Indexed Job it would come from
# JOB_COMPLETION_INDEX and GAITOPT_SHARD_COUNT instead). A requeued or
# re-submitted task resumes its shard from the journal (--resume), losing
# only the points that were in flight.
# The merge job (afterany: it also runs when some tasks failed, and then
# reports the missing points and exits 1) writes SWEEP_DIR/merged.
#
# Environment: SHARDS (default 4), CPUS (per task, default 4), TIME (per
# task, default 04:00:00), GAITOPT (binary, default target/release/gaitopt),
# SBATCH_EXTRA (more sbatch flags, e.g. "--partition=short").
set -euo pipefail

if [ -n "${SLURM_ARRAY_TASK_ID:-}" ]; then
    # inside an array task: run this shard
    dir="$1"; shift
    [ "${1:-}" = "--" ] && shift
    # not --quiet: without a terminal the sweep logs a progress line (points
    # done, points/s, ETA) every 30 s into logs/shard-i.out; scancel
    # (SIGTERM) journals what is done and exits 130, a resubmit resumes
    exec "${GAITOPT:?}" sweep --out "$dir/shard-$SLURM_ARRAY_TASK_ID" --resume \
        --threads "${SLURM_CPUS_PER_TASK:-1}" "$@"
fi

if [ $# -lt 1 ]; then
    sed -n '2,20p' "$0"
    exit 2
fi
dir="$1"; shift
[ "${1:-}" = "--" ] && shift
shards="${SHARDS:-4}"
export GAITOPT="${GAITOPT:-$PWD/target/release/gaitopt}"
mkdir -p "$dir/logs"
# shellcheck disable=SC2086
array=$(sbatch --parsable ${SBATCH_EXTRA:-} \
    --job-name=gaitopt-sweep --array="0-$((shards - 1))" \
    --cpus-per-task="${CPUS:-4}" --time="${TIME:-04:00:00}" \
    --output="$dir/logs/shard-%a.out" --export=ALL \
    "$0" "$dir" -- "$@")
shard_dirs=()
for i in $(seq 0 $((shards - 1))); do shard_dirs+=("$dir/shard-$i"); done
# shellcheck disable=SC2086
merge=$(sbatch --parsable ${SBATCH_EXTRA:-} \
    --job-name=gaitopt-sweep-merge --dependency="afterany:$array" \
    --cpus-per-task=1 --time=00:30:00 --output="$dir/logs/merge.out" --export=ALL \
    --wrap="\"$GAITOPT\" sweep merge \"$dir/merged\" ${shard_dirs[*]}")
echo "array job $array ($shards shards), merge job $merge -> $dir/merged"
