#!/usr/bin/env bash
# One idempotent set-up step: Debian's ROS1 packages, the venv, the project, generated messages.
# A second run only checks and takes seconds. Called by `make setup` (and so by `make demo`), and as
# `tools/setup.sh --test` by `make test`, which adds what only the tests need: Debian's chromium (the
# live view's browser test) and the optional live-view dependency rerun-sdk.
set -euo pipefail
cd "$(dirname "$0")/.."

FOR_TESTS=0
[ "${1:-}" = "--test" ] && FOR_TESTS=1

APT_PACKAGES=(
  python3-rospy python3-rosmaster python3-roslaunch python3-rostopic python3-rosservice
  python3-rosnode python3-rosparam python3-rosmsg python3-genpy python3-genmsg
  python3-std-msgs python3-std-srvs python3-sensor-msgs python3-geometry-msgs
  python3-trajectory-msgs python3-actionlib python3-actionlib-msgs python3-diagnostic-msgs
  python3-venv python3-yaml python3-rosbag
  ros-std-msgs ros-geometry-msgs ros-sensor-msgs ros-trajectory-msgs ros-actionlib-msgs ros-nav-msgs
  # the catkin package's build and test (tests/ros/test_catkin.py): catkin, message generation, the
  # CMake configs of the message dependencies, rosrun, and numpy for Debian's own python3
  catkin ros-message-generation rosbash libstd-msgs-dev libgeometry-msgs-dev libsensor-msgs-dev
  libtrajectory-msgs-dev libactionlib-msgs-dev python3-numpy
)
EXTRAS="test,sim,profile"
if [ "$FOR_TESTS" = 1 ]; then
  APT_PACKAGES+=(chromium)
  EXTRAS="test,sim,profile,view"
fi

step() { printf '[setup] %s\n' "$*"; }

missing=()
for pkg in "${APT_PACKAGES[@]}"; do
  dpkg-query -W -f='${Status}' "$pkg" 2>/dev/null | grep -q "install ok installed" || missing+=("$pkg")
done
if [ ${#missing[@]} -gt 0 ]; then
  step "installing ${#missing[@]} Debian packages: ${missing[*]}"
  SUDO=""
  if [ "$(id -u)" -ne 0 ]; then
    command -v sudo >/dev/null || { echo "[setup] error: need root or sudo to install: ${missing[*]}" >&2; exit 1; }
    SUDO=sudo
  fi
  # Other installs may hold dpkg's lock for a while: wait for it rather than fail.
  $SUDO apt-get -o DPkg::Lock::Timeout=300 update -qq
  DEBIAN_FRONTEND=noninteractive $SUDO apt-get -o DPkg::Lock::Timeout=300 install -y -qq --no-install-recommends \
    "${missing[@]}" >/dev/null
else
  step "Debian packages present"
fi

if [ ! -x .venv/bin/python ]; then
  step "creating .venv from /usr/bin/python3 with system site packages"
  /usr/bin/python3 -m venv --system-site-packages .venv
fi

mkdir -p build
# One stamp per set of extras; the tests' set includes the plain one, so `make demo` after `make test`
# installs nothing again.
deps_digest=$(sha256sum < pyproject.toml | cut -d' ' -f1)
stamp_ok() { [ -f "build/.pip-stamp-$1" ] && [ "$(cat "build/.pip-stamp-$1")" = "$deps_digest" ]; }
wanted=plain
[ "$FOR_TESTS" = 1 ] && wanted=tests
if stamp_ok tests || { [ "$wanted" = plain ] && stamp_ok plain; }; then
  step "project installed in .venv"
else
  step "installing the project and its pinned dependencies ($EXTRAS) into .venv"
  .venv/bin/python -m pip install -q --disable-pip-version-check -e ".[$EXTRAS]"
  .venv/bin/python -m pip install -q --disable-pip-version-check --no-deps 'qibullet>=1.4.6,<1.5'
  echo "$deps_digest" > "build/.pip-stamp-$wanted"
fi

# The catkin test runs the node with Debian's own python3 and no venv, as on ROS Noetic, where the
# README installs the pip packages rosdep lacks with `pip3 install --user`; here they go to a folder.
pydeps_digest=$(printf '%s\n' "$deps_digest" "$(/usr/bin/python3 --version)" | sha256sum | cut -d' ' -f1)
if [ ! -f build/system-pydeps/.stamp ] || [ "$(cat build/system-pydeps/.stamp)" != "$pydeps_digest" ]; then
  step "installing numpy and OpenCV for Debian's python3 into build/system-pydeps (the catkin test)"
  rm -rf build/system-pydeps
  .venv/bin/python -c 'import tomllib; print("\n".join(d for d in tomllib.load(open("pyproject.toml", "rb"))["project"]["dependencies"] if not d.lower().startswith("pyyaml")))' \
    > build/system-pydeps.txt
  .venv/bin/python -m pip install -q --disable-pip-version-check --target build/system-pydeps -r build/system-pydeps.txt
  echo "$pydeps_digest" > build/system-pydeps/.stamp
else
  step "numpy and OpenCV for Debian's python3 present"
fi

.venv/bin/python -m overt_attention.ros.msggen --repo . --out build | sed 's/^/[setup] /'

if [ ! -f build/sim/pepper_nomesh.urdf ] || [ tools/build_sim_model.py -nt build/sim/pepper_nomesh.urdf ]; then
  step "building the simulator's mesh-free Pepper model"
  .venv/bin/python tools/build_sim_model.py build/sim/pepper_nomesh.urdf | sed 's/^/[setup] /'
else
  step "simulator model present"
fi
step "done: '.venv/bin/overt-attention node' runs the node; 'source build/setup.bash' sets up the ROS tools"
