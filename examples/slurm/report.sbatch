#!/usr/bin/env bash
#SBATCH --job-name=pongsearch-report
#SBATCH --cpus-per-task=1
#SBATCH --mem=2G
#SBATCH --time=00:30:00
#SBATCH --output=pongsearch-report-%j.out
#
# The report of finished units: `pongsearch reproduce [FLAGS…] --from-units ROOT --out OUT`,
# with the FLAGS the units were listed with (--quick, --only …, --seed …).
#
#   bash examples/slurm/report.sbatch ROOT OUT --quick
set -euo pipefail
root=${1:?usage: report.sbatch ROOT OUT [reproduce flags]}
out=${2:?usage: report.sbatch ROOT OUT [reproduce flags]}
shift 2
exec "${PONGSEARCH:-pongsearch}" reproduce "$@" --from-units "$root" --out "$out"
