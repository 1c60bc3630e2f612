#!/usr/bin/env bash
# Regenerate the README's figures (docs/figures/) from the embedded scenarios.
set -euo pipefail
cd "$(dirname "$0")/.."
cargo build --release --quiet
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
mkdir -p docs/figures
for s in seed-a70 seed-a150 a150-damped a150-scale; do
  ./target/release/hexabot simulate --scenario "$s" --out "$tmp/$s" > /dev/null
done
cp "$tmp/seed-a70/foot_position.png" docs/figures/seed-a70-foot_position.png
cp "$tmp/seed-a70/foot_velocity.png" docs/figures/seed-a70-foot_velocity.png
cp "$tmp/seed-a70/det_j.png" docs/figures/seed-a70-det_j.png
cp "$tmp/seed-a150/det_j.png" docs/figures/seed-a150-det_j.png
cp "$tmp/a150-damped/foot_position.png" docs/figures/a150-damped-foot_position.png
cp "$tmp/a150-scale/foot_position.png" docs/figures/a150-scale-foot_position.png
# the elliptic step tracked by position servos through the IK of the foot path
./target/release/hexabot simulate --scenario ellipse-step-servo --out "$tmp/ellipse-step-servo" > /dev/null
cp "$tmp/ellipse-step-servo/tracking_error.png" docs/figures/ellipse-step-servo-tracking_error.png
