"""How fast the tuning page answers a slider move (issue 16): measured, never asserted.

1. In process: one evaluation of the crane's configuration as the page does it after a move
   (parse, simulate with the fast engine, record the signals, Bode data), and the margins of
   a changed channel (computed after the plots, cached per channel).
2. In the browser: ``dobadrc app`` started as a user starts it, driven by headless Chromium
   (Playwright); a new y1 ``wn`` is typed into its box and the time until the page shows the
   new ISE with its plots is taken (debounce, computation, transfer and drawing included).

Run: ``python benchmarks/bench_app.py [--moves N]`` (needs the app extra, Playwright and
Debian's chromium).
"""

import argparse
import copy
import os
import signal
import socket
import statistics
import subprocess
import sys
import time


def in_process(moves):
    from dobadrc.app import AppModel
    from dobadrc.experiments.crane import crane_config

    model = AppModel(crane_config())
    model.evaluate(model.config)
    t_eval, t_plant, t_chain = [], [], []
    for k in range(moves):
        cfg = copy.deepcopy(model.config)
        cfg["channel"][0]["wn"] = 4.0 + 0.01 * (k + 1)
        t0 = time.perf_counter()
        ev = model.evaluate(cfg)
        t1 = time.perf_counter()
        model.margins(ev, "plant")  # both channels' loops on the plant (the page's default)
        t2 = time.perf_counter()
        model.margins(ev, "nominal chain")  # the moved channel's nominal chain
        t3 = time.perf_counter()
        t_eval.append(t1 - t0)
        t_plant.append(t2 - t1)
        t_chain.append(t3 - t2)

    def ms(v):
        return f"median {1e3 * statistics.median(v):.0f} ms, max {1e3 * max(v):.0f} ms"

    print(f"in process, crane, {moves} moves of y1 wn: evaluation (run + signals + Bode) "
          f"{ms(t_eval)}; margins of the plant's loops {ms(t_plant)} (their own thread on the "
          f"page); of the moved channel's nominal chain {ms(t_chain)}")  # fmt: skip


def in_browser(moves):
    from playwright.sync_api import sync_playwright

    from dobadrc.app._page import DEBOUNCE_S

    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        port = s.getsockname()[1]
    env = {**os.environ, "DOBADRC_APP_TRACE": "1"}
    proc = subprocess.Popen(
        [sys.executable, "-m", "dobadrc", "app", "--port", str(port), "--no-browser"],
        stdout=subprocess.PIPE,
        text=True,
        env=env,
    )
    while "serving" not in proc.stdout.readline():
        pass
    flags = ["--no-sandbox", "--disable-gpu", "--disable-background-networking",
             "--disable-component-update", "--disable-sync", "--no-first-run"]  # fmt: skip
    times = []
    try:
        with sync_playwright() as p:
            b = p.chromium.launch(executable_path="/usr/bin/chromium", args=flags)
            page = b.new_page(viewport={"width": 1500, "height": 1000})
            page.goto(f"http://127.0.0.1:{port}/")
            page.wait_for_selector("#ise-y1", timeout=60_000)
            box = page.locator(".y1-wn input")
            for k in range(moves):
                before = page.locator("#ise-y1").get_attribute("title")  # every digit
                box.fill(f"{4.0 + 0.05 * (k + 1):.2f}")
                t0 = time.perf_counter()
                box.press("Enter")
                while page.locator("#ise-y1").get_attribute("title") == before:
                    time.sleep(0.005)
                times.append(time.perf_counter() - t0)
                time.sleep(0.6)  # let the margins arrive before the next move
            b.close()
    finally:
        proc.send_signal(signal.SIGINT)
        out, _ = proc.communicate(timeout=30)
        print("server side (DOBADRC_APP_TRACE):", *out.splitlines()[-4:], sep="\n  ")
    print(
        f"in the browser, crane, {moves} moves: slider change -> new ISE and plots shown, "
        f"median {1e3 * statistics.median(times):.0f} ms, max {1e3 * max(times):.0f} ms "
        f"(debounce {1e3 * DEBOUNCE_S:.0f} ms included)"
    )


if __name__ == "__main__":
    ap = argparse.ArgumentParser()
    ap.add_argument("--moves", type=int, default=10)
    a = ap.parse_args()
    os.environ.setdefault("MPLBACKEND", "Agg")
    in_process(a.moves)
    in_browser(a.moves)
