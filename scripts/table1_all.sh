#!/usr/bin/env bash
# Issue 22's "Done when" command: the nine shipped Table I policies (configs/table1/NAME.yaml, looked
# up by name) evaluated together, 1,000 paired episodes per cell at 0/10/20/30 obstacles, then its
# summary split per variant into docs/results/table1/VARIANT_seed0.json and docs/RESULTS.md's
# Table I rewritten from them. An evaluation's results do not depend on its process layout (chunked
# inference, docs/EVALUATION.md), so RANKS=2 (the default here) gives what one process gives.
# Resumable: run it again after an interruption (apnav eval --resume).
# PROTOCOL=paper: the same under the paper's episode rule (10 s, success on arrival) instead of the
# campaign's (the training's: 15.1 s, success judged at its end), into runs/table1_all_paper,
# docs/results/table1_paper/ and RESULTS.md's section for it.
#   [RANKS=2] [EPISODES=1000] [PROTOCOL=campaign|paper] scripts/table1_all.sh
set -euo pipefail
cd "$(dirname "$0")/.."
ranks=${RANKS:-2}
episodes=${EPISODES:-1000}
protocol=${PROTOCOL:-campaign}
case $protocol in
  campaign) out=runs/table1_all results=docs/results/table1 rule=() ;;
  paper) out=runs/table1_all_paper results=docs/results/table1_paper
         rule=(--set env.success_rule=reach --set env.episode_timeout_s=10) ;;
  *) echo "table1_all.sh: PROTOCOL must be campaign or paper, not '$protocol'" >&2; exit 2 ;;
esac
variants=static,static_fov,static_grid,static_grid_fov,active,active_fov,active_grid,active_grid_fov,active_grid_nt
[[ $ranks =~ ^[1-9][0-9]*$ ]] || { echo "table1_all.sh: RANKS must be a positive whole number, not '$ranks'" >&2; exit 2; }
[[ $episodes =~ ^[1-9][0-9]*$ ]] || { echo "table1_all.sh: EPISODES must be a positive whole number, not '$episodes'" >&2; exit 2; }
bash scripts/build.sh  # incremental: the evaluation runs what the checkout says
export OMP_WAIT_POLICY=PASSIVE
echo 19 > /proc/self/autogroup 2>/dev/null || true  # below interactive work (scripts/table1.sh says why)
launch=()
if (( ranks > 1 )); then
  command -v mpirun > /dev/null || { echo "table1_all.sh: RANKS=$ranks needs mpirun (openmpi-bin)" >&2; exit 2; }
  [[ $(id -u) == 0 ]] && export OMPI_ALLOW_RUN_AS_ROOT=1 OMPI_ALLOW_RUN_AS_ROOT_CONFIRM=1
  launch=(mpirun --bind-to none -np "$ranks")
fi
# Always through apnav eval: a finished evaluation is summarised again (its episodes are kept), and
# one with other parameters (another EPISODES) is refused rather than published.
resume=()
[[ -f $out/eval.json ]] && resume=(--resume)
echo "== $(date +%H:%M) evaluating $variants, $episodes episodes per cell ($out${resume:+, resuming})"
nice "${launch[@]}" build/bin/apnav eval --scenarios "$variants" --obstacles 0,10,20,30 --episodes "$episodes" \
  "${rule[@]}" --threads $(( ranks > 1 ? 1 : $(nproc) )) --no-progress --out "$out" "${resume[@]}"
python3 scripts/table1_split.py "$out/summary.json" "$results"
python3 scripts/update_table1_results.py "$protocol"
echo "== $(date +%H:%M) done: $out/table.md, $results/*_seed0.json, docs/RESULTS.md"
