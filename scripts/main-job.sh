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
echo "== the 3-D viewer: the robot on the floor with joint sliders and contact forces (docs/viewer.md)"
$m2r view "$robot" -o "$out/view.html"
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
  plan_pair twelve-free-to-two-branch-12 examples/scenes/twelve-free.yaml examples/assemblies/two-branch-12.yaml
fi

# The swarm simulator (docs/swarm.md): every plan above executed by simulated modules with the planar
# physics (Box2D), writing simulation.json (the metrics), recording.jsonl and simulation-final.yaml (the
# scene the simulation ends in; final.yaml is the planner's) beside the plan, and the recording re-checked by
# m2r replay --recording; the twelve-module plan also with the MuJoCo physics (files with a -mujoco suffix);
# then a self-assembly: 60 scattered free modules build 20 three-module caterpillars (out/swarm/).
# A simulation that does not complete and match its goal, or a recording that fails its check, fails the job.
simulated=()
failures=0
echo "== swarm simulation of the plans: planar physics, recordings re-checked (docs/swarm.md)"
check_run() {  # check_run JSON RECORDING: the run completed, matches its goal, and its recording holds
  local json=$1 rec=$2 checked
  if [[ $json != *'"completed":true'* || $json != *'"final_matches_goal":true'* ]]; then
    echo "   SIMULATION DID NOT REACH ITS GOAL"; failures=$((failures + 1))
  fi
  if checked=$($m2r replay --recording "$rec"); then
    echo "   recording: $checked"
  else
    echo "   RECORDING CHECK FAILED: $checked"; failures=$((failures + 1))
  fi
}
simulate_plan() {  # simulate_plan NAME START [PHYSICS SUFFIX]
  local name=$1 start=$2 physics=${3:-planar} suffix=${4:-} dir=out/plans/$1 world
  [[ -f $dir/plan.json ]] || { echo "-- $name: no plan, not simulated"; return; }
  # The world: a scene file is one (every world key is optional); an assembly file is placed as the planner
  # places it (at the origin, yaw 0, on the default floor) by a world that names it.
  if grep -q '^assemblies:' "$start"; then
    world=$start
  else
    world=$dir/world.yaml
    printf 'name: %s\nassemblies:\n  - file: %s\n' "$name" "$here/$start" > "$world"
  fi
  echo "-- $name ($physics): $world with $dir/plan.json"
  local json
  json=$($m2r simulate "$world" --plan "$dir/plan.json" --physics "$physics" --seed 1 --duration 900 \
           --record "$dir/recording$suffix.jsonl" --final "$dir/simulation-final$suffix.yaml" --json)
  printf '%s\n' "$json" > "$dir/simulation$suffix.json.tmp" && mv "$dir/simulation$suffix.json.tmp" "$dir/simulation$suffix.json"
  echo "   $json"
  check_run "$json" "$dir/recording$suffix.jsonl"
  # The recording in the 3-D viewer (docs/viewer.md), beside the plan's viewer (view.html, from m2r plan).
  $m2r view "$dir/recording$suffix.jsonl" -o "$dir/recording$suffix-view.html" | sed 's/^/   /'
  simulated+=("$dir/simulation$suffix.json")
}
simulate_plan snake-to-quadruped examples/assemblies/snake.yaml
simulate_plan quadruped-to-two-branch examples/assemblies/quadruped.yaml
simulate_plan six-free-to-quadruped examples/scenes/six-free.yaml
simulate_plan caterpillar-to-quadruped examples/scenes/caterpillar.yaml
simulate_plan twelve-free-to-two-branch-12 examples/scenes/twelve-free.yaml
# MuJoCo (fidelity, small scenes): the twelve-module plan, its wall-time ratio in simulation-mujoco.json.
simulate_plan twelve-free-to-two-branch-12 examples/scenes/twelve-free.yaml mujoco -mujoco

echo "== self-assembly: 60 scattered free modules build 20 three-module caterpillars (docs/swarm.md)"
mkdir -p out/swarm
$m2r world --random 60 --group 3 --seed 1 -o out/swarm/world.yaml
json=$($m2r simulate out/swarm/world.yaml --seed 1 --duration 900 --record out/swarm/recording.jsonl \
         --final out/swarm/final.yaml --json)
printf '%s\n' "$json" > out/swarm/simulation.json.tmp && mv out/swarm/simulation.json.tmp out/swarm/simulation.json
echo "   $json"
check_run "$json" out/swarm/recording.jsonl
$m2r view out/swarm/recording.jsonl -o out/swarm/view.html | sed 's/^/   /'
simulated+=(out/swarm/simulation.json)

echo
echo "Results for the two-branch robot are in $here/$out:"
ls -1 "$out" | sed 's/^/  /'
if [[ -f out/enumeration/index.html ]]; then
  echo "The topology enumeration report (n = 1..6) is $here/out/enumeration/index.html"
fi
echo "The paper reproduction (CSV and plots like Fig. 7-11, claims checked) is in $here/out/paper"
if ((${#planned_pairs[@]})); then
  echo "The reconfiguration plans (verdicts above; plan.json, final.yaml, a report and its 3-D viewer view.html per pair) are in $here/out/plans:"
  for r in "${planned_pairs[@]}"; do echo "  $here/$r"; done
fi
echo "The 3-D viewer of the two-branch robot is $here/$out/view.html; each recording's is beside it (recording-view.html, out/swarm/view.html)"
if ((${#simulated[@]})); then
  echo "The simulations of the plans (metrics, recordings re-checked by m2r replay --recording, final scenes):"
  for r in "${simulated[@]}"; do echo "  $here/$r"; done
fi
if ((failures)); then
  echo "main job: $failures simulation check(s) failed (above)" >&2
  exit 1
fi
