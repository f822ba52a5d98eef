#!/usr/bin/env bash
# Installs the Debian packages the project needs, only those missing (idempotent).
# liggghts: the DEM engine (issue 4); valgrind: the FMU memcheck test (issue 3);
# gcc-mingw-w64-x86-64: the FMUs' Windows x86_64 binaries, cross-built (issue 12), with binutils-mingw-w64-x86-64
# (its objdump checks their exported FMI symbols).
set -euo pipefail
need=()
for pkg in liggghts libliggghts-dev liggghts-doc valgrind gcc-mingw-w64-x86-64 binutils-mingw-w64-x86-64; do
    dpkg-query -W -f='${Status}' "$pkg" 2>/dev/null | grep -q "install ok installed" || need+=("$pkg")
done
if [ ${#need[@]} -eq 0 ]; then
    exit 0
fi
SUDO=""
[ "$(id -u)" -eq 0 ] || SUDO="sudo"
echo "setup-apt: installing ${need[*]}"
$SUDO apt-get update -qq
DEBIAN_FRONTEND=noninteractive $SUDO apt-get install -y -qq --no-install-recommends "${need[@]}" >/dev/null
