#!/usr/bin/env bash
# Installs every build and test dependency of Relume from Debian 12 packages.
# Idempotent: when everything is already installed it only checks, in about a second.
set -euo pipefail

packages=(
  build-essential cmake ninja-build pkg-config
  qt6-base-dev libqt6opengl6-dev libopencv-dev libglm-dev libeigen3-dev
  libopenmesh-dev libgphoto2-dev libtinygltf-dev nlohmann-json3-dev libepoxy-dev libegl-dev
  libgl1-mesa-dri libegl-mesa0 xvfb xauth libgtest-dev libgmock-dev libbenchmark-dev
  libraw-dev libxkbcommon-dev libcli11-dev libexif-dev libxml2-dev libopencv-contrib-dev
  libltdl-dev dpkg-dev libtiff-dev zlib1g-dev libssl-dev
  help2man librsvg2-bin file fakeroot lintian desktop-file-utils appstream man-db
)

missing=()
for p in "${packages[@]}"; do
  if ! dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed"; then
    missing+=("$p")
  fi
done

if [ ${#missing[@]} -eq 0 ]; then
  echo "setup: all ${#packages[@]} packages present"
  exit 0
fi

echo "setup: installing ${#missing[@]} packages: ${missing[*]}"
sudo_cmd=()
if [ "$(id -u)" -ne 0 ]; then sudo_cmd=(sudo); fi
"${sudo_cmd[@]}" apt-get update -qq
DEBIAN_FRONTEND=noninteractive "${sudo_cmd[@]}" apt-get install -y -qq --no-install-recommends "${missing[@]}"
echo "setup: done"
