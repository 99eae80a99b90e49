# Sourced by scripts/test.sh and scripts/reproduce-paper.sh: installs the Debian 12 packages
# fhc needs when any is missing (apt-get as root, or through sudo).
FHC_DEBIAN_PACKAGES=(
  cmake ninja-build g++ pkg-config
  libeigen3-dev libceres-dev libopencv-dev libyaml-cpp-dev
  libgtest-dev libgmock-dev libbenchmark-dev
  libfuzzylite-dev fuzzylite libcomedi-dev
  fonts-dejavu-core libexpat1-dev zlib1g-dev libpng-dev
  man-db groff-base
  octave octave-fuzzy-logic-toolkit
  libmatio-dev libcairo2-dev poppler-utils
  slurm-wlm munge snakemake
)
# Only the report-page test (tests/apps/report-page-test.sh) needs a browser: it installs
# these itself on first use, so a build or reproduce-paper.sh does not pull in Chromium.
FHC_BROWSER_PACKAGES=(chromium)

fhc_install_deps() {
  fhc_install_packages "${FHC_DEBIAN_PACKAGES[@]}"
}

# Installs those of the named Debian packages that are missing.
fhc_install_packages() {
  local missing=()
  local p
  for p in "$@"; do
    if ! dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed"; then
      missing+=("$p")
    fi
  done
  [ ${#missing[@]} -eq 0 ] && return 0
  echo "fhc: installing missing Debian packages: ${missing[*]}" >&2
  local sudo=()
  if [ "$(id -u)" -ne 0 ]; then
    if command -v sudo >/dev/null 2>&1; then
      sudo=(sudo)
    else
      echo "fhc: error: not root and no sudo; install these packages first: ${missing[*]}" >&2
      return 1
    fi
  fi
  "${sudo[@]}" apt-get update -qq || return 1
  DEBIAN_FRONTEND=noninteractive "${sudo[@]}" apt-get install -y -qq --no-install-recommends \
    "${missing[@]}" || return 1
}
