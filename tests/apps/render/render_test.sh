#!/usr/bin/env bash
# Render test of m2r::report (registered with CTest as report_render_chromium):
#   render_test.sh M2R_BIN RENDER_SAMPLES_BIN PNG_STATS_BIN OUT_DIR
# Draws the module and the example assemblies with `m2r draw`, writes a plot and an HTML report with
# m2r_render_samples, opens each in headless Chromium (Debian package `chromium`), and checks the
# screenshots: not blank, the picture fits its viewBox (a clean border, content reaching the margins), every
# module's colours visible, the plot's series drawn; the report's DOM holds its table and pictures.
# Run from the repository root. Screenshots stay in OUT_DIR for a human to look at.
set -uo pipefail
m2r=$1 samples=$2 stats=$3 out=$4
rm -rf "$out" && mkdir -p "$out"
failures=0
fail() { echo "render_test: FAIL: $*"; failures=$((failures + 1)); }

# shellcheck source=chromium.sh
source "$(dirname "${BASH_SOURCE[0]}")/chromium.sh"
if [[ -z $M2R_CHROMIUM ]]; then
  echo "render_test: FAIL: chromium not found (scripts/setup-deps.sh installs the Debian package 'chromium')"
  exit 1
fi

shoot() {  # shoot FILE PNG WIDTH HEIGHT
  m2r_chromium_screenshot "$@" || { fail "no screenshot of $1 (see $2.log)"; return 1; }
}

svg_dim() {  # svg_dim FILE width|height: the root element's attribute, rounded up
  local v
  v=$(grep -o -m1 "<svg[^>]*" "$1" | grep -o "$2=\"[0-9.]*\"" | head -1 | grep -o '[0-9.]*')
  printf '%.0f' "$(echo "$v" | awk '{print ($1 == int($1)) ? $1 : int($1) + 1}')"
}

stat_of() { awk -v k="$1" '$1 == k {print $2}' <<<"$2"; }

# check_picture NAME SVG: screenshot at the SVG's own size and check it.
check_picture() {
  local name=$1 svg=$2 w h png st
  w=$(svg_dim "$svg" width)
  h=$(svg_dim "$svg" height)
  png="$out/$name.png"
  shoot "$svg" "$png" "$w" "$h" || return
  st=$("$stats" "$png") || { fail "$name: cannot read $png"; return; }
  local uniq frac border box
  uniq=$(stat_of unique_colours "$st")
  frac=$(stat_of content_fraction "$st")
  border=$(stat_of border_clean "$st")
  box=$(awk '$1 == "content_box" {print $2, $3, $4, $5}' <<<"$st")
  read -r x0 y0 x1 y1 <<<"$box"
  echo "render_test: $name: ${w}x${h} px, $uniq colours, content $frac of the area, box $box, border clean $border"
  ((uniq >= 40)) || fail "$name: only $uniq colours: blank or flat"
  awk -v f="$frac" 'BEGIN {exit !(f >= 0.03 && f <= 0.92)}' || fail "$name: content covers $frac of the picture"
  [[ $border == 1 ]] || fail "$name: drawing touches the edge of the picture (viewBox too small)"
  ((x0 <= 40 && y0 <= 40 && x1 >= w - 41 && y1 >= h - 41)) ||
    fail "$name: content box $box leaves wide empty margins in ${w}x${h} (viewBox too large)"
}

# check_module_colours NAME SVG: every module's side colours show up in the screenshot.
check_module_colours() {
  local name=$1 svg=$2 png="$out/$1.png"
  local mods
  mods=$(grep -o 'class="face" data-module="[^"]*"' "$svg" | sed 's/.*data-module="//; s/"$//' | sort -u)
  [[ -n $mods ]] || { fail "$name: no faces in $svg"; return; }
  for m in $mods; do
    local args=() total=0
    while read -r c; do args+=(--near "$c" 3); done < <(grep -o "class=\"face\" data-module=\"$m\" data-frame=\"[a-z0-9_]*\" fill=\"#[0-9a-f]*\"" "$svg" | grep -o '#[0-9a-f]*' | sort -u)
    total=$("$stats" "$png" "${args[@]}" | awk '$1 == "near" {s += $3} END {print s + 0}')
    ((total >= 120)) || fail "$name: module $m shows only $total px of its colours"
  done
  echo "render_test: $name: every module's colours are visible ($(wc -w <<<"$mods") modules)"
}

# 1. The module with its frames (the picture of docs/module-model.md).
"$m2r" draw --module-only -o "$out/module.svg" >/dev/null || fail "m2r draw --module-only failed"
check_picture module "$out/module.svg"
check_module_colours module "$out/module.svg"

# 2. The example assemblies.
for f in examples/assemblies/*.yaml; do
  [[ -e $f ]] || continue
  n=$(basename "$f" .yaml)
  "$m2r" draw "$f" -o "$out/$n.svg" >/dev/null || { fail "m2r draw $f failed"; continue; }
  check_picture "$n" "$out/$n.svg"
  check_module_colours "$n" "$out/$n.svg"
done

# 3. A plot, a histogram and an HTML report.
"$samples" "$out" >/dev/null || fail "m2r_render_samples failed"
check_picture plot "$out/plot.svg"
check_picture hist "$out/hist.svg"
series_px=$("$stats" "$out/plot.png" --near '#1f77b4' 40 --near '#ff7f0e' 40 --near '#2ca02c' 40 | awk '$1 == "near" {print $3}')
read -r -d '' s1 s2 s3 <<<"$series_px"
for v in "$s1" "$s2" "$s3"; do ((v >= 150)) || fail "plot: a series colour shows only $v px"; done
echo "render_test: plot: series colours $s1 $s2 $s3 px"

shoot "$out/report.html" "$out/report.png" 1200 1600
st=$("$stats" "$out/report.png")
uniq=$(stat_of unique_colours "$st")
((uniq >= 40)) || fail "report: only $uniq colours in the screenshot"
m2r_chromium_dom "$out/report.html" "$out/report.dom.html" || fail "no DOM of report.html (see $out/report.dom.html.log)"
tables=$(grep -o '<table' "$out/report.dom.html" | wc -l)
svgs=$(grep -o '<svg' "$out/report.dom.html" | wc -l)
pictures=$(ls examples/assemblies/*.yaml 2>/dev/null | wc -l)
echo "render_test: report: $uniq colours; DOM has $tables table(s), $svgs svg(s) ($pictures assembly pictures expected)"
((tables == 1)) || fail "report: expected 1 table in the DOM, found $tables"
((svgs == 2 + pictures)) || fail "report: expected $((2 + pictures)) inline svg pictures, found $svgs"
grep -q '<td class="num">228</td>' "$out/report.dom.html" || fail "report: table cell 228 missing from the DOM"

if ((failures)); then
  echo "render_test: $failures failure(s); screenshots in $out"
  exit 1
fi
echo "render_test: all pictures rendered; screenshots in $out"
