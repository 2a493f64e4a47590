#!/usr/bin/env bash
# Guard: nothing in the default build graph (the workspace with its default features, the
# Python package's workspace too) may need a system library or tool at build time. Fails
# when a crate that runs libclang (bindgen, clang-sys), pkg-config, cmake or links a
# system library (`-sys` crates other than the vendored ones listed) enters
# `cargo tree -e build,normal`. A C compiler (the `cc` crate) is allowed.
set -euo pipefail
cd "$(dirname "$0")/.."
# -sys crates that build vendored sources or only declare OS APIs (no system library).
allowed_sys='^(linux-raw-sys|windows-sys|libc|libm)$'
fail=0
for manifest in Cargo.toml python/Cargo.toml; do
  crates=$(cargo tree --manifest-path "$manifest" --workspace -e build,normal \
    --prefix none --format '{p}' --locked | awk '{print $1}' | sort -u)
  n=$(echo "$crates" | wc -l)
  bad=$(echo "$crates" | grep -E '^(bindgen|clang-sys|pkg-config|cmake|system-deps|vcpkg)$' || true)
  sys=$(echo "$crates" | grep -E -- '-sys$' | grep -Ev "$allowed_sys" || true)
  if [ -n "$bad$sys" ]; then
    echo "$manifest: build-time system dependencies in the default build graph:"
    for c in $(printf "%s\n" $bad $sys | sort -u); do
      echo "  $c, needed by:"
      cargo tree --manifest-path "$manifest" --workspace -e build,normal -i "$c" --locked \
        | sed 's/^/    /' | head -20
    done
    fail=1
  else
    echo "$manifest: $n crates in the build graph, none needs libclang, pkg-config, cmake or a system library"
  fi
done
exit "$fail"
