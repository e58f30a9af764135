# Sourced by the example tests (embedding_example.sh, stream_frames_example.sh):
# build_example BUILD SOURCE EXAMPLE WORK installs surfdiff from the build tree into WORK/prefix
# and builds examples/EXAMPLE against that installed CMake package alone, in WORK/build.
build_example() {
  local build=$1 source=$2 example=$3 work=$4
  rm -rf "$work" && mkdir -p "$work"
  cmake --install "$build" --prefix "$work/prefix" >/dev/null
  # A sanitized build tree (scripts/test-sanitized) installs libraries that need the ASan runtime
  # loaded first by every program that uses them: the example is then built with the same flags.
  local flags=()
  if grep -q '^SURFDIFF_SANITIZE:BOOL=ON' "$build/CMakeCache.txt"; then
    flags+=(-DCMAKE_CXX_FLAGS="-fsanitize=address,undefined -fno-omit-frame-pointer")
  fi
  # The build tree's compiler launcher (ccache), so that a rerun compiles nothing.
  local launcher
  launcher=$(sed -n 's/^CMAKE_CXX_COMPILER_LAUNCHER:[A-Z]*=//p' "$build/CMakeCache.txt")
  if [ -n "$launcher" ]; then flags+=(-DCMAKE_CXX_COMPILER_LAUNCHER="$launcher"); fi
  cmake -S "$source/examples/$example" -B "$work/build" -DCMAKE_PREFIX_PATH="$work/prefix" \
        -DCMAKE_BUILD_TYPE=Release "${flags[@]}" >/dev/null
  cmake --build "$work/build" -j2 >/dev/null
}
