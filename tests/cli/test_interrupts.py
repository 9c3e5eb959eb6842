"""Ctrl-C through the console script (dobadrc._console): status 130 and one line at any
moment, slow imports included; a second Ctrl-C ends at once; an interrupt that Python or a
library drops or turns into an error still ends the command; nothing the interrupt left half
built is finalised; importing dobadrc changes no signal handling.  Each mechanism's test runs
its child twice where it can: with the console's handler, and with Python's own as the
control that shows the failure the mechanism is there for."""

import pytest


def _sigint_default():
    import signal

    signal.signal(signal.SIGINT, signal.SIG_DFL)


def _sigint_ignored():
    import signal

    signal.signal(signal.SIGINT, signal.SIG_IGN)


def _interpreter_start_up(err: str) -> bool:
    """An interrupt inside CPython's own start-up (site, runpy, its standard streams), before
    any dobadrc code: "Could not import runpy module" or "init_import_site", a traceback
    without a frame in a dobadrc file (runpy's search for ``dobadrc.__main__`` may name the
    package's folder in a ``KeyError``), or "Fatal Python error: init_sys_streams ...
    KeyboardInterrupt" (both seen under a loaded suite).  No program can handle those
    (``python -m dobadrc`` records Ctrl-C from its first statement on)."""
    import re

    fatal = "Fatal Python error" in err and "KeyboardInterrupt" in err
    own_frame = re.search(r'File "[^"]*dobadrc[/\\][^"]*\.py"', err)
    return ("Traceback" in err or fatal) and own_frame is None


@pytest.mark.parametrize("delay", [0.025, 0.05, 0.3, 0.55, 0.8, 2.0])
def test_ctrl_c_at_any_moment_exits_130_with_one_line(tmp_path, delay):
    import signal
    import subprocess
    import sys
    import time

    out = tmp_path / "r"
    for attempt in range(6):  # a loaded machine may still be starting the interpreter
        # Ctrl-C as a terminal delivers it: the child starts with SIGINT's default action,
        # whatever this test process inherited (a background job ignores SIGINT, and so
        # would the child: dobadrc obeys an inherited "ignore", see the test below)
        p = subprocess.Popen([sys.executable, "-m", "dobadrc", "reproduce", "--out", str(out)],
                             stdout=subprocess.PIPE, stderr=subprocess.PIPE,
                             preexec_fn=_sigint_default)  # fmt: skip
        time.sleep(delay + 0.05 * attempt)  # imports, numba compilation or the runs
        p.send_signal(signal.SIGINT)
        _, err = p.communicate(timeout=120)
        err = err.decode()
        if not _interpreter_start_up(err):
            break
    else:
        pytest.fail(f"every attempt interrupted the interpreter's own start-up: {err[-500:]}")
    # 130, or killed by SIGINT itself after the message (Python re-raises it at exit when an
    # interrupt reaches a library thread): a shell reports 130 in both cases
    assert p.returncode in (130, -signal.SIGINT), err[-2000:]
    lines = err.strip().splitlines()
    # before the interpreter has installed its handler (the first ms) the kernel's default
    # action ends it silently: status 130, nothing printed
    assert lines == [] and p.returncode == -signal.SIGINT or lines[-1] == "dobadrc: interrupted"
    assert "Traceback" not in err
    # nothing half-written is left: no partial folder, no result beside it
    assert not out.exists() or not [
        q for q in out.iterdir() if q.name.startswith(".dobadrc-partial")
    ]


def test_an_inherited_ignore_of_sigint_is_obeyed():
    import signal
    import subprocess
    import sys
    import time

    # nohup-like parent: SIGINT ignored; dobadrc must not install its own handler over it
    p = subprocess.Popen([sys.executable, "-m", "dobadrc", "--version"], stdout=subprocess.PIPE,
                         stderr=subprocess.PIPE,
                         preexec_fn=_sigint_ignored)  # fmt: skip
    time.sleep(0.05)
    p.send_signal(signal.SIGINT)
    out, err = p.communicate(timeout=60)
    assert p.returncode == 0 and out.decode().startswith("dobadrc ") and err == b""


def test_interrupt_turned_into_a_library_error_is_an_interrupt(monkeypatch, capsys):
    # numba, interrupted inside a compilation, raises RuntimeError("no compiled object yet")
    # while handling the KeyboardInterrupt (seen in CI): still "interrupted", status 130
    import argparse
    import importlib

    cli_main = importlib.import_module("dobadrc.cli._main")  # the module (cli re-exports main)

    def compile_interrupted(args):
        try:
            raise KeyboardInterrupt
        except KeyboardInterrupt:
            raise RuntimeError("no compiled object yet") from None

    def fails(args):
        raise RuntimeError("a real bug")

    class Parser:
        func = None

        def parse_args(self, argv):
            return argparse.Namespace(func=self.func)

    monkeypatch.setattr(cli_main, "build_parser", Parser)
    Parser.func = staticmethod(compile_interrupted)
    assert cli_main.main([]) == 130
    assert capsys.readouterr().err.strip() == "dobadrc: interrupted"
    Parser.func = staticmethod(fails)
    with pytest.raises(RuntimeError, match="a real bug"):  # bugs are not hidden
        cli_main.main([])


def _timed(argv, signals_at, ready=False, **kw):
    """Run ``argv`` (SIGINT's default action, as a terminal gives it), send SIGINT at each of
    ``signals_at`` seconds after start (``ready``: after the child's first line on stdout, so
    that a loaded machine's slow start does not move the signal into the imports); return the
    process, its stderr and how long after the first signal it ended."""
    import signal
    import subprocess
    import time

    p = subprocess.Popen(argv, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True,
                         preexec_fn=_sigint_default, **kw)  # fmt: skip
    if ready:
        p.stdout.readline()
    t0 = time.monotonic()
    for at in signals_at:
        time.sleep(max(0.0, t0 + at - time.monotonic()))
        if p.poll() is None:
            p.send_signal(signal.SIGINT)
    _, err = p.communicate(timeout=60)
    return p, err, time.monotonic() - t0 - signals_at[0]


_SLEEPY_PLANT = """
import time
import numpy as np
time.sleep(10.0)  # ten seconds of work at import (a slow model, a large table)

def f(t, x, u, p):
    return np.array([x[1], u[0] - p[0] * x[0]])

def h(t, x, u, p):
    return np.array([x[0]])
"""


def test_ctrl_c_during_a_slow_plant_import_ends_the_command_at_once(tmp_path):
    # the case: a plant file doing 10 s of work at import held three Ctrl-C until
    # 10.9 s when Ctrl-C was kept out of imports; now the first one ends it (status 130)
    import sys

    from tests.configs import QUAD_TOML

    (tmp_path / "quad.py").write_text(_SLEEPY_PLANT)
    (tmp_path / "quad.toml").write_text(QUAD_TOML.replace("m = 1.3\ng = 9.81", "k = 1.0"))
    argv = [sys.executable, "-m", "dobadrc", "run", str(tmp_path / "quad.toml"),
            "--out", str(tmp_path / "out")]  # fmt: skip
    p, err, after = _timed(argv, [3.0])  # the interpreter, numpy and the CLI load first
    assert (p.returncode, err) == (130, "dobadrc: interrupted\n")
    assert after < 2.0, after
    assert not (tmp_path / "out").exists() or not list((tmp_path / "out").iterdir())


#: a command whose cleanup (the ``finally`` of the interrupted work) takes 5 s
_SLOW_CLEANUP = """
import argparse, importlib, sys, time
cli_main = importlib.import_module("dobadrc.cli._main")

def command(args):
    print("ready", flush=True)
    try:
        time.sleep(30)
    finally:
        time.sleep(5)  # closing a remote store, say

class Parser:
    def parse_args(self, argv):
        return argparse.Namespace(func=command)

cli_main.build_parser = Parser
from dobadrc.__main__ import console
console()
"""


@pytest.mark.parametrize("second", [True, False])
def test_second_ctrl_c_ends_at_once_and_a_slow_cleanup_is_cut_short(second):
    # a second Ctrl-C during the cleanup of the first ends the process at once; without it
    # (the control of the second handler) the watchdog ends it GRACE_S after the first
    import sys

    from dobadrc._console import GRACE_S

    p, err, after = _timed([sys.executable, "-c", _SLOW_CLEANUP], [0.5, 0.7] if second else [0.5],
                           ready=True)  # fmt: skip
    assert (p.returncode, err) == (130, "dobadrc: interrupted\n")
    if second:
        assert after < 0.2 + 0.5 * GRACE_S, after
    else:
        assert GRACE_S - 0.05 < after < GRACE_S + 1.0, after


#: the start of the child scripts below: dobadrc's handler ("console") or Python's own
_PROLOGUE = """
import argparse, ctypes, gc, importlib, os, signal, sys, time, weakref
cli_main = importlib.import_module("dobadrc.cli._main")

def dropping_callback():  # Ctrl-C lands in code whose exception Python drops
    if sys.argv[1] == "ctypes":  # a ctypes callback (numba's, llvmlite's: seen in CI)
        @ctypes.CFUNCTYPE(None)
        def cb():
            os.kill(os.getpid(), signal.SIGINT)
            time.sleep(0.05)
        cb()
    else:  # a weakref callback that the garbage collector runs (numba's type cache: seen)
        class Node:
            pass
        node = Node()
        node.cycle = node
        ref = weakref.ref(node, lambda r: (os.kill(os.getpid(), signal.SIGINT), time.sleep(0.05)))
        del node
        gc.collect()

def command(args):
    dropping_callback()
    t = time.time()
    while time.time() - t < 5.0:
        time.sleep(0.005)
    print("never interrupted")

class Parser:
    def parse_args(self, argv):
        return argparse.Namespace(func=command)

cli_main.build_parser = Parser
if sys.argv[2] == "console":
    from dobadrc.__main__ import console
    console()
signal.signal(signal.SIGINT, signal.default_int_handler)
sys.exit(cli_main.main([]))
"""


@pytest.mark.parametrize("where", ["ctypes", "weakref"])
@pytest.mark.parametrize("mode", ["console", "python"])
def test_ctrl_c_that_python_drops_still_ends_the_command(mode, where):
    # Python prints an exception raised in a ctypes or weakref callback ("Exception ignored
    # ...") and drops it: a CI run lost a Ctrl-C so and finished with status 0.  The console's
    # unraisable hook keeps the message out, its watchdog ends the command
    import subprocess
    import sys

    out = subprocess.run([sys.executable, "-c", _PROLOGUE, where, mode], capture_output=True,
                         text=True, timeout=60, preexec_fn=_sigint_default)  # fmt: skip
    if mode == "console":
        assert (out.returncode, out.stderr, out.stdout) == (130, "dobadrc: interrupted\n", "")
    else:  # the control: the interrupt is printed, dropped, and the command runs to its end
        assert "Exception ignored" in out.stderr and "KeyboardInterrupt" in out.stderr
        assert (out.returncode, out.stdout) == (0, "never interrupted\n")


def test_importing_dobadrc_changes_no_signal_handling():
    import signal
    import subprocess
    import sys

    code = ("import signal, sys; before = (signal.getsignal(signal.SIGINT), sys.unraisablehook)\n"
            "import importlib, dobadrc, dobadrc._console, dobadrc.__main__\n"
            "args = 'design --scheme roeso_adrc --order 2 --beta 1 --wn 1 --zeta 1 --eps 0.2'\n"
            "assert importlib.import_module('dobadrc.cli._main').main(args.split()) == 0\n"
            "assert (signal.getsignal(signal.SIGINT), sys.unraisablehook) == before\n"
            "print(signal.getsignal(signal.SIGINT) is signal.default_int_handler)")  # fmt: skip
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True,
                         timeout=60, preexec_fn=_sigint_default)  # fmt: skip
    assert out.returncode == 0, out.stderr
    assert out.stdout.splitlines()[-1] == "True"
    assert signal.SIGINT  # (the parent's handler is not the subject)


#: a command whose interrupt lands in Python code that C code called, which turns it into its
#: own error ("turned": matplotlib's Agg renderer said "Invalid affine transformation matrix",
#: and the command exited 2 with that error) or drops it ("dropped": the command ran to its
#: end with status 0); both seen in a stress run of reproduce with random interrupts
_TRANSFORMED = """
import argparse, importlib, os, signal, sys, time
cli_main = importlib.import_module("dobadrc.cli._main")  # the module, not the function

def command(args):
    caught = False
    try:  # as C code calling back into Python, and clearing the error it gets
        os.kill(os.getpid(), signal.SIGINT)
        time.sleep(0.5)
    except KeyboardInterrupt:
        caught = True
    if caught and sys.argv[2] == "turned":
        raise ValueError("Invalid affine transformation matrix")
    print("the command ran to its end")

class Parser:
    def parse_args(self, argv):
        return argparse.Namespace(func=command)

cli_main.build_parser = Parser
if sys.argv[1] == "console":
    from dobadrc.__main__ import console
    console()
else:  # the control: Python's own handler
    signal.signal(signal.SIGINT, signal.default_int_handler)
    sys.exit(cli_main.main([]))
"""


@pytest.mark.parametrize("how", ["turned", "dropped"])
@pytest.mark.parametrize("mode", ["console", "python"])
def test_ctrl_c_turned_into_an_error_or_dropped_by_a_library_still_counts(mode, how):
    # the console script remembers the interrupt it raised until it is reported: an error
    # after it, or the command's normal end, is reported as the interrupt
    import subprocess
    import sys

    out = subprocess.run([sys.executable, "-c", _TRANSFORMED, mode, how],
                         capture_output=True, text=True, timeout=60,
                         preexec_fn=_sigint_default)  # fmt: skip
    if mode == "console":
        assert (out.returncode, out.stderr) == (130, "dobadrc: interrupted\n")
    elif how == "turned":  # the controls: the library's error, or nothing at all
        assert out.returncode == 2
        assert out.stderr == "dobadrc: error: Invalid affine transformation matrix\n"
    else:
        assert (out.returncode, out.stderr) == (0, "")
    assert ("ran to its end" in out.stdout) == (how == "dropped")


#: the command's import is interrupted inside a C extension's import, which turns the interrupt
#: into an ImportError (seen: numpy's "PyCapsule_Import could not import module datetime",
#: 1 of 8 interrupts at 50 ms under load, ended in a traceback and status 1)
_IMPORT_TURNED = """
import importlib.abc, os, signal, sys, time

class Finder(importlib.abc.MetaPathFinder):
    def find_spec(self, name, path, target=None):
        if name != "dobadrc.cli._main":
            return None
        try:
            os.kill(os.getpid(), signal.SIGINT)
            time.sleep(0.5)
        except KeyboardInterrupt:
            raise ImportError("PyCapsule_Import could not import module datetime") from None

sys.meta_path.insert(0, Finder())
if sys.argv[1] == "console":
    from dobadrc.__main__ import console
    console()
else:  # the control: Python's own handler
    signal.signal(signal.SIGINT, signal.default_int_handler)
    importlib.import_module("dobadrc.cli._main")
"""


@pytest.mark.parametrize("mode", ["console", "python"])
def test_ctrl_c_turned_into_an_import_error_is_an_interrupt(mode):
    import subprocess
    import sys

    out = subprocess.run([sys.executable, "-c", _IMPORT_TURNED, mode], capture_output=True,
                         text=True, timeout=60, preexec_fn=_sigint_default)  # fmt: skip
    if mode == "console":
        assert (out.returncode, out.stderr) == (130, "dobadrc: interrupted\n")
    else:  # the control: a traceback ending in the ImportError, status 1
        assert out.returncode == 1 and "ImportError: PyCapsule_Import" in out.stderr


#: a command that prints, then is interrupted inside a step that leaves an object half built
#: whose finaliser aborts the interpreter (as llvmlite's did: a CI run ended with "free():
#: double free detected", status -6, after "dobadrc: interrupted"; here an interrupted
#: compilation left an llvmlite object whose finaliser failed), and one more at exit
#: ("atexit"); "raise": the interrupt reaches the console script, "main": the command line
#: reports it itself (cli.main's own handler)
_INTERRUPTED = """
import atexit, importlib, os, sys
cli_main = importlib.import_module("dobadrc.cli._main")  # the module, not the function
from dobadrc._console import report as report_interrupt  # cli.main's own handler

class HalfBuilt:
    def __del__(self):
        os.abort()

def step():
    half = HalfBuilt()  # held by the interrupt's traceback
    raise KeyboardInterrupt

def command(argv=None):
    sys.stdout.write("printed before the interrupt")
    atexit.register(os.abort)
    if sys.argv[2] == "raise":
        step()
    try:
        step()
    except KeyboardInterrupt:
        return report_interrupt()

cli_main.main = command
if sys.argv[1] == "console":
    from dobadrc.__main__ import console
    console()
else:  # the control: the handler returns, and the interpreter exits as usual
    try:
        code = command()
    except KeyboardInterrupt:
        code = report_interrupt()
    sys.exit(code)
"""


def _no_core_dump():
    import resource

    resource.setrlimit(resource.RLIMIT_CORE, (0, 0))  # the control aborts on purpose


@pytest.mark.parametrize("how", ["raise", "main"])
@pytest.mark.parametrize("mode", ["console", "python"])
def test_an_interrupted_command_ends_without_finalising_what_it_left(tmp_path, mode, how):
    # after Ctrl-C the console script ends inside the handler that reported it (os._exit):
    # nothing the interrupt left half built in numba or llvmlite is finalised, and what the
    # command printed before is still flushed
    import subprocess
    import sys

    out = subprocess.run([sys.executable, "-c", _INTERRUPTED, mode, how], cwd=tmp_path,
                         capture_output=True, text=True, timeout=60,
                         preexec_fn=_no_core_dump)  # fmt: skip
    assert out.stdout == "printed before the interrupt"
    if mode == "console":
        assert (out.returncode, out.stderr) == (130, "dobadrc: interrupted\n")
    else:  # the control: the half-built object is finalised, which aborts
        assert out.returncode == -6 and out.stderr.startswith("dobadrc: interrupted\n")
