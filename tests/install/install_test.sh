#!/usr/bin/env bash
# ctest install_consumer: installs the build tree into a temporary prefix, builds
# examples/consumer against it with find_package(mercator) and, separately, with the flags of the
# installed pkg-config file, runs both on a shared disc mesh and checks the OBJ they write.
# Usage: install_test.sh BUILD_DIR SOURCE_DIR MESH.off [CMAKE_GENERATOR]
set -euo pipefail
build=$1 source=$2 mesh=$3 generator=${4:-}
[[ -n ${MERCATOR_DATA_DIR:-} ]] && mesh=$MERCATOR_DATA_DIR/meshes/$(basename "$mesh")
tmp=$(mktemp -d "${TMPDIR:-/tmp}/mercator-install-test.XXXXXX")
trap 'rm -rf "$tmp"' EXIT
fail() { echo "install_test: FAIL: $*" >&2; exit 1; }

cmake --install "$build" --prefix "$tmp/prefix" > "$tmp/install.log" || { cat "$tmp/install.log"; fail "cmake --install"; }
prefix=$tmp/prefix
for f in bin/mercator lib/mercator/libmercator_cad.so include/mercator/param/linear.hpp \
         lib/libmercator_core.a lib/libmercator_numerics.a lib/libmercator_cad.a \
         lib/cmake/mercator/mercatorConfig.cmake \
         lib/cmake/mercator/mercatorConfigVersion.cmake lib/pkgconfig/mercator.pc; do
  [[ -e $prefix/$f ]] || fail "$f is not installed"
done
if find "$prefix/include" -path '*detail*' | grep -q .; then fail "a detail/ header is installed"; fi
# The installed CLI finds its CAD export module (lib/mercator, loaded on a STEP output).
"$prefix/bin/mercator" fit "$mesh" -o "$tmp/s.step" --grid 8x8 > "$tmp/fit.log" 2>&1 || { cat "$tmp/fit.log"; fail "fit -o s.step with the installed binary"; }
head -c 13 "$tmp/s.step" | grep -q '^ISO-10303-21;' || fail "the installed binary's s.step is not STEP"

# 1. CMake: find_package(mercator) only.
args=(-S "$source/examples/consumer" -B "$tmp/consumer" -DCMAKE_PREFIX_PATH="$prefix")
[[ -n $generator ]] && args+=(-G "$generator")
command -v ccache > /dev/null && args+=(-DCMAKE_CXX_COMPILER_LAUNCHER=ccache)
cmake "${args[@]}" > "$tmp/configure.log" || { cat "$tmp/configure.log"; fail "configure the consumer"; }
cmake --build "$tmp/consumer" > "$tmp/build.log" 2>&1 || { cat "$tmp/build.log"; fail "build the consumer"; }
"$tmp/consumer/mercator_consumer" "$mesh" "$tmp/cmake.obj" || fail "the consumer failed"

# 2. pkg-config: the same program from the installed mercator.pc alone.
export PKG_CONFIG_PATH=$prefix/lib/pkgconfig
# shellcheck disable=SC2046
${CXX:-c++} -std=c++20 -O1 $(pkg-config --cflags mercator) "$source/examples/consumer/main.cpp" \
  -o "$tmp/pc_consumer" $(pkg-config --libs mercator) 2> "$tmp/pc.log" || { cat "$tmp/pc.log"; fail "build with pkg-config"; }
"$tmp/pc_consumer" "$mesh" "$tmp/pc.obj" || fail "the pkg-config consumer failed"

# The OBJ: the input's vertices and faces, one UV per vertex; the boundary vertices (edges used by
# one face, counted from the OFF file itself) on the unit circle, every other vertex strictly
# inside it (a convex combination map of a disc, thesis 1.2, Thm. 1.1).
check_obj() {
  awk -v obj="$1" '
    FNR == 1 { off = (FILENAME != obj); if (off) next }
    off && FNR == 2 { nv = $1; nf = $2; next }
    off && FNR > 2 + nv && NF >= 4 {
      for (k = 2; k <= $1 + 1; ++k) {
        a = $k; b = (k == $1 + 1) ? $2 : $(k + 1)
        key = (a < b) ? a " " b : b " " a
        uses[key]++
      }
      next
    }
    off { next }
    $1 == "v" { ++v } $1 == "f" { ++f }
    $1 == "vt" { r = sqrt($2 * $2 + $3 * $3); ++vt
                 if (r > 1 + 1e-9) bad = bad " vt " vt " at radius " r
                 if (r > 1 - 1e-9) ++on_circle }
    END {
      for (key in uses) if (uses[key] == 1) { split(key, e, " "); boundary[e[1]] = 1; boundary[e[2]] = 1 }
      nb = 0; for (x in boundary) ++nb
      if (v != nv || vt != nv || f != nf) { print "counts v/vt/f " v "/" vt "/" f ", mesh " nv "/" nf; exit 1 }
      if (bad != "") { print "outside the unit circle:" bad; exit 1 }
      if (on_circle != nb) { print on_circle " UVs on the unit circle, " nb " boundary vertices"; exit 1 }
      print "ok: " v " vertices, " f " faces, " nb " on the unit circle"
    }' "$2" "$1"
}
check_obj "$tmp/cmake.obj" "$mesh" || fail "cmake.obj"
check_obj "$tmp/pc.obj" "$mesh" || fail "pc.obj"
cmp -s "$tmp/cmake.obj" "$tmp/pc.obj" || fail "the two consumers wrote different OBJ files"
echo "install_test: ok"
