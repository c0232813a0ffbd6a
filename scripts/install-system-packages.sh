#!/usr/bin/env bash
# Install the Debian 12 packages PipeBench needs, only those missing. As non-root, print the
# exact command to run instead.
set -euo pipefail
packages=(openfoam yade python3-venv cmake g++ chromium)  # cmake, g++: the LAMMPS SPH plugin; chromium: the report test
missing=()
for p in "${packages[@]}"; do
  dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing+=("$p")
done
[ ${#missing[@]} -eq 0 ] && exit 0
cmd="apt-get update && DEBIAN_FRONTEND=noninteractive apt-get install -y --no-install-recommends ${missing[*]}"
if [ "$(id -u)" -ne 0 ]; then
  echo "PipeBench needs Debian packages that are missing: ${missing[*]}" >&2
  echo "Run as root:  sudo sh -c '$cmd'" >&2
  exit 1
fi
echo "installing Debian packages: ${missing[*]}"
sh -c "$cmd"
