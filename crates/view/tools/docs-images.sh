#!/usr/bin/env bash
# Redraw the 3-D view images in docs/img from the browser path: each page that `softplan view`
# writes, screenshot in headless Chromium (`softplan view --screenshot`; needs `chromium`,
# Debian: apt-get install chromium). Run from anywhere; writes out/ and docs/img/view_*.png.
set -euo pipefail
cd "$(dirname "$0")/../../.."
cargo build --release -p softplan-cli
sp="${CARGO_TARGET_DIR:-target}/release/softplan"
# The paper's line: the experiment's plan (ghost) and its nominal run, mid-motion.
"$sp" experiment line --out out/experiment-line >/dev/null
"$sp" view out/experiment-line --out out/experiment-line/view.html \
    --screenshot docs/img/view_line.png --t 2.5 --camera -50,28 --size 1000x700
# Every shipped robot, bent (chamber colours: the static pressures that hold the configuration).
shot() {
    "$sp" view "robots/$1.toml" --q "$2" --out "out/view-$1.html" \
        --screenshot "docs/img/view_$1.png" --camera iso --size 800x600
}
shot bellows_arm 0.3,-0.3,0.5,0.2,-0.4,0.3
shot tri_chamber_arm 0.4,0.2,-0.5,0.3
shot four_joint_arm 0.3,0.2,-0.3,0.4,0.4,-0.2,0.3,0.3
