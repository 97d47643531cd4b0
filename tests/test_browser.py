"""The viewer in a real browser: JupyterLab serves a generated notebook with a `Viewer`, Debian's Chromium (driven
by Selenium through Debian's chromedriver, never a browser a tool downloads) runs it, presses a key and drags in
the page; the frame the page shows (the widget's <img>, read back as the PNG it holds) must equal an independent
headless render of the kernel's state after those events, within 2/255.

Never skipped: without chromium the test fails and says that `./lab test` installs it.
"""

from __future__ import annotations

import base64
import io
import json
import os
import pickle
import secrets
import socket
import subprocess
import sys
import time
from pathlib import Path

import numpy as np
import pytest
from PIL import Image

from shading_lab import render
from shading_lab.image import to_8bit
from shading_lab.scene import load_scene
from support.xvfb import stop_process

ROOT = Path(__file__).resolve().parents[1]
TEAPOT = ROOT / "scenes" / "teapot.toml"
CHROMIUM, CHROMEDRIVER = Path("/usr/bin/chromium"), Path("/usr/bin/chromedriver")
SIZE = (240, 180)
CHROMIUM_FLAGS = ("--headless", "--no-sandbox", "--disable-gpu", "--disable-quic", "--no-first-run",
                  "--disable-background-networking", "--disable-component-update", "--disable-sync",
                  "--disable-dev-shm-usage", "--window-size=1400,1000")
WAIT_S = 60
SERVER_EXTENSIONS_OFF = ("--ServerApp.jpserver_extensions="
                         "{'jupyter_lsp': False, 'notebook_shim': False, 'jupyter_server_terminals': False}")
"""Server extensions the test does not use, left out to start faster."""

CELL = f"""from shading_lab.notebook import Viewer
viewer = Viewer({str(TEAPOT)!r}, size={SIZE!r})
viewer"""

READ_IMG = """
const done = arguments[arguments.length - 1];
const img = document.querySelector('.renderview-wrapper img');
if (!img || !img.src || !img.complete || img.naturalWidth === 0) { done(null); return; }
fetch(img.src).then(r => r.blob()).then(blob => {
  const reader = new FileReader();
  reader.onload = () => done({type: blob.type, data: reader.result.split(',')[1], src: img.src});
  reader.readAsDataURL(blob);
}).catch(e => done({error: String(e)}));
"""

NOTEBOOK_READY = """
const app = window.jupyterapp;
if (!app) { return null; }
const panel = Array.from(app.shell.widgets('main')).find(w => w.sessionContext);
const kernel = panel && panel.sessionContext.session && panel.sessionContext.session.kernel;
return kernel && kernel.status === 'idle' ? panel.id : null;
"""


def _free_port() -> int:
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


def _until(what: str, probe, timeout: float = WAIT_S, every: float = 0.25):
    end = time.monotonic() + timeout
    while time.monotonic() < end:
        value = probe()
        if value:
            return value
        time.sleep(every)
    raise AssertionError(f"timed out after {timeout:.0f} s waiting for {what}")


@pytest.fixture
def jupyter_lab(tmp_path: Path):
    """A JupyterLab server on a free port with its own config, data and runtime folders, the kernel from this venv."""
    import urllib.request

    dirs = {name: tmp_path / name for name in ("root", "config", "data", "runtime")}
    for d in dirs.values():
        d.mkdir()
    notebook = {"cells": [{"cell_type": "code", "execution_count": None, "id": "viewer", "metadata": {},
                           "outputs": [], "source": CELL}],
                "metadata": {"kernelspec": {"name": "python3", "display_name": "Python 3", "language": "python"}},
                "nbformat": 4, "nbformat_minor": 5}
    (dirs["root"] / "viewer.ipynb").write_text(json.dumps(notebook))
    port, token = _free_port(), secrets.token_hex(16)
    env = {**os.environ, "JUPYTER_CONFIG_DIR": str(dirs["config"]), "JUPYTER_DATA_DIR": str(dirs["data"]),
           "JUPYTER_RUNTIME_DIR": str(dirs["runtime"]), "JUPYTER_PLATFORM_DIRS": "1",
           "PYTHONPATH": os.pathsep.join(filter(None, (str(ROOT), os.environ.get("PYTHONPATH"))))}
    log = (tmp_path / "jupyter.log").open("w")
    server = subprocess.Popen(
        [sys.executable, "-m", "jupyterlab", "--no-browser", f"--port={port}", "--ip=127.0.0.1",
         f"--IdentityProvider.token={token}", f"--ServerApp.root_dir={dirs['root']}", "--allow-root",
         "--ServerApp.terminals_enabled=False", SERVER_EXTENSIONS_OFF, "--LabApp.expose_app_in_browser=True",
         "--LabApp.news_url=",
         "--LabApp.extension_manager=readonly", "--LabApp.check_for_updates_class=jupyterlab.NeverCheckForUpdate"],
        env=env, stdout=log, stderr=subprocess.STDOUT)

    def up():
        try:
            with urllib.request.urlopen(f"http://127.0.0.1:{port}/api/status?token={token}", timeout=2) as r:
                return r.status == 200
        except OSError:
            return server.poll() is not None and pytest.fail(
                f"JupyterLab exited: {(tmp_path / 'jupyter.log').read_text()[-3000:]}")

    try:
        _until("JupyterLab to answer", up)
        # The notebook's kernel starts now, while the page loads: JupyterLab joins the session of the same path.
        request = urllib.request.Request(
            f"http://127.0.0.1:{port}/api/sessions?token={token}", method="POST",
            data=json.dumps({"path": "viewer.ipynb", "type": "notebook", "name": "viewer.ipynb",
                             "kernel": {"name": "python3"}}).encode(), headers={"Content-Type": "application/json"})
        with urllib.request.urlopen(request, timeout=WAIT_S) as r:
            assert r.status == 201, r.status
        yield {"url": f"http://127.0.0.1:{port}/lab/tree/viewer.ipynb?token={token}", "runtime": dirs["runtime"],
               "log": tmp_path / "jupyter.log"}
    finally:
        stop_process(server, timeout=20)
        log.close()


@pytest.fixture
def chromium(tmp_path: Path):
    if not CHROMIUM.exists() or not CHROMEDRIVER.exists():
        pytest.fail(f"the browser test needs Debian's chromium and chromium-driver ({CHROMIUM}, {CHROMEDRIVER}); "
                    "`./lab test` installs them (apt-get install chromium chromium-driver).")
    os.environ["SE_OFFLINE"] = "true"  # selenium-manager must never download a browser or a driver
    from selenium import webdriver

    options = webdriver.ChromeOptions()
    options.binary_location = str(CHROMIUM)
    for flag in (*CHROMIUM_FLAGS, f"--user-data-dir={tmp_path / 'chromium-profile'}"):
        options.add_argument(flag)
    driver = webdriver.Chrome(options=options, service=webdriver.ChromeService(executable_path=str(CHROMEDRIVER)))
    driver.set_script_timeout(20)
    try:
        yield driver
    finally:
        driver.quit()


def _kernel_state(runtime: Path, out: Path):
    """The kernel's session as the test process sees it: the shown scene and the frame size, pickled by the kernel."""
    from jupyter_client import BlockingKernelClient

    files = sorted(runtime.glob("kernel-*.json"))
    assert len(files) == 1, files
    client = BlockingKernelClient(connection_file=str(files[0]))
    client.load_connection_file()
    client.start_channels()
    try:
        code = (f"import pickle; open({str(out)!r}, 'wb').write(pickle.dumps("
                "(viewer.session.shown(), viewer.session.state, viewer.size)))")
        reply = client.execute_interactive(code, timeout=30, output_hook=lambda msg: None)
        assert reply["content"]["status"] == "ok", reply["content"]
    finally:
        client.stop_channels()
    return pickle.loads(out.read_bytes())


@pytest.mark.slow
def test_the_viewer_in_chromium_answers_a_key_and_a_drag(jupyter_lab, chromium, tmp_path: Path):
    from selenium.webdriver.common.action_chains import ActionChains
    from selenium.webdriver.common.by import By

    driver = chromium
    driver.get(jupyter_lab["url"])
    _until("JupyterLab with the notebook and its kernel", lambda: driver.execute_script(NOTEBOOK_READY))
    driver.execute_script("const app = window.jupyterapp; app.shell.activateById(arguments[0]);"
                          "return app.commands.execute('notebook:run-all-cells');",
                          driver.execute_script(NOTEBOOK_READY))
    first = _until("the viewer's first frame", lambda: driver.execute_async_script(READ_IMG), every=0.5)
    assert "error" not in first, first
    img = driver.find_element(By.CSS_SELECTOR, ".renderview-wrapper img")
    file_camera = load_scene(TEAPOT).camera

    ActionChains(driver).move_to_element(img).click().pause(0.3).send_keys("2").pause(0.5) \
        .click_and_hold().move_by_offset(15, 5).move_by_offset(15, 5).pause(0.1).release().perform()

    def settled():
        shown = driver.execute_async_script(READ_IMG)
        if not shown or shown.get("type") != "image/png":
            return None
        time.sleep(0.6)  # a later lossless frame would have replaced it by now
        again = driver.execute_async_script(READ_IMG)
        return again if again and again.get("src") == shown["src"] else None

    shown = _until("the lossless frame after the drag", settled, every=0.5)
    page = np.asarray(Image.open(io.BytesIO(base64.b64decode(shown["data"]))).convert("RGB"))
    scene, state, size = _kernel_state(jupyter_lab["runtime"], tmp_path / "state.pickle")
    assert state.mode == "flat", "the key press '2' did not reach the viewer"
    assert scene.camera.position != file_camera.position, "the drag did not reach the viewer"
    assert page.shape == (size[1], size[0], 3)
    expected = to_8bit(render(scene, size=size), scene.render.gamma)
    worst = int(np.abs(page.astype(int) - expected.astype(int)).max())
    assert worst <= 2, f"the page shows a frame {worst}/255 away from the headless render of the kernel's state"


def test_lab_installs_chromium_and_its_driver_for_test_and_shell_only(tmp_path: Path):
    """`./lab`'s browser_deps with apt and dpkg replaced by fakes (support.lab_script): both packages are installed
    when missing, and only the `test` and `shell` commands ask for them."""
    from support.lab_script import run_lab

    result, calls = run_lab(tmp_path, "browser_deps", installed="", candidates="chromium chromium-driver")
    assert result.returncode == 0, result.stderr
    assert any(c.startswith("install") and {"chromium", "chromium-driver"} <= set(c.split()) for c in calls), calls
    script = (ROOT / "lab").read_text()
    commands = script[script.index('case "$cmd" in'):]
    for command in ("test", "shell", "render"):
        branch = commands[commands.index(f"  {command})"):].split(";;")[0]
        assert ("browser_deps" in branch) == (command != "render"), (command, branch)
