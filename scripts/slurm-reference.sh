#!/usr/bin/env bash
# A long reference render split across a Slurm cluster: each task of a job array renders one
# range of every pixel's samples (`trax render --sample-range`), and a job that waits for the
# whole array merges them (`trax merge`). The merged image is, bit for bit, the render of all the
# samples in one go: sample s of a pixel is the same sample whichever task renders it.
#
# Submit (from the directory the outputs go in; the flags after the script go to `trax render`):
#
#   TRAX_SAMPLES_PER_TASK=4096 bash scripts/slurm-reference.sh submit 16 -- \
#       --step 5 --width 32 --height 32 --pass-samples 256 --seed 1
#
# which runs `sbatch --array=0-15` of this script, then a merge job with
# `--dependency=afterok:<array job>`. By hand, the same two steps are
#
#   jobid=$(sbatch --parsable --array=0-15 --export=ALL,TRAX_SAMPLES_PER_TASK=4096 \
#       scripts/slurm-reference.sh -- --step 5 ...)
#   sbatch --dependency=afterok:$jobid \
#       --export=ALL,TRAX_STAGE=merge,TRAX_TASKS=16,TRAX_SAMPLES_PER_TASK=4096 scripts/slurm-reference.sh
#
# Without Slurm (a test, or a workstation), run each task by its id, then the merge:
#
#   for id in 0 1 2; do SLURM_ARRAY_TASK_ID=$id TRAX_SAMPLES_PER_TASK=8 bash scripts/slurm-reference.sh -- FLAGS; done
#   TRAX_STAGE=merge TRAX_TASKS=3 TRAX_SAMPLES_PER_TASK=8 bash scripts/slurm-reference.sh
#
# Environment:
#   TRAX                   the trax binary (default: trax on the PATH)
#   TRAX_SAMPLES_PER_TASK  samples a pixel each task renders (a multiple of --pass-samples), required
#   TRAX_OUT               the output prefix (default: reference): task i writes TRAX_OUT.part-i.*,
#                          the merge TRAX_OUT.accum, .exr, .se.exr and .png
#   TRAX_STAGE             render (default), merge or submit
#   SLURM_ARRAY_TASK_ID    the task's id, 0-based (TRAX_TASK_ID if set instead; Slurm sets it)
#   TRAX_TASKS             tasks in the array (default: SLURM_ARRAY_TASK_COUNT); the merge needs it
#
# In the merge stage the flags after the script go to `trax merge` instead (--tonemap, ...).
#
# A task that was stopped (preempted, time limit) keeps its finished passes in
# TRAX_OUT.part-i.accum; run it again with TRAX_RESUME=1 to continue where it stopped.
#
#SBATCH --job-name=trax-reference
#SBATCH --cpus-per-task=8
#SBATCH --output=trax-reference-%A_%a.log

set -euo pipefail

trax=${TRAX:-trax}
out=${TRAX_OUT:-reference}
stage=${TRAX_STAGE:-render}
per=${TRAX_SAMPLES_PER_TASK:?set TRAX_SAMPLES_PER_TASK, the samples a pixel each task renders}

# an optional "submit N" first, then an optional "--" before the render flags
if [[ ${1:-} == submit ]]; then
    stage=submit
    tasks=${2:?submit needs the number of tasks: submit N -- FLAGS}
    shift 2
fi
if [[ ${1:-} == -- ]]; then
    shift
fi

case $per in
    '' | *[!0-9]*) echo "slurm-reference.sh: TRAX_SAMPLES_PER_TASK=$per is not a whole number" >&2; exit 2 ;;
esac

case $stage in
    render)
        id=${TRAX_TASK_ID:-${SLURM_ARRAY_TASK_ID:?set SLURM_ARRAY_TASK_ID (or TRAX_TASK_ID), the task id from 0}}
        resume=()
        if [[ ${TRAX_RESUME:-0} == 1 ]]; then
            resume=(--resume)
        fi
        exec "$trax" render --quiet "$@" "${resume[@]}" \
            --sample-range "$((id * per))..$(((id + 1) * per))" \
            --output-prefix "$out.part-$id"
        ;;
    merge)
        tasks=${TRAX_TASKS:-${SLURM_ARRAY_TASK_COUNT:?set TRAX_TASKS, the number of tasks to merge}}
        files=()
        for ((id = 0; id < tasks; id++)); do
            files+=("$out.part-$id.accum")
        done
        exec "$trax" merge "${files[@]}" --num-samples "$((tasks * per))" --output-prefix "$out" "$@"
        ;;
    submit)
        script=${BASH_SOURCE[0]}
        jobid=$(sbatch --parsable --array="0-$((tasks - 1))" \
            --export="ALL,TRAX_STAGE=render,TRAX_SAMPLES_PER_TASK=$per,TRAX_OUT=$out,TRAX=$trax" \
            "$script" -- "$@")
        jobid=${jobid%%;*}
        sbatch --parsable --dependency="afterok:$jobid" --job-name=trax-reference-merge \
            --export="ALL,TRAX_STAGE=merge,TRAX_TASKS=$tasks,TRAX_SAMPLES_PER_TASK=$per,TRAX_OUT=$out,TRAX=$trax" \
            "$script"
        echo "submitted: array job $jobid ($tasks tasks of $per samples), then the merge into $out.exr"
        ;;
    *)
        echo "slurm-reference.sh: TRAX_STAGE=$stage: give render, merge or submit" >&2
        exit 2
        ;;
esac
