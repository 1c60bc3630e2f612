#!/usr/bin/env bash
# The project's test command (README, .ci/run): installs what the tests need on a fresh
# machine, then runs every test of the workspace.
set -euo pipefail
cd "$(dirname "$0")/.."

# The browser test of `hexabot view` (crates/hexabot-cli/tests/view_browser.rs) needs
# Debian's chromium, node and npm, and playwright-core (pinned in
# crates/hexabot-cli/tests/browser/package-lock.json; it drives the system chromium and
# downloads no browser).
need_apt=()
[ -x /usr/bin/chromium ] || need_apt+=(chromium)
command -v node >/dev/null 2>&1 || need_apt+=(nodejs)
command -v npm >/dev/null 2>&1 || need_apt+=(npm)
if [ ${#need_apt[@]} -gt 0 ]; then
  apt-get update
  DEBIAN_FRONTEND=noninteractive apt-get install -y "${need_apt[@]}"
fi
browser=crates/hexabot-cli/tests/browser
if [ ! -d "$browser/node_modules/playwright-core" ] || [ "$browser/package-lock.json" -nt "$browser/node_modules/.package-lock.json" ]; then
  PLAYWRIGHT_SKIP_BROWSER_DOWNLOAD=1 npm ci --prefix "$browser" --no-audit --no-fund
fi
export HEXABOT_BROWSER_TEST=required

cargo test --workspace --locked

# The browser test's figures (frames per second, load time), also in the README.
figures="${CARGO_TARGET_DIR:-target}/tmp/view-browser/result.json"
if [ -f "$figures" ]; then echo "hexabot view browser test: $(tr -d ' \n' < "$figures")"; fi
figures="${CARGO_TARGET_DIR:-target}/tmp/view-browser-robot/result.json"
if [ -f "$figures" ]; then echo "hexabot view --robot browser test: $(tr -d ' \n' < "$figures")"; fi
