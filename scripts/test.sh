#!/usr/bin/env bash
# The project's test command (README, .ci/run): installs what the tests need on a fresh
# machine, runs every test of the workspace, the library's again without std, then the
# outside checks (scripts/check_*.py: MuJoCo, Pinocchio and check_urdf on the exported
# MJCF/URDF, the servo runs in MuJoCo, the seed's run in plain Python).
#
# Needs: Rust (cargo); chromium at /usr/bin/chromium (or $CHROMIUM), node and npm for the
# browser test of `hexabot view`; python3 with its venv module for the outside checks.
# On Debian/Ubuntu the missing system packages are installed with apt-get (as root, or
# through sudo); elsewhere the script names them and stops.
set -euo pipefail
cd "$(dirname "$0")/.."
target="${CARGO_TARGET_DIR:-target}"

# System packages. The browser test (crates/hexabot-cli/tests/view_browser.rs) needs
# chromium, node and npm, and playwright-core (pinned in
# crates/hexabot-cli/tests/browser/package-lock.json; it drives the system chromium and
# downloads no browser). The outside checks need python3 and venv (Debian's python3-venv),
# and urdfdom's check_urdf (Debian's liburdfdom-tools) for the robot's URDF.
need_apt=()
[ -x "${CHROMIUM:-/usr/bin/chromium}" ] || need_apt+=(chromium)
command -v node >/dev/null 2>&1 || need_apt+=(nodejs)
command -v npm >/dev/null 2>&1 || need_apt+=(npm)
command -v python3 >/dev/null 2>&1 || need_apt+=(python3)
python3 -c 'import ensurepip, venv' >/dev/null 2>&1 || need_apt+=(python3-venv)
command -v check_urdf >/dev/null 2>&1 || need_apt+=(liburdfdom-tools)
# `hexabot drive --gamepad` (the hexabot-cli feature `gamepad`, gilrs) links libudev.
command -v pkg-config >/dev/null 2>&1 || need_apt+=(pkg-config)
pkg-config --exists libudev 2>/dev/null || need_apt+=(libudev-dev)
if [ ${#need_apt[@]} -gt 0 ]; then
  if ! command -v apt-get >/dev/null 2>&1; then
    echo "scripts/test.sh: missing ${need_apt[*]} (Debian package names) and no apt-get here." >&2
    echo "Install them with this system's package manager: chromium (at /usr/bin/chromium, or set CHROMIUM=/path/to/chromium)," >&2
    echo "Node.js with npm, Python 3 (3.9 or later) with its venv module, pkg-config and libudev's headers; then run scripts/test.sh again." >&2
    exit 1
  fi
  if [ "$(id -u)" -eq 0 ]; then
    as_root=()
  elif command -v sudo >/dev/null 2>&1; then
    echo "scripts/test.sh: installing ${need_apt[*]} with sudo apt-get" >&2
    as_root=(sudo)
  else
    echo "scripts/test.sh: missing ${need_apt[*]}; run as root or install sudo, or: apt-get install -y ${need_apt[*]}" >&2
    exit 1
  fi
  "${as_root[@]}" apt-get update
  "${as_root[@]}" env DEBIAN_FRONTEND=noninteractive apt-get install -y "${need_apt[@]}"
fi
browser=crates/hexabot-cli/tests/browser
if [ ! -d "$browser/node_modules/playwright-core" ] || [ "$browser/package-lock.json" -nt "$browser/node_modules/.package-lock.json" ]; then
  PLAYWRIGHT_SKIP_BROWSER_DOWNLOAD=1 npm ci --prefix "$browser" --no-audit --no-fund
fi

# The outside checks' virtual environment, made once and reused while
# scripts/requirements-checks.txt is unchanged.
pyenv="$target/pyenv"
requirements=scripts/requirements-checks.txt
if [ ! -x "$pyenv/bin/python" ] || [ ! -f "$pyenv/.installed" ] || [ "$requirements" -nt "$pyenv/.installed" ]; then
  rm -rf "$pyenv"
  python3 -m venv "$pyenv"
  "$pyenv/bin/python" -m pip install --quiet --disable-pip-version-check -r "$requirements"
  touch "$pyenv/.installed"
fi

export HEXABOT_BROWSER_TEST=required
cargo test --workspace --locked

# The library without the standard library (no_std + alloc, for a microcontroller;
# docs/guide/microcontroller.md): its lints, with and without serde, then its tests with
# that feature set. tests/no_std_bits.rs compares the no_std build's results bit for bit
# with those the std build's run just above wrote.
echo "== crates/hexabot without std (clippy, cargo test --no-default-features)"
cargo clippy -p hexabot --no-default-features --locked -- -D warnings
cargo clippy -p hexabot --no-default-features --features serde --locked -- -D warnings
HEXABOT_NO_STD_BITS=required cargo test -p hexabot --no-default-features --locked --lib --tests
# The same library for a microcontroller (Cortex-M4F / M7), when rustup can install
# the target; without it the embedded build is skipped and says so.
if command -v rustup >/dev/null 2>&1 && rustup target add thumbv7em-none-eabihf >/dev/null 2>&1; then
  cargo build -p hexabot --no-default-features --features serde --locked --target thumbv7em-none-eabihf
else
  echo "scripts/test.sh: no thumbv7em-none-eabihf target (rustup target add thumbv7em-none-eabihf): embedded build skipped" >&2
fi

# The gamepad build (off by default: it needs libudev, installed above): its lints, the
# command's own tests (the gilrs adapter) and the drive's, with the feature on.
echo "== hexabot-cli --features gamepad (clippy, tests)"
cargo clippy -p hexabot-cli --all-targets --locked --features gamepad -- -D warnings
cargo test -p hexabot-cli --locked --features gamepad --bin hexabot --test drive_cli

# The browser test's figures (frames per second, load time), also in the README.
figures="$target/tmp/view-browser/result.json"
if [ -f "$figures" ]; then echo "hexabot view browser test: $(tr -d ' \n' < "$figures")"; fi
figures="$target/tmp/view-browser-robot/result.json"
if [ -f "$figures" ]; then echo "hexabot view --robot browser test: $(tr -d ' \n' < "$figures")"; fi
figures="$target/tmp/view-browser-live/result.json"
if [ -f "$figures" ]; then echo "hexabot view --robot --live browser test: $(tr -d ' \n' < "$figures")"; fi

export HEXABOT_BIN="$target/debug/hexabot"

# The Python package (crates/hexabot-py), built by pip through its maturin backend into
# the same virtual environment, then its pytest suite (which also runs the command
# above for the same-input comparisons). The dev profile: the library's dependencies
# are already built for it, and the suite runs in seconds on it (docs/guide/python.md).
# (tests/test_physics.py among them: the planned walk on MuJoCo's floor.)
echo "== crates/hexabot-py (pip install, pytest)"
start=$SECONDS
MATURIN_PEP517_ARGS="--profile dev" "$pyenv/bin/python" -m pip install --quiet --disable-pip-version-check \
  "./crates/hexabot-py[test]"
MPLBACKEND=Agg "$pyenv/bin/python" -m pytest -q crates/hexabot-py/tests
echo "   ($((SECONDS - start)) s)"

# The outside checks, on the binary `cargo test` just built; each must pass.
passed=0
failed=()
for check in check_urdf check_mjcf check_robot_export check_servo_mujoco check_ik_reference check_seed_reference; do
  echo "== scripts/$check.py"
  start=$SECONDS
  if "$pyenv/bin/python" "scripts/$check.py"; then
    passed=$((passed + 1))
  else
    failed+=("$check")
  fi
  echo "   ($((SECONDS - start)) s)"
done
echo "outside: $passed passed, ${#failed[@]} failed"
if [ ${#failed[@]} -gt 0 ]; then
  echo "scripts/test.sh: failed outside checks: ${failed[*]}" >&2
  exit 1
fi
