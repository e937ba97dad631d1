#!/usr/bin/env bash
# Installs exactly the Debian 12 packages probgrasp's build, tests and plots need.
# Idempotent; run as root (or through sudo) on a fresh machine.
set -euo pipefail

PACKAGES=(
  build-essential cmake pkg-config git
  # the user's named stack
  libeigen3-dev libopencv-dev libpcl-dev libcgal-dev libassimp-dev libceres-dev
  # geometry, collision, kinematics, physics, ray casting, parallelism
  libfcl-dev liborocos-kdl-dev liburdfdom-dev libbullet-dev libnanoflann-dev
  libembree-dev libtbb-dev libnlopt-cxx-dev
  # CLI, logging, formats
  libcli11-dev libspdlog-dev libfmt-dev nlohmann-json3-dev libyaml-cpp-dev
  # tests and benchmarks
  libgtest-dev libgmock-dev libbenchmark-dev
  # the format test (tools/check-format.sh) and the optional PROBGRASP_CLANG_TIDY build
  clang-format clang-tidy
  # RealSense / ROS bag v2 reading
  librosbag-storage-dev libroslz4-dev libsensor-msgs-dev
  # the Open3D peer baseline
  libopen3d-dev
  # plots (run under /usr/bin/python3)
  python3-matplotlib python3-numpy
  # probgrasp report: three.js copied into each report; headless Chromium for its browser test
  libjs-three chromium
  # the Python module (tools/python) and its tests; .npz archives (zip)
  pybind11-dev python3-dev python3-pytest libzip-dev
  # joint-space path planning for the closed-loop simulation (RRT-Connect)
  libompl-dev
  # a local one-node Slurm cluster for the job-array tests (tools/slurm)
  slurm-wlm munge
  # libFuzzer harnesses (-DPROBGRASP_FUZZ=ON, tools/fuzz.sh)
  clang-15 libfuzzer-15-dev
)

missing=()
for p in "${PACKAGES[@]}"; do
  dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing+=("$p")
done
if [ ${#missing[@]} -eq 0 ]; then
  echo "install-deps: all ${#PACKAGES[@]} packages already installed"
  exit 0
fi

SUDO=""
if [ "$(id -u)" -ne 0 ]; then SUDO="sudo"; fi
echo "install-deps: installing ${#missing[@]} packages: ${missing[*]}"
export DEBIAN_FRONTEND=noninteractive
$SUDO apt-get update -qq
$SUDO apt-get install -y -qq --no-install-recommends "${missing[@]}"
