#!/usr/bin/env bash
# A calibration as a Slurm job: one MPI rank per node, each running its share
# of every stage's cases on the node's cores (one case per core; 2 threads a
# case when a stage has fewer cases than cores). Rank 0 runs the stages and
# writes OUT; every rank reads and writes the case cache beside OUT, so OUT's
# parent folder must be on a file system all nodes share.
#
#   sbatch --nodes=4 tools/slurm/calibrate.sbatch scenarios/calibration_table1.toml /shared/runs/table1
#
# Resubmitting the same command after a time-out, a lost node or a cancel
# reruns only the cases not yet in the cache (add --force to replace an OUT
# that an earlier job finished). Progress goes to the job's stderr file.
#SBATCH --job-name=terron-calibrate
#SBATCH --ntasks-per-node=1
#SBATCH --exclusive
#SBATCH --time=08:00:00
#SBATCH --output=terron-calibrate-%j.out
#SBATCH --error=terron-calibrate-%j.err
set -euo pipefail
file="${1:?usage: sbatch tools/slurm/calibrate.sbatch CALIBRATION.toml OUT [terron options]}"
out="${2:?usage: sbatch tools/slurm/calibrate.sbatch CALIBRATION.toml OUT [terron options]}"
shift 2
# Slurm runs a copy of this script: the checkout is where sbatch was called (or TERRON=...).
terron="${TERRON:-$SLURM_SUBMIT_DIR/build/terron}"
# Each rank may use every core of its node (Slurm's binding would give it one).
# Sites whose srun cannot start Open MPI programs (no PMIx) set
# LAUNCH="mpirun --bind-to none --map-by ppr:1:node": Open MPI reads the allocation itself.
launch="${LAUNCH:-srun --cpu-bind=none}"
$launch "$terron" calibrate "$file" -o "$out" "$@"
