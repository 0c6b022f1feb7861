#!/usr/bin/env bash
# The private venv of the peer tools used by tools/golden and bench/ (never by the CLI):
# OpenSim 4.6, Pinocchio, MuJoCo, ezc3d, SciPy. Usage: bash tools/setup_venv.sh [DIR]
# (default .venv-tools at the repository root, gitignored).
set -euo pipefail
cd "$(dirname "$0")/.."
dir="${1:-.venv-tools}"
python3 -m venv "$dir"
"$dir/bin/pip" install --quiet --upgrade pip
"$dir/bin/pip" install --quiet "opensim==4.6.*" pin mujoco ezc3d scipy numpy pandas pyarrow
"$dir/bin/python" -c "import opensim, pinocchio, ezc3d, scipy; print('opensim', opensim.__version__, 'pinocchio', pinocchio.__version__, 'scipy', scipy.__version__)"
