#!/usr/bin/env bash
# Regenerates every picture in docs/images/: the module with its frames (module.svg, module.png) and one
# drawing per example assembly (examples/assemblies/NAME.yaml -> docs/images/NAME.svg), plus the two-branch
# robot with its joints turned, two assemblies resting on the floor with their contact forces, and docking from
# the floor (floor-docking.svg). PNG copies need headless Chromium (Debian package `chromium`).
#   scripts/draw-docs.sh [M2R_BIN]        (default: build/bin/m2r; build it first, see README)
set -euo pipefail
cd "$(dirname "$0")/.."
m2r=${1:-build/bin/m2r}
if [[ ! -x $m2r ]]; then
  echo "draw-docs: $m2r not found; build the CLI first (README) or pass its path" >&2
  exit 2
fi
out=docs/images
mkdir -p "$out"

"$m2r" draw --module-only -o "$out/module.svg"
for f in examples/assemblies/*.yaml; do
  "$m2r" draw "$f" -o "$out/$(basename "$f" .yaml).svg"
done
if [[ -e examples/assemblies/two-branch.yaml ]]; then
  # The paper's motion family at one instant: branch 2's motor angles opposite to branch 1's (q5 = -q2,
  # q6 = -q3), q4 = 0; joint 5's axis points opposite to joint 2's, so both columns lean the same way.
  "$m2r" draw examples/assemblies/two-branch.yaml --q 0.35,0.3,0.25,0,-0.3,-0.25 --view 1,1,1 --view=-1,0.25,0.2 \
    --title "two-branch, joints turned (q = 0.35, 0.3, 0.25, 0, -0.3, -0.25 rad)" -o "$out/two-branch-turned.svg"
fi

# Resting on the floor with the contact forces of the statics LP (docs/statics.md): the two-branch robot with
# m5's joint at 1.5 rad, seen from two sides, and the ring.
if [[ -e examples/assemblies/two-branch.yaml ]]; then
  "$m2r" draw examples/assemblies/two-branch.yaml --support floor --q 0,0,0,0,1.5,0 --view=1,-2,0.5 --view=-2,-1,0.5 \
    --title "two-branch on the floor, q5 = 1.5 rad: contact forces of m2r check" -o "$out/two-branch-floor.svg"
fi
if [[ -e examples/assemblies/ring.yaml ]]; then
  "$m2r" draw examples/assemblies/ring.yaml --support floor --view=1,-2,0.6 \
    --title "ring on the floor: contact forces, the closing dock's wrench solved for" -o "$out/ring-floor.svg"
fi

# Docking from the floor (docs/planner.md): one upright module on the floor, a free module at the pre-dock
# pose in front of its C3, the face normal, and the docked result with the N it gives, drawn by m2r docks.
if "$m2r" docks --help >/dev/null 2>&1; then
  scene=$(mktemp --suffix=.yaml)
  cat >"$scene" <<'SCENE'
name: floor-docking
floor: {size: [1, 1]}
assemblies:
  - {assembly: {name: target, modules: [m1]}, pose: {x: 0, y: 0, yaw: 0}}
SCENE
  "$m2r" docks "$scene" --face m1:C3 -o "$out/floor-docking.svg" >/dev/null
  rm -f "$scene"
fi

# PNG copy of the module picture for viewers that do not show SVG.
browser=$(command -v chromium || true)
if [[ -n $browser ]]; then
  svg=$out/module.svg
  w=$(grep -o -m1 '<svg[^>]*' "$svg" | grep -o 'width="[0-9]*"' | grep -o '[0-9]*')
  h=$(grep -o -m1 '<svg[^>]*' "$svg" | grep -o 'height="[0-9]*"' | grep -o '[0-9]*')
  profile=$(mktemp -d)
  timeout 120 "$browser" --headless --no-sandbox --disable-gpu --disable-quic --no-first-run \
    --disable-background-networking --disable-component-update --disable-sync --hide-scrollbars \
    --user-data-dir="$profile" --screenshot="$out/module.png" --window-size="$w,$h" "file://$PWD/$svg" >/dev/null 2>&1
  rm -rf "$profile"
else
  echo "draw-docs: chromium not found, $out/module.png not updated" >&2
fi
echo "draw-docs: pictures in $out/:"
ls -1 "$out"
