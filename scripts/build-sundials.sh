#!/usr/bin/env bash
# Builds SUNDIALS 6.4.1 with optimisation into a project-local prefix, from Debian 12's own
# source package, once: a second run finds the prefix complete (its stamp names the version,
# the flags and the options below) and does nothing.
#
# Why: Debian 12's libsundials-dev is compiled without optimisation (its debian/rules sets
# CMAKE_C_FLAGS=-fcommon, so CMake never sees dpkg-buildflags' -O2), and IDA's and KINSOL's own
# code, its serial vector and its dense solver run at -O0. CMake finds this prefix before the
# system's (PARASIM_SUNDIALS in CMakeLists.txt).
#
#   scripts/build-sundials.sh [PREFIX]        (default: <source>/.deps/sundials-6.4.1)
#
# The source comes from the Debian mirror the machine's apt sources name for bookworm (or
# PARASIM_DEBIAN_MIRROR), through a private apt configuration in a scratch folder: the machine's
# apt configuration is not changed and no root is needed. apt checks the source package against
# the archive's signed index. Only IDA and KINSOL are built (with the vector, matrix and solver
# modules they contain), as static libraries with position-independent code, and no MPI,
# OpenMP, threads, PETSc, hypre, KLU, LAPACK, Fortran or examples. The flags are portable
# (no -march): the build runs on any x86-64.
# Needs: apt-get, dpkg-source (dpkg-dev, from build-essential), cmake, a C compiler, flock.
set -euo pipefail

source_dir="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
version=6.4.1
prefix="${1:-${source_dir}/.deps/sundials-${version}}"
codename=bookworm
c_flags_release="-O2 -DNDEBUG"
cmake_options=(
  -DCMAKE_BUILD_TYPE=Release
  "-DCMAKE_C_FLAGS="
  "-DCMAKE_C_FLAGS_RELEASE=${c_flags_release}"
  -DCMAKE_POSITION_INDEPENDENT_CODE=ON
  -DCMAKE_INSTALL_LIBDIR=lib
  -DBUILD_SHARED_LIBS=OFF -DBUILD_STATIC_LIBS=ON
  -DSUNDIALS_PRECISION=DOUBLE -DSUNDIALS_INDEX_SIZE=64
  -DBUILD_IDA=ON -DBUILD_KINSOL=ON
  -DBUILD_ARKODE=OFF -DBUILD_CVODE=OFF -DBUILD_CVODES=OFF -DBUILD_IDAS=OFF
  -DBUILD_NVECTOR_MANYVECTOR=OFF -DBUILD_FORTRAN_MODULE_INTERFACE=OFF
  -DENABLE_MPI=OFF -DENABLE_OPENMP=OFF -DENABLE_PTHREAD=OFF -DENABLE_PETSC=OFF
  -DENABLE_HYPRE=OFF -DENABLE_KLU=OFF -DENABLE_LAPACK=OFF
  -DEXAMPLES_ENABLE_C=OFF -DEXAMPLES_ENABLE_CXX=OFF -DEXAMPLES_INSTALL=OFF
)
stamp="${prefix}/parasim-build.stamp"
# What the stamp must say for the prefix to be reused (the Debian revision built is added to
# the stamp after this, for the record).
recipe="sundials ${version}
options ${cmake_options[*]}; public headers only"

stamp_matches() {
  [[ -f "${stamp}" ]] && [[ "$(sed -n '1,2p' "${stamp}")" == "${recipe}" ]] &&
    [[ -f "${prefix}/lib/libsundials_ida.a" && -f "${prefix}/lib/libsundials_kinsol.a" ]]
}

if stamp_matches; then
  echo "build-sundials: ${prefix} is complete (SUNDIALS ${version}, ${c_flags_release})"
  exit 0
fi

# One build at a time (scripts/test.sh and scripts/reference-run.sh may run together).
mkdir -p "$(dirname "${prefix}")"
exec 9>"${prefix}.lock"
flock 9
if stamp_matches; then
  echo "build-sundials: ${prefix} is complete (built by another run)"
  exit 0
fi

started=${SECONDS}
work="$(mktemp -d "${prefix}.work.XXXXXX")"
trap 'rm -rf "${work}"' EXIT

# The Debian mirror serving bookworm's main component in the machine's apt sources (one-line
# sources.list entries or deb822 .sources files), unless given.
debian_mirror() {
  local f
  for f in /etc/apt/sources.list /etc/apt/sources.list.d/*.list; do
    [[ -f "${f}" ]] || continue
    awk -v suite="${codename}" '
      $1 == "deb" {
        i = 2
        if ($i ~ /^\[/) { while (i <= NF && $i !~ /\]$/) i++; i++ }
        if ($(i + 1) != suite) next
        for (j = i + 2; j <= NF; j++) if ($j == "main") { print $i; exit }
      }' "${f}"
  done
  for f in /etc/apt/sources.list.d/*.sources; do
    [[ -f "${f}" ]] || continue
    awk -v suite="${codename}" '
      function flush() {
        if (types ~ /(^| )deb( |$)/ && enabled != "no" && (" " suites " ") ~ (" " suite " ") &&
            (" " comps " ") ~ / main /) { split(uris, u, " "); print u[1] }
        types = suites = comps = uris = enabled = ""
      }
      /^[[:space:]]*$/ { flush(); next }
      /^#/ { next }
      {
        key = tolower($1); sub(/:$/, "", key); $1 = ""; sub(/^ +/, "")
        if (key == "types") types = $0
        else if (key == "suites") suites = $0
        else if (key == "components") comps = $0
        else if (key == "uris") uris = $0
        else if (key == "enabled") enabled = tolower($0)
      }
      END { flush() }' "${f}"
  done
}
mirror="${PARASIM_DEBIAN_MIRROR:-$(debian_mirror | head -n 1)}"
if [[ -z "${mirror}" ]]; then
  echo "build-sundials: no Debian mirror for ${codename} main in /etc/apt/sources.list*;" \
    "set PARASIM_DEBIAN_MIRROR (e.g. http://deb.debian.org/debian), or configure parasim" \
    "with -DPARASIM_SUNDIALS=system against an optimised SUNDIALS" >&2
  exit 1
fi

# A private apt configuration that knows only that mirror's source index.
mkdir -p "${work}/apt/lists/partial" "${work}/apt/cache/archives/partial" "${work}/apt/sources"
keyring=/usr/share/keyrings/debian-archive-keyring.gpg
{
  echo "Types: deb-src"
  echo "URIs: ${mirror}"
  echo "Suites: ${codename}"
  echo "Components: main"
  [[ -f "${keyring}" ]] && echo "Signed-By: ${keyring}"
} >"${work}/apt/sources/debian-src.sources"
apt_options=(
  -o "Dir::Etc::sourcelist=-" -o "Dir::Etc::sourceparts=${work}/apt/sources"
  -o "Dir::State::lists=${work}/apt/lists" -o "Dir::Cache=${work}/apt/cache"
  -o "Dir::Cache::pkgcache=" -o "Dir::Cache::srcpkgcache="
)
# As root, apt would hand the download to its unprivileged user, which cannot write here.
[[ "$(id -u)" -eq 0 ]] && apt_options+=(-o "APT::Sandbox::User=root")

echo "build-sundials: fetching Debian's source package of SUNDIALS from ${mirror} (${codename})"
apt-get "${apt_options[@]}" -qq --error-on=any update || {
  echo "build-sundials: could not read bookworm's source index from ${mirror} (network? another" \
    "mirror with PARASIM_DEBIAN_MIRROR)" >&2
  exit 1
}
debian_version="$(apt-cache "${apt_options[@]}" showsrc sundials |
  awk '$1 == "Version:" { print $2; exit }')"
if [[ "${debian_version}" != "${version}"+* ]]; then
  echo "build-sundials: ${codename} offers SUNDIALS '${debian_version:-nothing}', not ${version}" >&2
  exit 1
fi
(cd "${work}" && apt-get "${apt_options[@]}" -qq source --download-only "sundials=${debian_version}")
# dpkg-source checks the files against the .dsc's checksums and applies Debian's patches. (It
# cannot check the maintainer's signature of the .dsc without the debian-keyring package and
# says so in its log: apt has checked the .dsc against the archive's signed index.)
dpkg-source --no-copy -x "${work}"/sundials_*.dsc "${work}/src" >"${work}/extract.log" 2>&1 ||
  { cat "${work}/extract.log" >&2; exit 1; }

echo "build-sundials: building SUNDIALS ${debian_version} (${c_flags_release}) into ${prefix}"
generator=()
command -v ninja >/dev/null && generator=(-G Ninja)
cmake -S "${work}/src" -B "${work}/build" "${generator[@]}" "${cmake_options[@]}" \
  -DCMAKE_INSTALL_PREFIX="${prefix}" >"${work}/configure.log" 2>&1 ||
  { cat "${work}/configure.log" >&2; exit 1; }
cmake --build "${work}/build" -j "$(nproc)" >"${work}/build.log" 2>&1 ||
  { tail -n 50 "${work}/build.log" >&2; exit 1; }
rm -rf "${prefix}"
cmake --install "${work}/build" >"${work}/install.log" 2>&1 ||
  { cat "${work}/install.log" >&2; exit 1; }
# Upstream installs the public headers only; Debian's add_some_more_headers.patch adds IDA's,
# KINSOL's and the context's private ones, whose layout changes between releases: not here.
rm -f "${prefix}"/include/ida/ida{,_ls}_impl.h "${prefix}"/include/kinsol/kinsol{,_ls}_impl.h \
  "${prefix}"/include/sundials_{context,logger}_impl.h "${prefix}"/include/sundials_hashmap.h
printf '%s\ndebian_source %s\n' "${recipe}" "${debian_version}" >"${stamp}"
echo "build-sundials: done in $((SECONDS - started)) s"
