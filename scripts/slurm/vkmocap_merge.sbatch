#!/usr/bin/env bash
# The merge after a vkmocap job array (vkmocap_array.sbatch):
#   sbatch --dependency=afterany:$jid scripts/slurm/vkmocap_merge.sbatch OUT
# afterany: it runs when every array task has ended, whether it succeeded or
# not, and says what is missing. It fails (exit 1) when any input is not
# complete; OUT/_batch/failed.txt then lists them for a resubmission:
#   sbatch --array=0-1 scripts/slurm/vkmocap_array.sbatch OUT/_batch/failed.txt OUT [the same run options]
#SBATCH --job-name=vkmocap-merge
#SBATCH --output=vkmocap-merge-%j.out
#SBATCH --cpus-per-task=1
set -euo pipefail
if [ $# -ne 1 ]; then
  echo "usage: sbatch --dependency=afterany:JOB $0 OUT" >&2
  exit 2
fi
vkmocap=${VKMOCAP:-}
if [ -z "$vkmocap" ]; then
  if [ -x "${SLURM_SUBMIT_DIR:-.}/build/vkmocap" ]; then vkmocap=${SLURM_SUBMIT_DIR:-.}/build/vkmocap; else vkmocap=vkmocap; fi
fi
exec "$vkmocap" batch --merge --out "$1"
