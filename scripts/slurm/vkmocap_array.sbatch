#!/usr/bin/env bash
# One shard of a `vkmocap batch` per task of a Slurm job array. On a cluster
# (README: "Many videos on a cluster"), from the folder that holds vkmocap:
#
#   jid=$(sbatch --parsable --array=0-9 scripts/slurm/vkmocap_array.sbatch LIST.txt OUT [run options])
#   sbatch --dependency=afterany:$jid scripts/slurm/vkmocap_merge.sbatch OUT
#
# Task K of N runs `vkmocap batch --shard K/N`: its share of the inputs, each
# into OUT/<name>/. Inputs a task finished are marked done, so a task that
# Slurm requeues (node failure, preemption, `scontrol requeue`) skips them and
# starts the one it was cut off in from scratch. Add --gres=gpu:1 (and your
# partition) to the first sbatch for a GPU per task; without one a task runs
# on the CPU (lavapipe). VKMOCAP names the binary (default: build/vkmocap,
# else vkmocap on PATH); VKMOCAP_DEVICE picks a Vulkan device by index.
#SBATCH --job-name=vkmocap
#SBATCH --requeue
#SBATCH --open-mode=append
#SBATCH --output=vkmocap-%A_%a.out
#SBATCH --cpus-per-task=2
set -euo pipefail
if [ $# -lt 2 ]; then
  echo "usage: sbatch --array=0-(N-1) $0 LIST.txt|DIR OUT [vkmocap run options]" >&2
  exit 2
fi
inputs=$1 out=$2
shift 2
if [ -z "${SLURM_ARRAY_TASK_ID:-}" ] || [ -z "${SLURM_ARRAY_TASK_COUNT:-}" ]; then
  echo "vkmocap_array.sbatch: not an array task: submit it with sbatch --array=0-(N-1)" >&2
  exit 2
fi
vkmocap=${VKMOCAP:-}
if [ -z "$vkmocap" ]; then
  if [ -x "${SLURM_SUBMIT_DIR:-.}/build/vkmocap" ]; then vkmocap=${SLURM_SUBMIT_DIR:-.}/build/vkmocap; else vkmocap=vkmocap; fi
fi
# Compiled pipelines on node-local scratch: the first task on a node fills
# the cache, the others (and requeued tasks there) start warm; nothing is
# written to the shared file system's home folders.
scratch=${SLURM_TMPDIR:-${TMPDIR:-/tmp}}/vkmocap-cache-$(id -u)
mkdir -p "$scratch"
export VKMOCAP_CACHE_DIR=$scratch MESA_SHADER_CACHE_DIR=$scratch/mesa __GL_SHADER_DISK_CACHE_PATH=$scratch/nvidia
echo "vkmocap_array: task ${SLURM_ARRAY_TASK_ID} of ${SLURM_ARRAY_TASK_COUNT} on $(hostname)" \
  "(restart ${SLURM_RESTART_COUNT:-0}; GPUs: ${CUDA_VISIBLE_DEVICES:-none})"
# exec: Slurm's signals (scancel, requeue, the time limit) reach vkmocap,
# which finishes its frame, closes its files and records the input as cut short.
exec "$vkmocap" batch --inputs "$inputs" --out "$out" \
  --shard "${SLURM_ARRAY_TASK_ID}/${SLURM_ARRAY_TASK_COUNT}" "$@"
