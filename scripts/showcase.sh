#!/usr/bin/env bash
# Regenerates renders/showcase/ (the README's images) from the shipped scenarios, in one command:
#   bash scripts/showcase.sh            (after bootstrap; uses ./build/flockbox, or $FLOCKBOX)
# Each image is written next to its final name and renamed into place, so a failed run leaves the
# previous showcase intact.
set -euo pipefail
root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
bin="${FLOCKBOX:-$root/build/flockbox}"
out="$root/renders/showcase"
[ -x "$bin" ] || { echo "showcase: $bin not found; build first (bash scripts/bootstrap.sh)" >&2; exit 2; }
tmp="$(mktemp -d)"
trap 'rm -rf "$tmp"' EXIT
mkdir -p "$out"

put() {  # put SRC NAME: copy into renders/showcase/NAME atomically
  cp "$1" "$out/.$2.tmp" && mv "$out/.$2.tmp" "$out/$2"
  echo "showcase: $out/$2"
}

for s in default clutter_forest clutter_corridor clutter_flock50; do
  "$bin" run "$root/assets/scenarios/$s.json" --out "$tmp/$s" --quiet
  put "$tmp/$s/final.png" "${s}_final.png"
done
# The default flock on its way: frames at 0, 5, 10 and 15 s (every 500 steps of dt = 0.01 s).
"$bin" run "$root/assets/scenarios/default.json" --out "$tmp/default_frames" --quiet --no-plots --frames --every 500 --size 600x600
for k in 0 1 2 3; do put "$tmp/default_frames/frames/frame_00000$k.png" "default_t$((k * 5))s.png"; done
put "$tmp/clutter_flock50/plots/mu_ij.png" clutter_flock50_mu_ij.png
put "$tmp/default/plots/mu_ij.png" default_mu_ij.png
put "$tmp/default/plots/flocking_error.png" default_flocking_error.png

"$bin" reproduce --out "$tmp/paper" > /dev/null
for f in fig7 fig8 fig8_flockbox; do put "$tmp/paper/$f.png" "paper_$f.png"; done
