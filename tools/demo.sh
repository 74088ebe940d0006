#!/usr/bin/env bash
# The main job on its built-in default. It builds camploc and runs the most
# complete pipeline this version has, and says exactly what it ran.
set -euo pipefail
cd "$(dirname "$0")/.."
jobs=${JOBS:-$(nproc)}
cmake -S . -B build -G Ninja -DCMAKE_BUILD_TYPE=RelWithDebInfo >/dev/null
cmake --build build -j "$jobs" --target camplocd camploc

echo "== camplocd --version"
build/daemon/camplocd --version
echo "== camplocd --check-config -c config/camplocd.yaml"
build/daemon/camplocd --check-config -c config/camplocd.yaml

# The camp simulator: a small survey of the sample camp (three places, the
# open-snow one with its geometric grid at one image per cell and heading)
# and a short drive with a whiteout window, written to out/demo/ (git-ignored).
scene=config/sites/sample-camp.scene.yaml
rm -rf out/demo
mkdir -p out/demo
echo "== camploc sim survey $scene -> out/demo/survey"
build/tools/camploc sim survey "$scene" -o out/demo/survey --images-per-place 10 --grid-images 1 \
    --places main-dome,fuel-station,snow-patio -j "$jobs" --seed 1
echo "== camploc sim drive $scene --route-name short -> out/demo/drive"
build/tools/camploc sim drive "$scene" -o out/demo/drive --route-name short --rate-hz 5 \
    --whiteout 20:26 --seed 1
echo
echo "demo: validated the daemon configuration; rendered a sample survey"
echo "  ($(($(wc -l < out/demo/survey/manifest.csv) - 1)) images, manifest out/demo/survey/manifest.csv,"
echo "  site description out/demo/survey/site.yaml) and a drive recording"
echo "  ($(($(wc -l < out/demo/drive/index.tsv) - 1)) frames with ground truth, out/demo/drive/)."
echo "The localizer and the CAN output are not part of this version yet."
