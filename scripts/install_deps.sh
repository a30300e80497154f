#!/usr/bin/env bash
# Installs every Debian package that axisbench's build, tests and scripts need.
# Idempotent: packages already present are left alone; `apt-get update` runs once per call
# only when something is missing. Run as root (or with sudo available).
set -euo pipefail

packages=(
  # toolchain
  build-essential cmake pkg-config git
  # core / sim
  libeigen3-dev nlohmann-json3-dev libbullet-dev liburdfdom-dev liburdfdom-headers-dev
  # render: EGL + OpenGL through libepoxy, Mesa's llvmpipe for CPU-only machines
  libegl-dev libgl-dev libepoxy-dev libegl-mesa0 libgl1-mesa-dri libgbm1
  # cue / io
  libopencv-dev
  libhdf5-dev
  # sha256 of frozen suites (OpenSSL's libcrypto)
  libssl-dev
  # policy / app
  libmsgpack-cxx-dev libboost-dev libcli11-dev
  # tests
  googletest libgtest-dev libgmock-dev
  # fuzz test of the codec: libFuzzer with AddressSanitizer (scripts/fuzz.sh)
  clang-14 libclang-rt-14-dev
  # python side (scripts and their tests run with /usr/bin/python3)
  python3 python3-numpy python3-msgpack python3-websockets python3-h5py python3-opencv
  python3-pytest python3-torch python3-matplotlib
  # the Python module (src/python: pybind11 and the interpreter's headers)
  pybind11-dev python3-dev
  # cluster test: a one-node Slurm cluster started by tests/python/test_slurm_cluster.py
  slurm-wlm munge
  # report test: the HTML report rendered in headless Chromium
  chromium
)

missing=()
for p in "${packages[@]}"; do
  dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing+=("$p")
done

if [ ${#missing[@]} -eq 0 ]; then
  echo "install_deps: all ${#packages[@]} packages present"
  exit 0
fi

SUDO=""
[ "$(id -u)" -eq 0 ] || SUDO=sudo
echo "install_deps: installing ${missing[*]}"
export DEBIAN_FRONTEND=noninteractive
$SUDO apt-get update -q
$SUDO apt-get install -y -q --no-install-recommends "${missing[@]}"
