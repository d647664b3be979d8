#!/usr/bin/env bash
# Create/refresh the Python venv at <repo>/.venv from tests/python/requirements.txt (fmpy, SciPy,
# fmutool, and cargo-zigbuild with zig, which the packaging step uses for the glibc 2.17 build).
# Idempotent: reinstalls only when the requirements (or python3) change. Last line = venv python.
set -euo pipefail
root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
req="$root/tests/python/requirements.txt"
venv="$root/.venv"
py="$venv/bin/python"
stamp="$venv/.requirements.sha256"
want="$( { sha256sum "$req" | cut -d' ' -f1; python3 -c 'import sys; print(sys.version)'; } | sha256sum | cut -d' ' -f1)"

# The brakegroan package (python/), editable; maturin rebuilds its native extension into the
# workspace's target/ when the Rust sources changed (a no-op check otherwise).
install_package() {
  (cd "$root/python" && VIRTUAL_ENV="$venv" "$venv/bin/maturin" develop --release --quiet >&2)
}

if [[ -x "$py" && -f "$stamp" && "$(cat "$stamp")" == "$want" ]]; then
  install_package; echo "$py"; exit 0
fi

rm -rf "$venv"
if ! python3 -m venv "$venv" >/dev/null 2>&1; then
  rm -rf "$venv"
  if [[ "$(id -u)" == 0 ]] && command -v apt-get >/dev/null; then
    ver="$(python3 -c 'import sys; print(f"{sys.version_info[0]}.{sys.version_info[1]}")')"
    apt-get update -qq >&2
    DEBIAN_FRONTEND=noninteractive apt-get install -y -qq python3-venv >&2 \
      || DEBIAN_FRONTEND=noninteractive apt-get install -y -qq "python$ver-venv" >&2
    python3 -m venv "$venv"
  else
    echo "python3 -m venv failed; install python3-venv" >&2; exit 1
  fi
fi
"$py" -m pip install -q --disable-pip-version-check --upgrade pip >&2 || true
"$py" -m pip install -q --disable-pip-version-check -r "$req" >&2
install_package
echo "$want" > "$stamp"
echo "$py"
