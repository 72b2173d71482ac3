# Headless Chromium helpers for render tests; source this file from bash.
#   m2r_chromium_screenshot FILE PNG WIDTH HEIGHT   screenshot of FILE (SVG or HTML) at a window size
#   m2r_chromium_dom FILE OUT                       the DOM after load, serialized to OUT
# Both return non-zero when Chromium fails; its stderr goes to PNG.log / OUT.log. Every call uses a fresh
# profile and no network, so nothing outside the file is fetched.
M2R_CHROMIUM=${M2R_CHROMIUM:-$(command -v chromium || command -v chromium-browser || true)}

m2r_chromium_run() {  # m2r_chromium_run LOG ARGS...
  local log=$1 profile rc
  shift
  if [[ -z $M2R_CHROMIUM ]]; then
    echo "chromium not found (scripts/setup-deps.sh installs the Debian package 'chromium')" >"$log"
    return 1
  fi
  profile=$(mktemp -d)
  timeout 120 "$M2R_CHROMIUM" --headless --no-sandbox --disable-gpu --disable-quic --no-first-run \
    --disable-background-networking --disable-component-update --disable-sync --hide-scrollbars \
    --user-data-dir="$profile" "$@" 2>"$log"
  rc=$?
  rm -rf "$profile"
  return $rc
}

m2r_chromium_screenshot() {
  m2r_chromium_run "$2.log" --screenshot="$2" --window-size="$3,$4" "file://$(realpath "$1")" >/dev/null && [[ -s $2 ]]
}

m2r_chromium_dom() {
  m2r_chromium_run "$2.log" --dump-dom "file://$(realpath "$1")" >"$2" && [[ -s $2 ]]
}
