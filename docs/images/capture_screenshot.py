"""Regenerate docs/images/recording.png: a real recording in the Rerun web viewer, in headless Chromium.

    vta run --fast --record /tmp/shot.rrd --audio vta_runtime/assets/commands/go_to_the_kitchen.wav
    rerun --serve-web /tmp/shot.rrd --web-viewer-port 9091 --port 9878 &
    python docs/images/capture_screenshot.py \
        "http://127.0.0.1:9091/?url=rerun%2Bhttp%3A%2F%2F127.0.0.1%3A9878%2Fproxy&renderer=webgl" \
        docs/images/recording.png 100

Needs Debian's `chromium` and the `websockets` package. WebGL runs on SwiftShader (no GPU); on a
2-core machine the viewer needs about 100 s to take in a short recording, hence the long wait.
"""
import asyncio
import base64
import json
import subprocess
import sys
import time
import urllib.request

import websockets

PORT = 9333


async def shoot(ws_url: str, url: str, out: str, wait_s: float) -> None:
    async with websockets.connect(ws_url, max_size=None) as ws:
        n = 0

        async def call(method: str, **params):
            nonlocal n
            n += 1
            await ws.send(json.dumps({"id": n, "method": method, "params": params}))
            while True:
                msg = json.loads(await ws.recv())
                if msg.get("id") == n:
                    return msg

        await call("Emulation.setDeviceMetricsOverride", width=1600, height=900, deviceScaleFactor=1, mobile=False)
        await call("Page.navigate", url=url)
        await asyncio.sleep(wait_s)  # the viewer streams the recording in; there is no "done" event
        shot = await call("Page.captureScreenshot", format="png")
        with open(out, "wb") as f:
            f.write(base64.b64decode(shot["result"]["data"]))


def main(url: str, out: str, wait_s: float) -> None:
    proc = subprocess.Popen(["chromium", "--headless", "--no-sandbox", "--enable-unsafe-swiftshader", "--use-gl=angle",
                             "--use-angle=swiftshader", "--disable-background-networking", "--no-first-run",
                             "--window-size=1600,900", f"--remote-debugging-port={PORT}", "about:blank"],
                            stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
    try:
        for _ in range(100):
            try:
                tabs = json.load(urllib.request.urlopen(f"http://127.0.0.1:{PORT}/json"))
                break
            except OSError:
                time.sleep(0.2)
        else:
            raise SystemExit("chromium did not open its debugging port")
        page = next(t for t in tabs if t["type"] == "page")
        asyncio.run(shoot(page["webSocketDebuggerUrl"], url, out, wait_s))
    finally:
        proc.terminate()
        proc.wait(10)


if __name__ == "__main__":
    main(sys.argv[1], sys.argv[2], float(sys.argv[3]) if len(sys.argv) > 3 else 100.0)
