#!/usr/bin/env bash
# Times of the 3-D view (docs/view.md, docs/performance.md "view"): writing
# the page and the glTF of a plan of the vase, and loading the page in
# headless Chromium, each the median of RUNS runs; the page's size.
#
#   bench/view/view_times.sh [FEELGRASP] [RUNS]
#
# FEELGRASP defaults to target/release/feelgrasp; Chromium is optional.
set -euo pipefail
fg="${1:-target/release/feelgrasp}"
runs="${2:-5}"
tmp="$(mktemp -d)"
trap 'rm -rf "$tmp"' EXIT

# The median wall time (s) of `runs` runs of the command given.
median() {
    local times=()
    for _ in $(seq "$runs"); do
        local t0 t1
        t0=$(date +%s.%N)
        "$@" > /dev/null 2>&1
        t1=$(date +%s.%N)
        times+=("$(echo "$t1 - $t0" | bc)")
    done
    printf '%s\n' "${times[@]}" | sort -g | awk '{a[NR]=$1} END {printf "%.3f", a[int((NR+1)/2)]}'
}

"$fg" plan builtin:vase --no-timings --out "$tmp/plan" > /dev/null
"$fg" feel builtin:sphere --no-timings --out "$tmp/felt" > /dev/null
echo "view of the vase's plan (5 grasps, clouds at 4 mm): $(median "$fg" view "$tmp/plan" --out "$tmp/v.html") s"
echo "  page: $(stat -c %s "$tmp/v.html") bytes"
echo "view without the clouds (--workspace none): $(median "$fg" view "$tmp/plan" --out "$tmp/n.html" --workspace none) s"
echo "view with the clouds at 2 mm: $(median "$fg" view "$tmp/plan" --out "$tmp/w.html" --workspace 2mm) s"
echo "  page: $(stat -c %s "$tmp/w.html") bytes"
echo "view of feel's output (3 felt grasps): $(median "$fg" view "$tmp/felt" --out "$tmp/f.html") s"
echo "export gltf (5 grasps): $(median "$fg" export gltf "$tmp/plan" --out "$tmp/v.gltf") s, $(stat -c %s "$tmp/v.gltf") bytes"
echo "export gltf --grasp 1 as glb: $(median "$fg" export gltf "$tmp/plan" --out "$tmp/v.glb" --grasp 1) s, $(stat -c %s "$tmp/v.glb") bytes"
if command -v chromium > /dev/null; then
    load() {
        rm -rf "$tmp/profile"
        chromium --headless --no-sandbox --disable-gpu --disable-background-networking \
            --disable-component-update --disable-sync --no-first-run \
            --use-angle=swiftshader --enable-unsafe-swiftshader --window-size=1280,800 \
            --virtual-time-budget=20000 --user-data-dir="$tmp/profile" --dump-dom "file://$1"
    }
    echo "headless Chromium, start to DOM dumped (the vase's page): $(median load "$tmp/v.html") s"
    echo "headless Chromium, an empty page for comparison: $(echo '<p>x</p>' > "$tmp/e.html"; median load "$tmp/e.html") s"
fi
