#!/usr/bin/env bash
# Builds every FMU into build/fmus/ (FMI 2.0) and build/fmi3/ (FMI 3.0) and runs the main demo:
# CyberShip II following waypoints in a varying current, wind and waves (seven FMUs in closed loop),
# written to examples/output/path_following.csv and .png.
set -euo pipefail
cd "$(dirname "$0")/.."
build_scripts/install_dependencies.sh demo
python3 build_scripts/build_fmus.py
python3 examples/path_following.py --weather
