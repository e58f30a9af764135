#!/usr/bin/env bash
# A surfdiff ensemble as a Slurm job array: one shard (--shard K/N) per array task, then a merge.
#
# Submit (from a login node; OUT must be on a file system every node sees):
#   scripts/slurm_array.sh submit N OUT INPUTS... [-- ENSEMBLE-OPTIONS...]
#   e.g. scripts/slurm_array.sh submit 64 /scratch/tim_out /data/tim -- --spacing 1.5
# This runs `sbatch --array=1-N` on this script (mode "task") and a merge job that waits for
# the whole array (afterok). Extra sbatch options: SBATCH_ARRAY_ARGS, SBATCH_MERGE_ARGS.
# The binary is $SURFDIFF (default: surfdiff on PATH).
#
# Every task runs with --resume: a task that was killed, timed out or requeued continues its
# own journal (OUT/journal.shardK-of-N.jsonl) when it runs again; resubmitting the same array
# recomputes only what is missing. `surfdiff merge OUT` refuses to build matrices while a pair
# is missing and names the pairs.
#
# Modes run inside Slurm (also usable by hand, with SLURM_ARRAY_TASK_ID/COUNT set):
#   scripts/slurm_array.sh task OUT INPUTS... [-- ENSEMBLE-OPTIONS...]
#   scripts/slurm_array.sh merge OUT
#SBATCH --job-name=surfdiff
#SBATCH --nodes=1
#SBATCH --ntasks=1
#SBATCH --cpus-per-task=16
#SBATCH --time=24:00:00
#SBATCH --requeue
#SBATCH --output=surfdiff-%A_%a.log
set -euo pipefail

SURFDIFF=${SURFDIFF:-surfdiff}
self=$(readlink -f "${BASH_SOURCE[0]}")
usage() {
  sed -n '2,19p' "$self" | sed 's/^# \{0,1\}//' >&2
  exit 2
}
[ $# -ge 1 ] || usage
mode=$1
shift

# Splits "OUT INPUTS... [-- OPTIONS...]" into out, inputs[] and options[].
split_args() {
  [ $# -ge 2 ] || usage
  out=$1
  shift
  inputs=()
  options=()
  while [ $# -gt 0 ] && [ "$1" != "--" ]; do inputs+=("$1"); shift; done
  [ $# -gt 0 ] && shift
  options=("$@")
  [ ${#inputs[@]} -ge 1 ] || usage
}

case "$mode" in
  submit)
    [ $# -ge 3 ] || usage
    n=$1
    shift
    [[ "$n" =~ ^[1-9][0-9]*$ ]] || { echo "slurm_array.sh: N must be a positive integer (got '$n')" >&2; exit 2; }
    split_args "$@"
    mkdir -p "$out"
    # shellcheck disable=SC2086
    array_job=$(sbatch --parsable --array="1-$n" ${SBATCH_ARRAY_ARGS:-} "$self" task "$out" "${inputs[@]}" -- "${options[@]}")
    # shellcheck disable=SC2086
    merge_job=$(sbatch --parsable --dependency="afterok:${array_job%%;*}" --cpus-per-task=1 \
      ${SBATCH_MERGE_ARGS:-} "$self" merge "$out")
    echo "submitted shards as job ${array_job%%;*} (1-$n), merge as job ${merge_job%%;*}; outputs in $out"
    ;;
  task)
    split_args "$@"
    : "${SLURM_ARRAY_TASK_ID:?task mode runs inside a Slurm array (SLURM_ARRAY_TASK_ID unset)}"
    count=${SLURM_ARRAY_TASK_COUNT:?SLURM_ARRAY_TASK_COUNT unset}
    k=$((SLURM_ARRAY_TASK_ID - ${SLURM_ARRAY_TASK_MIN:-1} + 1))
    threads=${SLURM_CPUS_PER_TASK:-0}
    exec "$SURFDIFF" ensemble "${inputs[@]}" -o "$out" --shard "$k/$count" --resume --quiet \
      --threads "$threads" "${options[@]}"
    ;;
  merge)
    [ $# -eq 1 ] || usage
    exec "$SURFDIFF" merge "$1"
    ;;
  *)
    usage
    ;;
esac
