"""Ctrl-C through the console script (issue 10's hardening, and what CI and stress runs of
``reproduce`` and ``sweep`` with random interrupts found since): exit status 130 and one line
at any moment, an interrupt neither raised inside an import nor lost where the interpreter or a
library drops it, and no finaliser run over what it left half built.  Each mechanism's test
runs a child script twice: with the command line's handlers, and with Python's own as the
control that shows the failure."""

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
    (dobadrc._entry holds Ctrl-C back from its first statement on)."""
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

    cli_main = importlib.import_module("dobadrc.cli.main")  # the module (cli re-exports main)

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


_SLOW_IMPORT = """
import os, signal, time
os.kill(os.getpid(), signal.SIGINT)  # Ctrl-C lands inside this module's initialisation
time.sleep(0.2)
DONE = True
"""

#: the child scripts' start: the command line's handler ("shield") or Python's own
_PROLOGUE = """
import ctypes, signal, sys, time
sys.path.insert(0, sys.argv[1])
if sys.argv[2] == "shield":
    from dobadrc._entry import shield_imports
    shield_imports()
else:
    signal.signal(signal.SIGINT, signal.default_int_handler)
"""
#: ... and their end: two seconds in which a pending interrupt must arrive
_AWAIT = """
    t = time.time()
    while time.time() - t < 2.0:
        time.sleep(0.005)
    state += ", never interrupted"
except KeyboardInterrupt:
    state += ", interrupted"
"""

_IMPORTER = (
    _PROLOGUE
    + """
state = "importing"
try:
    import slow_module
    state = "imported"
"""
    + _AWAIT
    + """print(state, getattr(sys.modules.get("slow_module"), "DONE", False))
"""
)


@pytest.mark.parametrize("mode", ["shield", "python"])
def test_ctrl_c_inside_an_import_is_raised_after_it(tmp_path, mode):
    # the command line's handler (dobadrc._entry.shield_imports) lets an import that Ctrl-C
    # interrupts finish, then raises the interrupt; Python's own raises it inside the module
    # (a C extension interrupted so is left half built and aborts the interpreter at exit)
    import subprocess
    import sys

    (tmp_path / "slow_module.py").write_text(_SLOW_IMPORT)
    out = subprocess.run([sys.executable, "-c", _IMPORTER, str(tmp_path), mode],
                         capture_output=True, text=True, timeout=60,
                         preexec_fn=_sigint_default)  # fmt: skip
    if mode == "shield":
        assert out.stdout.strip() == "imported, interrupted True"
    else:  # the control: without the shield the interrupt lands in the module
        assert out.stdout.strip() == "importing, interrupted False"


_CALLBACK = """
import ctypes, os, signal, time

@ctypes.CFUNCTYPE(None)
def notify():  # as llvmlite's object-cache callback, called from C while numba loads code
    os.kill(os.getpid(), signal.SIGINT)
    time.sleep(0.05)

def call(hook):  # as an llvmlite binding calling C, which calls back numba's buffer hook
    ctypes.CFUNCTYPE(None)(ctypes.cast(hook, ctypes.c_void_p).value)()
"""

_CALLER = (
    _PROLOGUE
    + """
from llvmlite_like.llvmlite import cb

@ctypes.CFUNCTYPE(None)
def hook():  # a callback outside llvmlite, called from C by llvmlite
    import os
    os.kill(os.getpid(), signal.SIGINT)
    time.sleep(0.05)

state = "calling"
try:
    if sys.argv[3] == "own":
        ctypes.CFUNCTYPE(None)(ctypes.cast(cb.notify, ctypes.c_void_p).value)()
    else:
        cb.call(hook)
    state = "returned"
"""
    + _AWAIT
    + """print(state)
"""
)


@pytest.mark.parametrize("where", ["own", "hook"])
@pytest.mark.parametrize("mode", ["shield", "python"])
def test_ctrl_c_inside_a_ctypes_callback_of_llvmlite_is_not_lost(tmp_path, mode, where):
    # a KeyboardInterrupt raised inside a ctypes callback is printed and dropped by ctypes;
    # the command line's handler waits until the callback has returned (a CI run lost a
    # Ctrl-C so and finished with status 0). "own": llvmlite's own callback (its object
    # cache); "hook": a callback elsewhere that an llvmlite call runs from C (numba's buffer
    # hook, also seen); the folder named llvmlite stands in for llvmlite
    import subprocess
    import sys

    pkg = tmp_path / "llvmlite_like" / "llvmlite"
    pkg.mkdir(parents=True)
    (tmp_path / "llvmlite_like" / "__init__.py").write_text("")
    (pkg / "__init__.py").write_text("")
    (pkg / "cb.py").write_text(_CALLBACK)
    out = subprocess.run([sys.executable, "-c", _CALLER, str(tmp_path), mode, where],
                         capture_output=True, text=True, timeout=60,
                         preexec_fn=_sigint_default)  # fmt: skip
    if mode == "shield":
        assert out.stdout.strip() == "returned, interrupted"
    else:  # the control: Python's handler raises inside the callback, and ctypes drops it
        assert out.stdout.strip() == "returned, never interrupted"
        assert "Exception ignored on calling ctypes callback" in out.stderr


_SWALLOWED = (
    _PROLOGUE
    + """
import gc, os, weakref

class Node:
    pass

def on_collect(ref):  # as numba's type-cache callback, run by the garbage collector
    os.kill(os.getpid(), signal.SIGINT)
    time.sleep(0.05)

state = "collecting"
try:
    node = Node()
    node.cycle = node
    ref = weakref.ref(node, on_collect)
    del node
    gc.collect()  # the callback runs here, and an exception raised in it is dropped
    state = "collected"
"""
    + _AWAIT
    + """print(state)
"""
)


@pytest.mark.parametrize("mode", ["shield", "python"])
def test_ctrl_c_inside_a_weakref_callback_is_not_lost(tmp_path, mode):
    # the interpreter prints an exception raised in a weakref callback or a finaliser
    # ("Exception ignored in ...") and drops it: a deferred Ctrl-C raised by the timer inside
    # numba's type-cache callback was lost so, and reproduce ran to the end with status 0;
    # the command line's unraisable hook holds it back again for the timer to raise
    import subprocess
    import sys

    out = subprocess.run([sys.executable, "-c", _SWALLOWED, str(tmp_path), mode],
                         capture_output=True, text=True, timeout=60,
                         preexec_fn=_sigint_default)  # fmt: skip
    if mode == "shield":
        assert out.stdout.strip() == "collected, interrupted"
        assert "Exception ignored" not in out.stderr
    else:  # the control: Python's handler raises inside the callback, and it is dropped
        assert out.stdout.strip() == "collected, never interrupted"
        assert "Exception ignored in" in out.stderr and "KeyboardInterrupt" in out.stderr


#: a command whose interrupt lands in Python code that C code called, which turns it into its
#: own error ("turned": matplotlib's Agg renderer said "Invalid affine transformation matrix",
#: and the command exited 2 with that error) or drops it ("dropped": the command ran to its
#: end with status 0); both seen in a stress run of reproduce with random interrupts
_TRANSFORMED = """
import argparse, importlib, os, signal, sys, time
cli_main = importlib.import_module("dobadrc.cli.main")  # the module (dobadrc.cli.main is main)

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
if sys.argv[1] == "entry":
    from dobadrc._entry import run
    run()
else:  # the control: Python's own handler
    signal.signal(signal.SIGINT, signal.default_int_handler)
    sys.exit(cli_main.main([]))
"""


@pytest.mark.parametrize("how", ["turned", "dropped"])
@pytest.mark.parametrize("mode", ["entry", "python"])
def test_ctrl_c_turned_into_an_error_or_dropped_by_a_library_still_counts(mode, how):
    # the console script remembers the interrupt it raised until it is reported: an error
    # after it, or the command's normal end, is reported as the interrupt
    import subprocess
    import sys

    out = subprocess.run([sys.executable, "-c", _TRANSFORMED, mode, how],
                         capture_output=True, text=True, timeout=60,
                         preexec_fn=_sigint_default)  # fmt: skip
    if mode == "entry":
        assert (out.returncode, out.stderr) == (130, "dobadrc: interrupted\n")
    elif how == "turned":  # the controls: the library's error, or nothing at all
        assert out.returncode == 2
        assert out.stderr == "dobadrc: error: Invalid affine transformation matrix\n"
    else:
        assert (out.returncode, out.stderr) == (0, "")
    assert ("ran to its end" in out.stdout) == (how == "dropped")


#: a command that prints, then is interrupted inside a step that leaves an object half built
#: whose finaliser aborts the interpreter (as llvmlite's did: a CI run ended with "free():
#: double free detected", status -6, after "dobadrc: interrupted"; here an interrupted
#: compilation left an llvmlite object whose finaliser failed), and one more at exit
#: ("atexit"); "raise": the interrupt reaches the console script, "main": the command line
#: reports it itself (cli.main's own handler)
_INTERRUPTED = """
import atexit, importlib, os, sys
cli_main = importlib.import_module("dobadrc.cli.main")  # the module (dobadrc.cli.main is main)
from dobadrc._interrupt import report_interrupt  # what cli.main's own handler calls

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
if sys.argv[1] == "entry":
    from dobadrc._entry import run
    run()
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
@pytest.mark.parametrize("mode", ["entry", "python"])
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
    if mode == "entry":
        assert (out.returncode, out.stderr) == (130, "dobadrc: interrupted\n")
    else:  # the control: the half-built object is finalised, which aborts
        assert out.returncode == -6 and out.stderr.startswith("dobadrc: interrupted\n")
