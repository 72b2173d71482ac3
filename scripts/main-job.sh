#!/usr/bin/env bash
# The README's main command: installs what is missing, builds (Release) into build/, then runs the main
# job end to end on the paper's two-branch robot and writes everything under out/.
set -euo pipefail
here="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
cd "$here"
M2R_TARGET=m2r bash scripts/build.sh build
m2r=build/bin/m2r
robot=examples/assemblies/two-branch.yaml
out=out/two-branch
mkdir -p "$out"

echo "== validate $robot"
$m2r validate "$robot"
echo "== kinematics at zero and at a sample joint vector"
$m2r kinematics "$robot" --json > "$out/kinematics.json.tmp" && mv "$out/kinematics.json.tmp" "$out/kinematics.json"
$m2r kinematics "$robot" --q 0.3,-0.2,0.4,0,0.2,-0.4 --json > "$out/kinematics-q.json.tmp" \
  && mv "$out/kinematics-q.json.tmp" "$out/kinematics-q.json"
echo "== export"
$m2r export "$robot" --format urdf -o "$out/two-branch.urdf"
$m2r export "$robot" --format mjcf -o "$out/two-branch.xml"
if $m2r draw --help >/dev/null 2>&1; then
  echo "== picture"
  $m2r draw "$robot" --labels -o "$out/two-branch.svg"
fi
if $m2r enumerate --help >/dev/null 2>&1; then
  echo "== topology enumeration, n = 1..6, with its report (docs/enumeration.md)"
  $m2r enumerate --modules 6 --report out/enumeration --no-progress
fi
echo "== dynamics: model at a state, torque check along the paper's trajectory, the paper's example (docs/paper-reproduction.md)"
$m2r model "$robot" --q 0.3,-0.2,0.4,0,0.2,-0.4 --qd 0.1,0.1,0.1,0,-0.1,-0.1 --json > "$out/model.json.tmp" \
  && mv "$out/model.json.tmp" "$out/model.json"
# The paper's setting: held by the base module (the default support is the floor, docs/statics.md).
$m2r check "$robot" --support base --A 0.1,0.1,0.1,0,-0.1,-0.1 --B 0.25,0.25,0.25,0,0.25,0.25 --plot "$out/check" --json \
  > "$out/check.json.tmp" && mv "$out/check.json.tmp" "$out/check.json"
echo "== on the floor: contact statics at rest and its picture with the contact forces (docs/statics.md)"
$m2r check "$robot" --support floor --json > "$out/check-floor.json.tmp" && mv "$out/check-floor.json.tmp" "$out/check-floor.json"
$m2r draw "$robot" --support floor -o "$out/floor.svg"
$m2r paper --out out/paper

# Reconfiguration planning (docs/planner.md): the paper's shapes into one another, then reachable plans from
# scenes of free modules and a caterpillar. Each verdict is printed as m2r plan gives it (a goal may be
# unreachable from the floor: that is an answer, with its reason); every plan produced is replayed by
# m2r replay, and each pair gets its report (out/plans/NAME/index.html).
planned_pairs=()
if $m2r plan --help >/dev/null 2>&1; then
  echo "== reconfiguration planning: plans, replays and reports (docs/planner.md)"
  plan_pair() {  # plan_pair NAME START GOAL
    local name=$1 start=$2 goal=$3 dir=out/plans/$1
    [[ -e $start && -e $goal ]] || { echo "-- $name: $start or $goal not found, skipped"; return; }
    rm -rf "$dir" && mkdir -p "$dir"
    echo "-- $name: $start -> $goal"
    $m2r plan "$start" "$goal" --seed 1 --time-limit 60 --report "$dir" --final "$dir/final.yaml" | sed 's/^/   /'
    if [[ -f $dir/plan.json ]]; then
      local replayed
      if replayed=$($m2r replay "$start" "$dir/plan.json"); then
        echo "   replay: $replayed"
      else
        echo "   REPLAY FAILED: $replayed"
      fi
    fi
    planned_pairs+=("$dir/index.html")
  }
  plan_pair snake-to-quadruped examples/assemblies/snake.yaml examples/assemblies/quadruped.yaml
  plan_pair quadruped-to-two-branch examples/assemblies/quadruped.yaml examples/assemblies/two-branch.yaml
  plan_pair six-free-to-quadruped examples/scenes/six-free.yaml examples/assemblies/quadruped.yaml
  plan_pair caterpillar-to-quadruped examples/scenes/caterpillar.yaml examples/assemblies/quadruped.yaml
fi

echo
echo "Results for the two-branch robot are in $here/$out:"
ls -1 "$out" | sed 's/^/  /'
if [[ -f out/enumeration/index.html ]]; then
  echo "The topology enumeration report (n = 1..6) is $here/out/enumeration/index.html"
fi
echo "The paper reproduction (CSV and plots like Fig. 7-11, claims checked) is in $here/out/paper"
if ((${#planned_pairs[@]})); then
  echo "The reconfiguration plans (verdicts above; plan.json, final.yaml and a report per pair) are in $here/out/plans:"
  for r in "${planned_pairs[@]}"; do echo "  $here/$r"; done
fi
