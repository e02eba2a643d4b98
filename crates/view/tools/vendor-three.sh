#!/usr/bin/env bash
# Rebuild crates/view/vendor/three/three.bundle.min.js from the npm registry (see
# crates/view/vendor/three/VENDORED.md for the versions and the sums it must give).
set -euo pipefail
here="$(cd "$(dirname "$0")/.." && pwd)"
vendor="$here/vendor/three"
work="$(mktemp -d)"
trap 'rm -rf "$work"' EXIT
cd "$work"
npm init -y >/dev/null
npm install --silent --save-exact three@0.188.0 esbuild@0.28.2
cp "$vendor/entry.js" .
npx esbuild entry.js --bundle --minify --format=iife --global-name=THREE \
    --legal-comments=eof --target=es2020 --outfile=three.bundle.min.js
cp three.bundle.min.js "$vendor/three.bundle.min.js"
cp node_modules/three/LICENSE "$vendor/LICENSE"
sha256sum "$vendor/three.bundle.min.js" "$vendor/LICENSE" node_modules/three/build/three.module.js \
    node_modules/three/build/three.core.js node_modules/three/examples/jsm/controls/OrbitControls.js
