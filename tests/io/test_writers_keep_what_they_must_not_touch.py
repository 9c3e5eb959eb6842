"""Every writer of every command, pointed at its own input, at a result store, at a
symbolic link and at a FIFO, refuses in one line and leaves the file as it was.

Independent reference: the bytes (and the kind: link, FIFO) of each target taken before the
command, compared after it."""

import os
import shutil
import stat

import pytest

from dobadrc.cli import main

from ..configs import CHAIN, PENDULUM

#: command line (DIR: its output folder, CFG: its config, STORE: a result store) and the file
#: it writes that the test replaces by a target
WRITERS = [
    (["run", "CFG", "--out", "DIR"], "DIR/summary.json"),
    (["run", "CFG", "--out", "DIR"], "DIR/signals.csv"),
    (["sweep", "--config", "CFG", "--beta-scales", "1", "--out", "DIR"], "DIR/sweep.csv"),
    (["sweep", "--config", "CFG", "--beta-scales", "1", "--out", "DIR"], "DIR/summary.json"),
    (["results", "STORE", "--csv", "DIR/runs.csv"], "DIR/runs.csv"),
    (["results", "STORE", "--parquet", "DIR/runs.parquet"], "DIR/runs.parquet"),
    (["bode", *CHAIN, "--csv", "DIR/b.csv"], "DIR/b.csv"),
    (["bode", *CHAIN, "--png", "DIR/b.png"], "DIR/b.png"),
    (["robust", *CHAIN, "--scheme", "dob_adrc", "--noise", "--png", "DIR/n.png"], "DIR/n.png"),
    (["crane", "plot", "--out", "DIR/c.png"], "DIR/c.png"),
    (["tune", "--config", "CFG", "--out", "DIR", "--samples", "8"], "DIR/tune.json"),
    (["reproduce", "--out", "DIR"], "DIR/report.md"),
    (["compare", "--out", "DIR"], "DIR/compare.csv"),
    (
        [
            "export-c",
            "--scheme",
            "dob_adrc",
            *CHAIN,
            "--beta",
            "1",
            "--sample-time",
            "0.01",
            "--name",
            "ctl",
            "--out",
            "DIR",
        ],
        "DIR/ctl.c",
    ),
]


@pytest.fixture(scope="module")
def store(tmp_path_factory):
    d = tmp_path_factory.mktemp("store")
    (d / "p.toml").write_text(PENDULUM)
    argv = ["sweep", "--config", str(d / "p.toml"), "--beta-scales", "1", "--out",
            str(d / "o"), "--store", str(d / "s.sqlite"), "--workers", "1"]  # fmt: skip
    assert main(argv) == 0
    return d / "s.sqlite"


def _state(p):
    st = os.lstat(p)
    if stat.S_ISLNK(st.st_mode):
        return ("link", os.readlink(p), open(p, "rb").read())
    if stat.S_ISFIFO(st.st_mode):
        return ("fifo",)
    return ("file", open(p, "rb").read())


@pytest.mark.parametrize("kind", ["input", "store", "symlink", "fifo"])
@pytest.mark.parametrize(("argv", "target"), WRITERS, ids=lambda a: " ".join(a)[:40])
def test_a_writer_leaves_its_input_a_store_a_link_and_a_fifo_intact(
    argv, target, kind, store, tmp_path, capsys
):
    out = tmp_path / "out"
    out.mkdir()
    cfg = tmp_path / "p.toml"
    cfg.write_text(PENDULUM)
    dst = tmp_path / target.replace("DIR/", "out/")
    if kind == "input":
        if "CFG" not in argv and "STORE" not in argv:
            pytest.skip("this command reads no file")
        src = cfg if "CFG" in argv else store
        shutil.copy(src, dst)  # the command's input lies where it writes
        if "CFG" in argv:
            cfg = dst
        else:
            store = dst
    elif kind == "store":
        shutil.copy(store, dst)
    elif kind == "symlink":
        (tmp_path / "precious.txt").write_text("years of results\n")
        dst.symlink_to(tmp_path / "precious.txt")
    else:
        os.mkfifo(dst)
    before = _state(dst)
    words = {"DIR": str(out), "CFG": str(cfg), "STORE": str(store)}
    line = [words.get(a, a.replace("DIR/", f"{out}/")) for a in argv]
    assert main(line) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and err[0].startswith("dobadrc"), err
    assert _state(dst) == before
    if kind == "symlink":
        assert (tmp_path / "precious.txt").read_text() == "years of results\n"


def test_an_output_folder_keeps_other_processes_files(tmp_path):
    # what another (live) command and the user left in the folder is not cleaned; what a
    # dobadrc process that has ended left, with dobadrc's mark, is
    out = tmp_path / "out"
    out.mkdir()
    mine = {"notes.partial": "a user's file", ".tmp-user": "a user's temporary file",
            f".dobadrc-tmp-{os.getpid()}-live": "a running command's temporary file"}  # fmt: skip
    for name, text in mine.items():
        (out / name).write_text(text)
    (out / ".partial-user").mkdir()
    dead = 2**22 + 12345  # above Linux's default pid_max (4194304): no such process
    (out / f".dobadrc-tmp-{dead}-x").write_text("left by a killed run")
    (out / f".dobadrc-partial-{dead}-y").mkdir()
    cfg = tmp_path / "p.toml"
    cfg.write_text(PENDULUM)
    assert main(["run", str(cfg), "--out", str(out)]) == 0
    for name, text in mine.items():
        assert (out / name).read_text() == text
    assert (out / ".partial-user").is_dir()
    assert not (out / f".dobadrc-tmp-{dead}-x").exists()
    assert not (out / f".dobadrc-partial-{dead}-y").exists()
    assert {"signals.csv", "summary.json", "run.png"} <= {p.name for p in out.iterdir()}
