#!/bin/sh
# Trains the bag-of-words vocabulary shipped in assets/vocabulary/sdslam_orb: ORB features of
# every third frame of six generated sequences, one of each scene and three mandala levels, on
# seeds no experiment config uses (901-906), 150 frames each at 640x480.
#   scripts/train_vocabulary.sh [BUILD_DIR] [OUT_DIR]
# (about two minutes on two cores; the training itself is deterministic for its seed)
set -eu
here=$(cd "$(dirname "$0")/.." && pwd)
build=${1:-$here/build}
out=${2:-$here/assets/vocabulary/sdslam_orb}
sdslam=$build/bin/sdslam
work=$(mktemp -d "${TMPDIR:-/tmp}/sdslam-vocabulary.XXXXXX")
trap 'rm -rf "$work"' EXIT
for spec in "mandala 0 901" "mandala 2 902" "mandala 4 903" "organ -1 904" "heart -1 905" \
            "exploration -1 906"; do
  set -- $spec
  "$sdslam" simulate --scene "$1" --level "$2" --seed "$3" --frames 150 \
    --out "$work/${1}_$3" --quiet
  echo "train_vocabulary: generated $1 (level $2, seed $3)"
done
cd "$work"
"$sdslam" vocabulary --sequences exploration_906 heart_905 mandala_901 mandala_902 mandala_903 \
  organ_904 --every 3 --out "$out"
