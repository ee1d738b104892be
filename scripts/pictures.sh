#!/usr/bin/env bash
# The README's pictures: each view in the pencil style and with the
# thesis's values (--style thesis), 690x450, into docs/images/pictures/;
# and the two large pictures at the top of the README.
#   scripts/pictures.sh
set -euo pipefail
cd "$(dirname "$0")/.."
cargo build --release --quiet
b=target/release/fiberpencil
out=docs/images/pictures
mkdir -p "$out"
views=(
  "brain::--levels 2"
  "bundle:data/ukf_seeds_tc.vtk:--levels 2"
  "detail::--levels 2 --zoom 4"
  "brain-3-levels::--levels 3"
  "bundle-4-levels:data/ukf_seeds_tc.vtk:--levels 4 --zoom 2"
)
for view in "${views[@]}"; do
  IFS=: read -r name file flags <<< "$view"
  for style in pencil thesis; do
    # shellcheck disable=SC2086
    $b render $file $flags --style "$style" --size 690x450 -o "$out/$name-$style.png" --overwrite > /dev/null
  done
done
$b render data/ukf_seeds_tc.vtk --palette mono --levels 3 --zoom 1.5 --size 690x450 -o "$out/bundle-mono.png" --overwrite > /dev/null
$b render --palette mono --levels 3 --zoom 3 --size 690x450 -o "$out/detail-mono.png" --overwrite > /dev/null
$b render -o docs/images/default-scene.png --overwrite > /dev/null
$b render --zoom 4 -o docs/images/default-scene-detail.png --overwrite > /dev/null
