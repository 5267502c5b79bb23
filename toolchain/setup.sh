#!/bin/sh
# Installs, idempotently, every Debian 12 package the build and the tests need. Run as root or with sudo.
set -eu
PKGS="cmake ninja-build g++ clang libclang-rt-14-dev gcc-arm-none-eabi libnewlib-arm-none-eabi libstdc++-arm-none-eabi-newlib
qemu-system-arm libeigen3-dev libgeographiclib-dev libgtest-dev libgmock-dev libbenchmark-dev python3 git
chromium chromium-driver python3-selenium gnuplot-nox"
missing=""
for p in $PKGS; do
  dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing="$missing $p"
done
if [ -z "$missing" ]; then
  echo "setup: all packages present"
  exit 0
fi
SUDO=""
[ "$(id -u)" -eq 0 ] || SUDO=sudo
echo "setup: installing$missing"
$SUDO apt-get update -qq
DEBIAN_FRONTEND=noninteractive $SUDO apt-get install -y -qq --no-install-recommends $missing
