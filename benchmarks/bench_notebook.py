"""From a browser event to the new frame sent: the notebook viewer's latency, in a real kernel.

Starts an ipykernel from this Python (jupyter_client), makes a `Viewer` there (default: the teapot in Phong at
640×480), and feeds it drag events as the browser's would arrive (`handle_event`), one at a time: each repeat
times the event until jupyter-rfb has sent the frame's message on the kernel's iopub socket. jupyter-rfb's own
draw path does the work (request_draw → get_frame → JPEG encode → comm send); the parts are the viewer's
`frame()` (draw + read-back + quantize, timed here around it), jupyter-rfb's encode time, and the comm send; the rest of the
total is the event handling and one turn of the event loop. The frame confirmation a browser would send is
written into the widget after each frame, so the viewer never waits on a frame in flight. "delivered" is when
this process (standing in for the Jupyter server) received the message, by the same clock.

    .venv/bin/python benchmarks/bench_notebook.py [--size 640x480] [--mode phong] [--repeats 40] [--json out.json]
"""

from __future__ import annotations

import argparse
import json
import os
import statistics
import sys
import time
from pathlib import Path

from jupyter_client.manager import start_new_kernel

from common import load_text

ROOT = Path(__file__).resolve().parents[1]
BUDGET_MS = 100.0

KERNEL_CODE = """
import asyncio, time
from shading_lab.notebook import Viewer
viewer = Viewer({scene!r}, mode={mode!r}, size={size!r})
viewer._has_visible_views = True  # as the browser's view reports once it is on screen
_send = viewer.send
_frame, _drawn = viewer.frame, {{"seconds": 0.0}}

def _timed_frame():
    start = time.perf_counter()
    frame = _frame()
    _drawn["seconds"] = time.perf_counter() - start
    return frame

viewer.frame = _timed_frame

async def _bench(repeats):
    rows = []
    for i in range(repeats + 3):
        loop = asyncio.get_running_loop()
        sent = loop.create_future()
        part = {{}}

        def send(msg, buffers):
            start = time.perf_counter()
            _send(msg, buffers)
            part["send"] = time.perf_counter() - start
            if not sent.done():
                sent.set_result(msg)

        viewer.send = send
        encoded = viewer._rfb_stats["img_encoding_sum"]
        x = 100.0 + 6.0 * (i % 20)
        start = time.perf_counter()
        if i == 0:
            viewer.handle_event({{"type": "pointer_down", "x": x, "y": 200.0, "button": 1, "buttons": (1,),
                                  "modifiers": ()}})
        viewer.handle_event({{"type": "pointer_move", "x": x + 6.0, "y": 200.0, "button": 1, "buttons": (1,),
                              "modifiers": ()}})
        msg = await sent
        total = time.perf_counter() - start
        viewer._frame_feedback = {{"index": msg["index"], "timestamp": msg["timestamp"], "localtime": time.time()}}
        if i >= 3:  # the first frames compile the program and fill the caches
            rows.append({{"index": msg["index"], "total": total, "render": _drawn["seconds"],
                          "encode": viewer._rfb_stats["img_encoding_sum"] - encoded, "send": part["send"],
                          "mimetype": msg["mimetype"]}})
        await asyncio.sleep(0.02)
    viewer.send = _send
    return rows

_rows = await _bench({repeats})
print(__import__("json").dumps(_rows))
"""


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--size", default="640x480")
    parser.add_argument("--mode", default="phong")
    parser.add_argument("--scene", type=Path, default=ROOT / "scenes" / "teapot.toml")
    parser.add_argument("--repeats", type=int, default=40)
    parser.add_argument("--json", type=Path, help="also write the results here")
    args = parser.parse_args()
    size = tuple(int(v) for v in args.size.lower().split("x"))
    env = {**os.environ, "PYTHONPATH": os.pathsep.join(filter(None, (str(ROOT), os.environ.get("PYTHONPATH"))))}
    load_before = load_text()
    manager, client = start_new_kernel(kernel_name="python3", env=env)
    arrivals: dict[int, float] = {}
    printed: list[str] = []

    def hook(msg: dict) -> None:
        content = msg["content"]
        frame = content.get("data", {}).get("content", {}) if msg["msg_type"] == "comm_msg" else {}
        if frame.get("type") == "framebufferdata":
            arrivals[frame["index"]] = time.time() - frame["timestamp"]
        elif msg["msg_type"] == "stream":
            printed.append(content["text"])
        elif msg["msg_type"] == "error":
            printed.append("\n".join(content["traceback"]))

    try:
        code = KERNEL_CODE.format(scene=str(args.scene), mode=args.mode, size=size, repeats=args.repeats)
        reply = client.execute_interactive(code, timeout=600, output_hook=hook)
    finally:
        client.stop_channels()
        manager.shutdown_kernel(now=True)
    if reply["content"]["status"] != "ok":
        print("".join(printed), file=sys.stderr)
        return 1
    rows = json.loads("".join(printed).strip().splitlines()[-1])
    for row in rows:
        row["delivered"] = arrivals.get(row["index"], float("nan"))

    def ms(key: str) -> tuple[float, float, float]:
        values = [r[key] * 1000.0 for r in rows]
        return statistics.median(values), min(values), max(values)

    print(f"notebook viewer, {args.scene.name} in {args.mode} at {size[0]}x{size[1]}: event -> frame sent, "
          f"{len(rows)} repeats ({rows[0]['mimetype']} while dragging)")
    for key, label in (("render", "render (draw, read back, quantize)"), ("encode", "encode (jupyter-rfb)"),
                       ("send", "send (comm message on iopub)"), ("total", "event -> frame sent"),
                       ("delivered", "sent -> received by the client")):
        median, lo, hi = ms(key)
        print(f"  {label:<36} median {median:6.1f} ms   (min {lo:6.1f}, max {hi:6.1f})")
    total = ms("total")[0]
    print(f"  budget {BUDGET_MS:.0f} ms: {'met' if total <= BUDGET_MS else 'NOT met'}")
    print(f"  load average (1, 5, 15 min): before {load_before}, after {load_text()}")
    if args.json:
        args.json.write_text(json.dumps({"size": size, "mode": args.mode, "rows": rows,
                                         "load": [load_before, load_text()]}, indent=1))
    return 0 if total <= BUDGET_MS else 1


if __name__ == "__main__":
    sys.exit(main())
