"""The tuning page end to end (issue 16): ``dobadrc app`` started as a user starts it,
driven by a real headless Chromium (Debian's ``chromium`` through Playwright).

Checked: the page draws every Bode and response plot with data and shows the ISE; typing a
new wn for the y1 channel changes the ISE shown to the value ``dobadrc run`` gives for the
config the page exports (1e-6 relative; the page and ``run`` use the same parser and engine,
so in practice they agree to the printed digits); the exported config parses to the tuning on
the page; the response CSV downloads; the server listens on 127.0.0.1 only; Ctrl-C stops it
with status 0.  A screenshot lands in the test's output folder.
"""

import json
import math
import os
import pathlib
import shutil
import signal
import socket
import subprocess
import sys
import time
import tomllib

import pytest

pytest.importorskip("panel")
sync_api = pytest.importorskip("playwright.sync_api")
CHROMIUM = shutil.which("chromium") or "/usr/bin/chromium"
if not os.path.exists(CHROMIUM):
    pytest.skip("Debian's chromium is not installed", allow_module_level=True)

from dobadrc.app._plots import STALE_FILL  # noqa: E402

#: one worker starts the server once for both tests (pytest -n 2 --dist loadgroup)
pytestmark = pytest.mark.xdist_group("app")

#: Chromium on a machine with no outside network (no first-run, sync or update traffic)
FLAGS = [
    "--no-sandbox",
    "--disable-gpu",
    "--disable-quic",
    "--no-first-run",
    "--disable-background-networking",
    "--disable-component-update",
    "--disable-sync",
]


def _free_port():
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


@pytest.fixture(scope="module")
def app():
    port = _free_port()
    env = {**os.environ, "PYTHONUNBUFFERED": "1"}
    env.pop("DISPLAY", None)
    proc = subprocess.Popen([sys.executable, "-m", "dobadrc", "app", "--port", str(port),
                             "--no-browser"], stdout=subprocess.PIPE, stderr=subprocess.STDOUT,
                            text=True, env=env)  # fmt: skip
    lines, t0 = [], time.time()
    while time.time() - t0 < 180:
        line = proc.stdout.readline()
        lines.append(line)
        if "serving" in line or proc.poll() is not None:
            break
    assert f"http://127.0.0.1:{port}/" in lines[-1], "".join(lines)
    # the start-up says what it is doing before it serves (a cold start compiles for a minute)
    said = "".join(lines[:-1])
    assert "building the plant" in said and "first run done" in said, said
    yield proc, port
    if proc.poll() is None:
        proc.send_signal(signal.SIGINT)
        out, _ = proc.communicate(timeout=30)
        assert proc.returncode == 0, out
        assert "stopped" in out


def _listening(port):
    """Local addresses of the sockets listening on ``port`` (from /proc/net/tcp, tcp6)."""
    found = []
    for name in ("tcp", "tcp6"):
        path = pathlib.Path("/proc/net") / name
        if not path.exists():
            continue
        for row in path.read_text().splitlines()[1:]:
            local, state = row.split()[1], row.split()[3]
            addr, p = local.split(":")
            if int(p, 16) == port and state == "0A":  # 0A: LISTEN
                found.append(addr)
    return found


def test_listens_on_127_0_0_1_only(app):
    _, port = app
    addrs = _listening(port)
    assert addrs == ["0100007F"], addrs  # 127.0.0.1, little-endian hex, and nothing else
    with socket.create_connection(("127.0.0.1", port), timeout=5):
        pass
    others = {"127.0.0.2"} | {
        a[4][0] for a in socket.getaddrinfo(socket.gethostname(), None, socket.AF_INET)
    } - {"127.0.0.1"}  # fmt: skip
    for host in sorted(others):
        with pytest.raises(OSError):
            socket.create_connection((host, port), timeout=3).close()


def test_requests_for_another_host_are_refused_and_pages_carry_a_csp(app):
    # a page elsewhere that rebinds its name to 127.0.0.1 sends Host: its own name
    import http.client

    _, port = app
    for host, status in ((f"127.0.0.1:{port}", 200), (f"localhost:{port}", 200),
                         ("evil.example:80", 403), (f"attacker.test:{port}", 403)):  # fmt: skip
        c = http.client.HTTPConnection("127.0.0.1", port, timeout=30)
        c.request("GET", "/", headers={"Host": host})
        r = c.getresponse()
        body = r.read()
        assert r.status == status, (host, r.status)
        assert "default-src 'self'" in r.getheader("Content-Security-Policy")
        assert (status == 403) == (body == b"")
        c.close()


def _ise(page, name):
    """The ISE the page shows (4 significant digits), returned with every digit (its title)."""
    # both read in one evaluation: the page replaces the whole table on an update, so two
    # separate reads can see the old cell's title and the new cell's text
    title, text = page.locator(f"#ise-{name}").evaluate("c => [c.title, c.innerText]")
    full = float(title)
    assert text == f"{full:.4g}"
    return full


def _wait(cond, timeout=60.0):
    t0 = time.time()
    while time.time() - t0 < timeout:
        if cond():
            return True
        time.sleep(0.1)
    return False


#: per channel, the Bokeh models whose data must be drawn (finite, non-empty)
PLOTS = [f"{k}-{c}" for c in ("y1", "y2") for k in ("bode", "y", "e", "u", "z")]
JS_DATA = """names => names.map(n => {
  const doc = window.Bokeh.documents[0];
  const fig = doc.get_model_by_name(n);
  if (!fig) return [n, -1];
  const r = fig.renderers[0];
  const data = r.data_source.data;
  const col = Object.keys(data).filter(k => k !== 't' && k !== 'w')[0];
  const v = Array.from(data[col] || []);
  return [n, v.filter(x => Number.isFinite(x)).length];
})"""


JS_FILL = """names => names.map(
  n => window.Bokeh.documents[0].get_model_by_name(n).background_fill_color)"""


def test_page_end_to_end(app, tmp_path):
    from dobadrc.cli import main

    _, port = app
    with sync_api.sync_playwright() as p:
        browser = p.chromium.launch(executable_path=CHROMIUM, args=FLAGS)
        page = browser.new_page(viewport={"width": 1500, "height": 1000}, accept_downloads=True)
        page.goto(f"http://127.0.0.1:{port}/")
        page.wait_for_selector("#ise-y1", timeout=60_000)
        assert _wait(lambda: page.get_by_text("margins: computing").count() == 0)
        assert page.get_by_text("deg").count() >= 2  # the phase margins are shown
        counts = dict(page.evaluate(JS_DATA, PLOTS))
        assert all(counts[n] > 100 for n in PLOTS), counts  # every plot has its data
        assert page.locator("canvas").count() >= len(PLOTS)
        # the loop's Bode plots come with the margins (their numbers: test_app_numbers)
        loops = ["loop-y1", "loop-y2"]
        assert _wait(lambda: all(c > 100 for _, c in page.evaluate(JS_DATA, loops)))
        titles = page.evaluate(
            "ns => ns.map(n => window.Bokeh.documents[0].get_model_by_name(n).title.text)", loops
        )
        assert all(t.endswith("on the plant") for t in titles), titles
        ise0 = _ise(page, "y1")
        assert ise0 == pytest.approx(
            0.0031831, rel=1e-4
        )  # docs/guide/crane.rst: DOB+ADRC, force injection

        box = page.locator(".y1-wn input")
        box.fill("5")
        box.press("Enter")
        assert _wait(lambda: _ise(page, "y1") != ise0), "the ISE did not change"
        assert _wait(lambda: page.get_by_text("margins: computing").count() == 0)
        shown = _ise(page, "y1"), _ise(page, "y2")

        # a refused value (a limit whose low side is above its high side): the reason shown,
        # the plots greyed as the last accepted values; cleared, they are drawn again on white
        def fills():
            return page.evaluate(JS_FILL, PLOTS)

        hi, lo = page.locator(".y1-limit-hi input"), page.locator(".y1-limit-lo input")
        hi.fill("1")  # a continuous channel saturated at 1 V: accepted
        hi.press("Enter")
        assert _wait(lambda: _ise(page, "y1") != shown[0]), "the limit did not act"
        lo.fill("5")
        lo.press("Enter")
        assert _wait(lambda: page.locator("#message").count() == 1)
        assert "lo < hi" in page.locator("#message").inner_text()
        assert _wait(lambda: set(fills()) == {STALE_FILL}), fills()
        lo.fill("")
        lo.press("Enter")
        assert _wait(lambda: page.locator("#message").count() == 0)
        assert _wait(lambda: set(fills()) == {"#ffffff"}), fills()
        hi.fill("")
        hi.press("Enter")
        assert _wait(lambda: _ise(page, "y1") == shown[0]), "clearing the limit did not undo it"
        page.screenshot(path=str(tmp_path / "app.png"), full_page=True)
        assert (tmp_path / "app.png").stat().st_size > 20_000

        with page.expect_download() as dl:
            page.locator(".export-toml button").click()
        cfg_path = tmp_path / "tuned.toml"
        dl.value.save_as(cfg_path)
        with page.expect_download() as dl:
            page.locator(".export-csv button").click()
        dl.value.save_as(tmp_path / "response.csv")
        browser.close()

    cfg = tomllib.loads(cfg_path.read_text())
    y1, y2 = cfg["channel"]
    assert (y1["name"], y1["wn"], y1["zeta"], y1["eps"]) == ("y1", 5.0, 1.0, 0.2)
    assert (y2["name"], y2["wn"], y2["zeta"], y2["eps"]) == ("y2", 12.0, 1.5, 0.3)
    header = (tmp_path / "response.csv").read_text().splitlines()[0].split(",")
    assert {"t", "y1.y", "y1.r", "y1.e", "y2.command"} <= set(header)

    assert main(["run", str(cfg_path), "--out", str(tmp_path / "run")]) == 0
    summary = json.loads((tmp_path / "run" / "summary.json").read_text())
    ise = {name: c["ISE"] for name, c in summary["channels"].items()}
    for name, value in zip(("y1", "y2"), shown, strict=True):
        assert math.isclose(value, ise[name], rel_tol=1e-6), (name, value, ise[name])
    assert shown[0] != pytest.approx(ise0, rel=1e-3)


LTI_TOML = """t_final = 3.0
[plant]
kind = "lti"
A = [[0.0, 1.0, 0.0], [0.0, 0.0, 0.0], [0.0, 0.0, -0.5]]
B = [[0.0, 0.0], [2.0, 0.0], [0.0, 1.5]]
C = [[1.0, 0.0, 0.0], [0.0, 0.0, 1.0]]
D = [[0.0, 0.0], [0.0, 0.0]]
[[channel]]
name = "pos"
output = 0
input = 0
order = 2
scheme = "dob_adrc"
beta = 2.0
wn = 4.0
zeta = 1.0
eps = 0.2
sample_time = 0.005
discretization = "zoh"
reference = { kind = "bezier", initial = 0.0, final = 1.0, t0 = 0.2, tf = 1.5 }
[[channel]]
name = "lag"
output = 1
input = 1
order = 1
scheme = "roeso_adrc"
beta = 1.5
wn = 3.0
zeta = 1.0
eps = 0.3
sample_time = 0.005
discretization = "tustin"
reference = { kind = "bezier", initial = 0.0, final = -0.5, t0 = 0.5, tf = 2.0 }
"""


def _serve(cfg):
    port = _free_port()
    env = {**os.environ, "PYTHONUNBUFFERED": "1"}
    env.pop("DISPLAY", None)
    proc = subprocess.Popen([sys.executable, "-m", "dobadrc", "app", "--port", str(port),
                             "--no-browser", "--config", str(cfg)], stdout=subprocess.PIPE,
                            stderr=subprocess.STDOUT, text=True, env=env)  # fmt: skip
    line, t0 = "", time.time()
    while time.time() - t0 < 180 and "serving" not in line and proc.poll() is None:
        line = proc.stdout.readline()
    return proc, port, line


def test_a_sampled_lti_config_shows_the_ise_run_gives(tmp_path, capsys):
    # a two-channel LTI plant, both channels sampled (ZOH and Tustin): the page's ISEs are
    # those `dobadrc run` writes for the same file, and its margins are computed
    from dobadrc.cli import main

    cfg = tmp_path / "lti.toml"
    cfg.write_text(LTI_TOML)
    assert main(["run", str(cfg), "--out", str(tmp_path / "run")]) == 0
    channels = json.loads((tmp_path / "run" / "summary.json").read_text())["channels"]
    capsys.readouterr()
    assert main(["robust", "--config", str(cfg), "--margins", "--json"]) == 0
    robust = json.loads(capsys.readouterr().out)["channel_margins"]
    proc, port, line = _serve(cfg)
    try:
        assert "serving" in line, line
        with sync_api.sync_playwright() as p:
            browser = p.chromium.launch(executable_path=CHROMIUM, args=FLAGS)
            page = browser.new_page()
            page.goto(f"http://127.0.0.1:{port}/")
            page.wait_for_selector("#ise-lag", timeout=60_000)
            for name in ("pos", "lag"):
                assert _ise(page, name) == pytest.approx(channels[name]["ISE"], rel=1e-6)
            assert _wait(lambda: page.get_by_text("margins: computing").count() == 0)
            # the margins shown are the plant loops' (robust --config --margins), not the
            # nominal chains' ("lag" is 1.5 / (s + 0.5) on the plant, 1.5 / s nominally)
            for name in ("pos", "lag"):
                pm = robust[name]["phase_margin_deg"]
                row = page.locator("tr", has=page.locator(f"#ise-{name}"))
                assert f"{pm:.4g} deg" in row.inner_text(), (name, pm, row.inner_text())
            assert "on the plant" in page.locator("#margins-on").inner_text()
            assert "Traceback" not in page.content()
            browser.close()
    finally:
        proc.send_signal(signal.SIGINT)
        out, _ = proc.communicate(timeout=30)
    assert proc.returncode == 0, out
    assert "Traceback" not in out, out


def test_a_user_plant_with_an_asymmetric_limit_and_a_hostile_name(tmp_path):
    # a file `run` accepts: a thrust limit [0, 14] and an HTML name; the page shows the ISE
    # that `run` gives, no traceback, runs no script, and a closed tab leaves no error behind
    from dobadrc.cli import main

    from ..configs import QUAD_PY, QUAD_TOML

    (tmp_path / "quad.py").write_text(QUAD_PY)
    cfg = tmp_path / "q.toml"
    cfg.write_text(
        QUAD_TOML.replace(
            "t_final = 10.0", 'name = "<img src=x onerror=window.__xss=1>"\nt_final = 6.0'
        )
    )
    assert main(["run", str(cfg), "--out", str(tmp_path / "run")]) == 0
    ise = json.loads((tmp_path / "run" / "summary.json").read_text())["channels"]["z"]["ISE"]
    proc, port, line = _serve(cfg)
    try:
        assert "serving" in line, line
        with sync_api.sync_playwright() as p:
            browser = p.chromium.launch(executable_path=CHROMIUM, args=FLAGS)
            for _ in range(2):  # a second tab after the first one closed
                page = browser.new_page()
                page.goto(f"http://127.0.0.1:{port}/")
                page.wait_for_selector("#ise-z", timeout=60_000)
                assert _ise(page, "z") == pytest.approx(ise, rel=1e-6)
                assert "Traceback" not in page.content()
                assert page.evaluate("window.__xss") is None  # the name is text, not HTML
                page.close()
            browser.close()
        time.sleep(2.0)  # the sessions' ends reach the server
    finally:
        proc.send_signal(signal.SIGINT)
        out, _ = proc.communicate(timeout=30)
    assert proc.returncode == 0, out
    assert "Traceback" not in out and "AttributeError" not in out, out
