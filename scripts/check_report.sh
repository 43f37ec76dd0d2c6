#!/usr/bin/env bash
# Renders an fdi HTML report to a PNG screenshot with headless Chromium, to look at the page
# without a desktop. Installs nothing: when /usr/bin/chromium is missing it says so and exits 0
# (install it with `apt-get install -y chromium`).
#
# usage: scripts/check_report.sh REPORT.html [OUT.png] [WIDTHxHEIGHT]
#   OUT.png defaults to REPORT.png next to the report; the window defaults to 1400x4000.
set -euo pipefail

if [[ $# -lt 1 || $# -gt 3 ]]; then
    echo "usage: $0 REPORT.html [OUT.png] [WIDTHxHEIGHT]" >&2
    exit 2
fi
report=$1
out=${2:-${report%.html}.png}
size=${3:-1400x4000}
if [[ ! -f $report ]]; then
    echo "error: no such file: $report" >&2
    exit 2
fi
if [[ ! $size =~ ^[0-9]+x[0-9]+$ ]]; then
    echo "error: window size must look like 1400x4000, got: $size" >&2
    exit 2
fi
chromium=/usr/bin/chromium
if [[ ! -x $chromium ]]; then
    echo "note: $chromium not found; skipping the screenshot (apt-get install -y chromium)" >&2
    exit 0
fi

abs_report=$(cd "$(dirname "$report")" && pwd)/$(basename "$report")
abs_out=$(cd "$(dirname "$out")" && pwd)/$(basename "$out")
profile=$(mktemp -d)
trap 'rm -rf "$profile"' EXIT

# No network and no background services: the page must render from the file alone.
"$chromium" --headless --no-sandbox --disable-gpu --disable-quic --no-first-run \
    --disable-background-networking --disable-component-update --disable-sync \
    --user-data-dir="$profile" --hide-scrollbars \
    --screenshot="$abs_out" --window-size="${size/x/,}" "file://$abs_report" >/dev/null 2>&1 || {
    echo "error: chromium failed to render $abs_report" >&2
    exit 1
}
if [[ ! -s $abs_out ]]; then
    echo "error: chromium wrote no screenshot to $abs_out" >&2
    exit 1
fi
echo "$abs_out"
