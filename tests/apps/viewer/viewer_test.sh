#!/usr/bin/env bash
# Browser tests of the 3-D viewer's page (registered with CTest as viewer_page_* and viewer_fps_10000):
#   viewer_test.sh NODE VIEW_PAGE_BIN OUT_DIR CASE      CASE: assembly, plan, recording, bad or fps
# Writes viewer data with make_data.mjs, pages with m2r_view_page (viewerPageHtml), and opens each with
# run_page.mjs in headless Chromium (no network): every kind of page becomes ready, is not blank, shows
# each module colour over the area of its boxes seen from above (free modules on a grid), changes when a
# slider moves (setJoint, seek), logs no console error; pages of bad data are refused with a message.
# fps: the frame-rate probe, 10 000 instanced modules playing (logged, never a failure; docs/performance.md).
# Run from the repository root. Screenshots stay in OUT_DIR.
set -uo pipefail
node=$1 page=$2 out=$3 case=$4
here=$(dirname "${BASH_SOURCE[0]}")
rm -rf "$out" && mkdir -p "$out"
failures=0

make_page() {  # make_page NAME KIND N [make_data options]
  local name=$1
  shift
  "$node" "$here/make_data.mjs" "$1" "$2" "$out/$name.json" "${@:3}" || { echo "viewer_test: FAIL: make_data.mjs $*"; return 1; }
  "$page" "$out/$name.json" "$out/$name.html" "$name" || { echo "viewer_test: FAIL: m2r_view_page $name"; return 1; }
}
run() {  # run NAME CHECKS...
  local name=$1
  shift
  "$node" "$here/run_page.mjs" "$out/$name.html" "$out" "$@" || failures=$((failures + 1))
}

case $case in
  assembly)
    make_page assembly4 assembly 4 &&
      run assembly4 --top-areas --colours --save-png --move joint:1:6 --move joint:2:0 --move toggle:labels:1 \
        --move toggle:contacts:0 --move assembly:1 &&
      run assembly4 --fragment 1 --expect assembly:1 ;;
  plan)
    make_page plan4 plan 4 && run plan4 --top-areas --colours --move seek:3.5 --move toggle:paths:0 \
      --text "1:#m2r-action:every module drives" --text "3:#m2r-action:every joint turns" \
      --text "3:#m2r-torque-title:action 2" --text "3:#m2r-actions li.current:every joint turns" \
      --move step-action:-1 --keys &&
      run plan4 --fragment t=2.5 --expect time:2.5 ;;
  recording)
    make_page recording6 recording 6 --frames 30 &&
      run recording6 --top-areas --colours --move seek:2.5 --move toggle:sensors:1 --move toggle:sensors:0 --move toggle:events:0
    make_page recording400 recording 400 --frames 30 && run recording400 --move seek:2.5 ;;
  bad)
    make_page badversion bad-version 2 && run badversion --expect-error "version"
    make_page badformat bad-format 2 && run badformat --expect-error 'format: expected "m2r-view"'
    make_page badtrack bad-track 3 && run badtrack --expect-error "truncated"
    make_page badbody bad-body 3 && run badbody --expect-error "names body 6, not one of 0..5" ;;
  fps) make_page fps10000 recording 10000 --frames 5 --spacing 0.15 && run fps10000 --fps 4 ;;
  *) echo "viewer_test: unknown CASE $case"; exit 2 ;;
esac
if ((failures)); then
  echo "viewer_test: $failures page(s) failed; screenshots in $out"
  exit 1
fi
echo "viewer_test: all pages passed; screenshots in $out"
