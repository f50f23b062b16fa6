#!/usr/bin/env bash
# Screenshot of the Rerun 0.36 web viewer showing a real recording (SCENARIO, default
# finger-press).
# Run from the repo root, as root, on Debian bookworm:  scripts/viewer-screenshot.sh
# Writes docs/figures/viewer-$SCENARIO.png (1600x1000). SCENARIO=compare:NAME records
# `arns compare NAME --connect` (both runs side by side) into docs/figures/viewer-compare-NAME.png.
#
# Why the web viewer: the native viewer under Xvfb shows a black window (llvmpipe);
# the wasm web viewer in headless Chromium (SwiftShader) renders fine, but needs
# ~45-60 s after page load before it has drawn (measured on this 2-core machine),
# and it then ingests the ~30 MiB recording slowly: about 7 s of sim_time per
# minute of waiting (50 s wait -> data up to ~7 s, 150 s -> ~15 s), so the default
# wait is long enough for the whole run (~20 s of sim_time).
#
# Env overrides: WAIT_S (default 230), WEB_PORT (9090), GRPC_PORT (9877), OUT_PNG, ACTIONS.
#
# ACTIONS (default none): after loading, the time cursor is put at the end of the recording;
# with ACTIONS, playback is then paused and each action is done in turn, 3 s apart, before
# the screenshot. Separated by white space, in viewport pixels of the 1600x1000 page:
#   click:X,Y  key:NAME  wheel:X,Y,DELTA[,TIMES] (zooms a 3D view)
#   drag:X1,Y1,X2,Y2 (left button: orbit a 3D view)  rdrag:X1,Y1,X2,Y2 (right button: pan)
# The time bar (y 916) spans 0 s at x 200 to the end of the recording at x 1570, so a click
# there sets the time. docs/skin.md gives the forearm-bump figure's actions.
set -euo pipefail

WAIT_S=${WAIT_S:-230}
WEB_PORT=${WEB_PORT:-9090}
GRPC_PORT=${GRPC_PORT:-9877}
SCENARIO=${SCENARIO:-finger-press}
OUT_PNG=${OUT_PNG:-docs/figures/viewer-${SCENARIO//:/-}.png}
[ -f Cargo.toml ] || { echo "viewer-screenshot: run from the repo root" >&2; exit 1; }
start=$(date +%s)

tmp=$(mktemp -d /tmp/viewer-shot.XXXXXX)
pids=()
cleanup() {
  for p in "${pids[@]}"; do kill "$p" 2>/dev/null || true; done
  for p in "${pids[@]}"; do wait "$p" 2>/dev/null || true; done
  rm -rf "$tmp"
}
trap cleanup EXIT INT TERM

# --- 1. tools -------------------------------------------------------------
export DEBIAN_FRONTEND=noninteractive
need=()
for p in chromium python3-venv; do
  dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || need+=("$p")
done
# Node.js/npm may come from outside Debian (as on these machines): only install Debian's
# when the commands are missing, since Debian's npm conflicts with a foreign nodejs.
command -v node >/dev/null 2>&1 || need+=(nodejs)
command -v npm >/dev/null 2>&1 || need+=(npm)
if [ ${#need[@]} -gt 0 ]; then
  echo "viewer-screenshot: apt-get install ${need[*]}" >&2
  apt-get update -qq
  apt-get install -y -qq "${need[@]}"
fi

# The Rerun binary itself, not the PyPI wrapper script (which runs it as a child process that
# a kill of the wrapper would leave serving the ports, to be screenshotted by the next run).
RERUN=$(bash scripts/setup-rerun.sh)
for port in "$WEB_PORT" "$GRPC_PORT"; do
  if (exec 3<>"/dev/tcp/127.0.0.1/$port") 2>/dev/null; then
    echo "viewer-screenshot: port $port is in use (an old viewer?); stop it or set WEB_PORT/GRPC_PORT" >&2
    exit 1
  fi
done

echo "viewer-screenshot: npm install playwright-core" >&2
mkdir -p "$tmp/pw"
(cd "$tmp/pw" && npm init -y >/dev/null && npm install --silent --no-audit --no-fund playwright-core >/dev/null)

# --- 2. recording ---------------------------------------------------------
# The workspace's build, as CI makes it (`cargo run` of the binary alone would unify other
# dependency features and rebuild rerun).
cargo build --release --workspace --all-targets
target=$(cargo metadata --format-version 1 --no-deps |
  python3 -c 'import json, sys; print(json.load(sys.stdin)["target_directory"])')
arns="$target/release/arns"
rrd="$tmp/${SCENARIO//:/-}.rrd"
echo "viewer-screenshot: recording $SCENARIO" >&2
case "$SCENARIO" in
  compare:*)
    # `arns compare NAME --connect` into a receiver that saves the live recording.
    # Job control on: a background job of a script otherwise ignores SIGINT, and the
    # receiver closes its file on SIGINT.
    set -m
    "$RERUN" --bind 127.0.0.1 --port "$GRPC_PORT" --save "$rrd" >"$tmp/rx.log" 2>&1 &
    rx=$!
    set +m
    until (exec 3<>"/dev/tcp/127.0.0.1/$GRPC_PORT") 2>/dev/null; do sleep 0.2; done
    "$arns" compare "${SCENARIO#compare:}" --connect="rerun+http://127.0.0.1:$GRPC_PORT/proxy" \
      --realtime=0 --out "$tmp/compare" >/dev/null
    kill -INT "$rx"
    wait "$rx" || true
    ;;
  *) "$arns" run "$SCENARIO" --rrd "$rrd" ;;
esac
[ -s "$rrd" ] || { echo "viewer-screenshot: no recording at $rrd" >&2; exit 1; }

# --- 3. serve it (127.0.0.1 only) -----------------------------------------
"$RERUN" --serve-web --bind 127.0.0.1 --web-viewer-port "$WEB_PORT" --port "$GRPC_PORT" \
  "$rrd" >"$tmp/rerun.log" 2>&1 &
pids+=($!)
for _ in $(seq 1 60); do
  (exec 3<>"/dev/tcp/127.0.0.1/$WEB_PORT") 2>/dev/null && break
  kill -0 "${pids[0]}" 2>/dev/null || { cat "$tmp/rerun.log" >&2; exit 1; }
  sleep 0.5
done

# --- 4. screenshot --------------------------------------------------------
cat >"$tmp/pw/shot.js" <<'JS'
const { chromium } = require('playwright-core');
(async () => {
  const [url, out, waitS, actions] =
    [process.argv[2], process.argv[3], +process.argv[4], process.argv[5] || ''];
  const browser = await chromium.launch({ executablePath: '/usr/bin/chromium', args: [
    '--no-sandbox', '--use-angle=swiftshader', '--enable-unsafe-swiftshader',
    '--ignore-gpu-blocklist', '--disable-background-networking',
    '--disable-component-update', '--disable-sync', '--no-first-run'] });
  const page = await browser.newPage({ viewport: { width: 1600, height: 1000 } });
  await page.goto(url);
  await page.waitForTimeout(waitS * 1000);   // wasm viewer loads + renders on the CPU
  await page.mouse.click(1000, 960);          // focus the (empty) streams area
  await page.keyboard.press('End');           // time cursor to the end of the recording
  if (actions) {
    await page.waitForTimeout(2000);
    await page.keyboard.press('Space');       // pause: a click on the time bar would play on
    for (const action of actions.split(/\s+/).filter(Boolean)) {
      const [kind, args] = action.split(':');
      const v = args.split(',').map(Number);
      if (kind === 'click') await page.mouse.click(v[0], v[1]);
      else if (kind === 'key') await page.keyboard.press(args);
      else if (kind === 'wheel') {
        await page.mouse.move(v[0], v[1]);
        for (let k = 0; k < (v[3] || 1); k++) {
          await page.mouse.wheel(0, v[2]);
          await page.waitForTimeout(400);
        }
      } else if (kind === 'drag' || kind === 'rdrag') {
        const button = kind === 'drag' ? 'left' : 'right';
        await page.mouse.move(v[0], v[1]);
        await page.mouse.down({ button });
        await page.mouse.move(v[2], v[3], { steps: 10 });
        await page.mouse.up({ button });
      } else throw new Error(`unknown action ${action}`);
      await page.mouse.move(800, 990);        // no hover tooltip in the picture
      await page.waitForTimeout(3000);
    }
  }
  await page.waitForTimeout(10000);
  await page.screenshot({ path: out });
  await browser.close();
})().catch(e => { console.error(e); process.exit(1); });
JS
url="http://127.0.0.1:$WEB_PORT?url=rerun%2Bhttp%3A%2F%2Flocalhost%3A$GRPC_PORT%2Fproxy"
echo "viewer-screenshot: screenshot (waits ${WAIT_S}+10 s)" >&2
mkdir -p "$(dirname "$OUT_PNG")"
(cd "$tmp/pw" && node shot.js "$url" "$tmp/shot.png" "$WAIT_S" "${ACTIONS:-}")
cp "$tmp/shot.png" "$OUT_PNG"
echo "viewer-screenshot: wrote $OUT_PNG ($(stat -c %s "$OUT_PNG") bytes) in $(( $(date +%s) - start )) s" >&2
