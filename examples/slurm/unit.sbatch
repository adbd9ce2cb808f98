#!/usr/bin/env bash
#SBATCH --job-name=pongsearch-unit
#SBATCH --cpus-per-task=2
#SBATCH --mem=4G
#SBATCH --time=06:00:00
#SBATCH --output=pongsearch-unit-%A_%a.out
#
# One unit of `pongsearch reproduce`, as a task of a job array: line SLURM_ARRAY_TASK_ID
# (counted from 0) of UNITS, a file of `pongsearch reproduce --list-units` lines. submit.sh
# makes the files and the arrays; by hand, on any machine:
#
#   SLURM_ARRAY_TASK_ID=0 bash examples/slurm/unit.sbatch units.jsonl
#
# A unit whose needs are not done yet is refused (exit 2) and one already done is skipped, so a
# failed array task can simply be resubmitted. PONGSEARCH names the binary (default: on PATH).
set -euo pipefail
units=${1:?usage: unit.sbatch UNITS.jsonl}
task=${SLURM_ARRAY_TASK_ID:?set by sbatch --array, or by hand to run one task}
pongsearch=${PONGSEARCH:-pongsearch}
# The trainers use as many threads as the task has CPUs (results do not depend on it).
export RAYON_NUM_THREADS=${SLURM_CPUS_PER_TASK:-${RAYON_NUM_THREADS:-}}
[ -n "$RAYON_NUM_THREADS" ] || unset RAYON_NUM_THREADS
# The unit's arguments, NUL-separated (a path may hold any character but NUL).
mapfile -d '' -t args < <(python3 -c '
import json, sys
lines = [l for l in open(sys.argv[1], encoding="utf-8") if l.strip()]
task = int(sys.argv[2])
if not 0 <= task < len(lines):
    sys.exit(f"unit.sbatch: task {task} of {sys.argv[1]}, which has {len(lines)} units")
sys.stdout.write("".join(a + "\0" for a in json.loads(lines[task])["args"]))
' "$units" "$task")
[ ${#args[@]} -gt 0 ] || exit 2
exec "$pongsearch" "${args[@]}"
