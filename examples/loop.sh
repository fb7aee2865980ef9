#!/bin/sh
# Algorithm 1 of LESAMPLE as a shell loop over the stages: perceive once, then sample a
# hypothesis, plan, execute (Validate after every pick) and fold the observation into the
# belief, until a plan runs to its end; the packed world is then in $dir/state.yaml.
#
#   examples/loop.sh [--scene s1] [--entropy 0.4] [--seed 0] [--sim pybullet|symbolic]
#                    [--dir run] [--rounds 30]
#
# Exit 0 when a plan ran to its end (every object packed), 14 after --rounds rounds without;
# any other stage's error stops the loop with that stage's exit code and its one line.
set -u
scene=s1 entropy=0.4 seed=0 sim=pybullet dir=run rounds=30
lesample=${LESAMPLE:-lesample}
while [ $# -gt 0 ]; do
  case $1 in
    --scene) scene=$2 ;; --entropy) entropy=$2 ;; --seed) seed=$2 ;; --sim) sim=$2 ;;
    --dir) dir=$2 ;; --rounds) rounds=$2 ;;
    *) echo "loop.sh: unknown option $1" >&2; exit 2 ;;
  esac
  shift 2 || { echo "loop.sh: $1 needs a value" >&2; exit 2; }
done
mkdir -p "$dir" || exit 30
$lesample perceive --scene "$scene" --entropy "$entropy" --seed "$seed" -o "$dir/belief.json" || exit
state=$scene
round=1
while [ "$round" -le "$rounds" ]; do
  $lesample sample "$dir/belief.json" --seed $((seed + round)) -o "$dir/problem.pddl" || exit
  $lesample plan "$dir/problem.pddl" -o "$dir/plan.txt" || exit
  $lesample execute "$dir/plan.txt" --state "$state" --sim "$sim" --seed "$seed" \
    -o "$dir/observation.json" --state-out "$dir/state.yaml"
  code=$?
  case $code in
    0|12|13) ;;       # done, a failed Validate, a failed action: fold what was seen
    *) exit $code ;;
  esac
  $lesample update "$dir/belief.json" "$dir/observation.json" -o "$dir/belief.json" || exit
  state=$dir/state.yaml
  if [ "$code" -eq 0 ]; then
    echo "loop.sh: packed in $round rounds; the world is in $dir/state.yaml" >&2
    exit 0
  fi
  round=$((round + 1))
done
echo "loop.sh: not packed after $rounds rounds" >&2
exit 14
