#!/bin/sh
# Installs, idempotently, every Debian 12 package the build and the tests need. Run as root or with sudo.
set -eu
PKGS="cmake ninja-build g++ clang clang-format libclang-rt-14-dev gcc-arm-none-eabi libnewlib-arm-none-eabi libstdc++-arm-none-eabi-newlib
qemu-system-arm libeigen3-dev libgeographiclib-dev libgtest-dev libgmock-dev libbenchmark-dev python3 git
gpsd gpsd-clients
chromium chromium-driver python3-selenium gnuplot-nox"
missing=""
for p in $PKGS; do
  dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing="$missing $p"
done
# Node.js and npm for tests/clients: Debian's nodejs and npm, unless a node with its npm is already there (a
# NodeSource nodejs bundles npm and conflicts with Debian's npm package).
command -v node >/dev/null 2>&1 || missing="$missing nodejs"
command -v npm >/dev/null 2>&1 || missing="$missing npm"
SUDO=""
[ "$(id -u)" -eq 0 ] || SUDO=sudo
if [ -z "$missing" ]; then
  echo "setup: all packages present"
else
  echo "setup: installing$missing"
  $SUDO apt-get update -qq
  # gpsd is only a test client here (tests/clients): no system service may start (or hold port 2947) when the
  # package installs, so services are refused for the duration of the install (policy-rc.d, invoke-rc.d's
  # documented hook) and gpsd's systemd units are disabled afterwards.
  policy=""
  if [ ! -e /usr/sbin/policy-rc.d ]; then
    printf '#!/bin/sh\nexit 101\n' | $SUDO tee /usr/sbin/policy-rc.d >/dev/null && $SUDO chmod 755 /usr/sbin/policy-rc.d
    policy=1
  fi
  DEBIAN_FRONTEND=noninteractive $SUDO apt-get install -y -qq --no-install-recommends $missing
  [ -z "$policy" ] || $SUDO rm -f /usr/sbin/policy-rc.d
  if command -v systemctl >/dev/null 2>&1; then
    $SUDO systemctl disable --now gpsd.socket gpsd.service >/dev/null 2>&1 || true
  fi
fi
# npm packages of the telemetry client test (tests/clients/package.json + package-lock.json): exact versions
# from the lock file, installed again whenever the lock file changed.
clients="$(cd "$(dirname "$0")/../tests/clients" && pwd)"
if [ ! -f "$clients/node_modules/.package-lock.json" ] || [ "$clients/package-lock.json" -nt "$clients/node_modules/.package-lock.json" ]; then
  echo "setup: npm ci in tests/clients"
  if [ -n "${SUDO_USER:-}" ] && [ "$(id -u)" -eq 0 ]; then
    sudo -u "$SUDO_USER" sh -c "cd '$clients' && npm ci --no-audit --no-fund --loglevel=error"
  else
    (cd "$clients" && npm ci --no-audit --no-fund --loglevel=error)
  fi
fi
