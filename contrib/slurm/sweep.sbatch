#!/usr/bin/env bash
# One task of a chaoslab batch as a Slurm job array: the arguments are chaoslab's own, a `sweep`
# or an `experiment`, and every task runs its share (items k with k mod N = task index) into the
# same --out folder on a file system all nodes see. chaoslab reads the task from
# SLURM_ARRAY_TASK_ID / SLURM_ARRAY_TASK_COUNT itself; nothing here computes it.
#
#   jid=$(sbatch --parsable --array=0-99 contrib/slurm/sweep.sbatch \
#           sweep swimmer --grid controller.mu_c=0.1:0.4:7 --grid controller.tau_e_cycles=2,5,10 \
#           --seeds 30 --cycles 1500 --out /shared/chaoslab/mu-tau)
#   squeue -j "$jid"                                   # watch; sacct -j "$jid" once done
#   sbatch --dependency=afterok:"$jid" --wrap "chaoslab sweep swimmer … --out /shared/chaoslab/mu-tau --merge"
#
# A task that failed or was cut is resubmitted alone (sbatch --array=17 …): it resumes its own
# shard file. Set CHAOSLAB to the binary's path if it is not on PATH on the nodes.
#SBATCH --job-name=chaoslab
#SBATCH --cpus-per-task=1
#SBATCH --output=chaoslab-%A_%a.out
set -euo pipefail
: "${SLURM_ARRAY_TASK_ID:?submit this script as a job array: sbatch --array=0-N ...}"
# One worker per CPU Slurm gave the task, unless the arguments say otherwise.
extra=(--quiet)
case " $* " in *" --jobs "*) ;; *) extra+=(--jobs "${SLURM_CPUS_PER_TASK:-1}") ;; esac
case " $* " in *" --quiet "*) extra=("${extra[@]:1}") ;; esac
exec "${CHAOSLAB:-chaoslab}" "$@" "${extra[@]}"
