#!/usr/bin/env bash
# Every unit of `pongsearch reproduce` as Slurm job arrays, then the report:
#
#   bash examples/slurm/submit.sh ROOT OUT [reproduce flags: --quick, --only …, --seed …]
#
# ROOT (on a file system every node sees) holds the units' runs; OUT gets the CSVs, plots and
# report. The units are cut into waves (waves.py): a wave's array starts once the wave before
# it has finished (afterok), at most PARALLEL tasks at once (default 16); units that play
# against the real clock get a node to themselves (--exclusive). A last job writes the report.
# PONGSEARCH names the binary (default: on PATH); SBATCH_FLAGS adds flags to every sbatch
# (a partition, an account).
set -euo pipefail
root=${1:?usage: submit.sh ROOT OUT [reproduce flags]}
out=${2:?usage: submit.sh ROOT OUT [reproduce flags]}
shift 2
here=$(cd "$(dirname "$0")" && pwd)
pongsearch=${PONGSEARCH:-pongsearch}
mkdir -p "$root"
"$pongsearch" reproduce "$@" --list-units --units-dir "$root" >"$root/units.jsonl"
mapfile -t waves < <(python3 "$here/waves.py" "$root/units.jsonl" "$root/waves")
read -r -a flags <<<"${SBATCH_FLAGS:-}"
dep=()
for wave in "${waves[@]}"; do
    n=$(grep -c . "$wave")
    alone=()
    case $wave in *-timed.jsonl) alone=(--exclusive) ;; esac
    job=$(sbatch --parsable "${flags[@]}" "${dep[@]}" "${alone[@]}" \
        --array="0-$((n - 1))%${PARALLEL:-16}" "$here/unit.sbatch" "$wave")
    echo "submitted $wave as job $job ($n units)"
    dep=(--dependency="afterok:${job%%;*}")
done
job=$(sbatch --parsable "${flags[@]}" "${dep[@]}" "$here/report.sbatch" "$root" "$out" "$@")
echo "submitted the report as job $job: $out/report.md once every unit is done"
