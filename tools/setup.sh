#!/usr/bin/env bash
# Installs the Debian 12 packages dualmap needs, only those missing (idempotent).
# Run as root, or as a user with sudo.
set -euo pipefail
PKGS=(build-essential cmake ninja-build pkg-config
      libeigen3-dev libembree-dev libtbb-dev
      mesa-vulkan-drivers libvulkan-dev glslang-tools glslang-dev spirv-tools
      libgtest-dev libgmock-dev libbenchmark-dev libcli11-dev nlohmann-json3-dev
      liblzf-dev libpng-dev liboctomap-dev
      clang libclang-rt-14-dev libomp-14-dev    # fuzzing (libFuzzer) and ThreadSanitizer
      llvm-14)   # llvm-symbolizer: function and file names in sanitizer reports (tests/tsan)
missing=()
for p in "${PKGS[@]}"; do
  dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing+=("$p")
done
if ((${#missing[@]})); then
  echo "setup: installing ${missing[*]}"
  SUDO=""; [ "$(id -u)" -eq 0 ] || SUDO="sudo"
  export DEBIAN_FRONTEND=noninteractive
  $SUDO apt-get update -qq
  $SUDO apt-get install -y -qq --no-install-recommends "${missing[@]}"
else
  echo "setup: all packages present"
fi
