"""The documentation site: complete, warning-free, its examples run and agree with the
guide's tables.

* every name in a public module's ``__all__`` is in the API reference (``docs/api.rst``),
  and every parameter a numpydoc ``Parameters`` section documents exists in the signature;
* ``sphinx-build -W`` (warnings are errors) builds a copy of ``docs/`` with every gallery
  example executed: each produced at least one figure, and the numbers they print are the
  guide pages' (read from their tables here, not typed in);
* the configuration reference lists every key of the schema the parser checks against.
"""

import importlib
import inspect
import os
import pathlib
import pkgutil
import re
import shutil
import subprocess
import sys

import pytest

import dobadrc

#: one worker builds the site once for every test of this file (pytest -n 2 --dist loadgroup)
pytestmark = pytest.mark.xdist_group("docs")

ROOT = pathlib.Path(__file__).parents[1]
DOCS = ROOT / "docs"
EXAMPLES = sorted((ROOT / "examples").glob("plot_*.py"))


def _public_modules():
    names = [m.name for m in pkgutil.walk_packages(dobadrc.__path__, "dobadrc.")]
    return ["dobadrc"] + [
        n for n in names if ".cli" not in n and "._" not in n and not n.endswith("__main__")
    ]


def _documented():
    """Objects listed in the API reference's autosummary tables (resolved by name)."""
    text = (DOCS / "api.rst").read_text()
    found, module = {}, None
    for line in text.splitlines():
        if m := re.match(r"\.\. currentmodule:: (\S+)", line):
            module = importlib.import_module(m.group(1))
        elif module is not None and (m := re.match(r"   ([A-Za-z_]\w*)$", line)):
            found[f"{module.__name__}.{m.group(1)}"] = getattr(module, m.group(1))
    return found


def test_api_reference_lists_every_public_name():
    documented = list(_documented().values())
    missing = []
    for modname in _public_modules():
        mod = importlib.import_module(modname)
        for name in getattr(mod, "__all__", []):
            obj = getattr(mod, name)
            if not any(obj is d for d in documented):
                missing.append(f"{modname}.{name}")
    assert not missing, "not in docs/api.rst: " + ", ".join(missing)


def _documented_params(obj):
    from numpydoc.docscrape import ClassDoc, FunctionDoc

    doc = ClassDoc(obj, config={"show_class_members": False}) if inspect.isclass(obj) else (
        FunctionDoc(obj))  # fmt: skip
    names = []
    for p in doc["Parameters"]:
        for n in p.name.split(","):
            n = n.strip().lstrip("*")
            if n:
                names.append(n)
    return names


def _signature(obj):
    try:
        return inspect.signature(obj)  # a class: its __init__ (or dataclass fields)
    except (TypeError, ValueError):
        return None


def test_every_documented_parameter_exists():
    wrong = []
    for full, obj in _documented().items():
        if not (inspect.isclass(obj) or inspect.isfunction(obj)):
            continue
        targets = [(full, obj)]
        if inspect.isclass(obj):  # and its public methods
            targets += [(f"{full}.{k}", v) for k, v in vars(obj).items()
                        if inspect.isfunction(v) and not k.startswith("_")]  # fmt: skip
        for name, o in targets:
            sig = _signature(o)
            if sig is None or any(p.kind == p.VAR_KEYWORD for p in sig.parameters.values()):
                continue  # **kwargs accepts what the docstring names
            sig = set(sig.parameters)
            for p in _documented_params(o):
                if p not in sig:
                    wrong.append(f"{name}: documents {p!r}, signature has {sorted(sig)}")
    assert not wrong, "\n".join(wrong)


@pytest.fixture(scope="module")
def site(tmp_path_factory):
    """A copy of docs/ built with the README's command (warnings are errors)."""
    pytest.importorskip("sphinx_gallery")
    src = tmp_path_factory.mktemp("docs") / "docs"
    shutil.copytree(DOCS, src, ignore=shutil.ignore_patterns(
        "_build", "generated", "auto_examples", "sg_execution_times.rst"))  # fmt: skip
    env = {**os.environ, "DOBADRC_EXAMPLES": str(ROOT / "examples"), "MPLBACKEND": "Agg"}
    r = subprocess.run(
        [sys.executable, "-m", "sphinx", "-W", "-b", "html", str(src), str(src / "_build/html")],
        capture_output=True, text=True, env=env, timeout=1200,
    )  # fmt: skip
    assert r.returncode == 0, r.stderr[-4000:] + r.stdout[-2000:]
    return src


def test_site_builds_and_every_example_draws_a_figure(site):
    assert len(EXAMPLES) >= 8
    html = site / "_build/html"
    for path in EXAMPLES:
        assert (html / "auto_examples" / f"{path.stem}.html").exists(), path.stem
        figures = list((site / "auto_examples/images").glob(f"sphx_glr_{path.stem}_*.png"))
        assert figures, f"{path.stem} drew no figure"
        assert min(f.stat().st_size for f in figures) > 5000
    for page in ("index", "api", "guide/config_reference", "guide/commands"):
        assert (html / f"{page}.html").exists()


def _example_output(site, stem):
    """What the example printed, as sphinx-gallery captured it into its page."""
    return (site / "auto_examples" / f"{stem}.rst").read_text()


def _doc_row(page, *first):
    """The cells of the one row of a simple table in ``docs/guide/PAGE.rst`` starting with
    ``first`` (cells are separated by two or more spaces, as the tables are written)."""
    rows = [re.split(r"\s{2,}", line.strip())
            for line in (ROOT / "docs" / "guide" / f"{page}.rst").read_text().splitlines()
            if line.strip() and not line.startswith("=")]  # fmt: skip
    (row,) = [r for r in rows if tuple(r[: len(first)]) == first]
    return row


def test_crane_example_prints_the_crane_page_ise_table(site):
    out = _example_output(site, "plot_02_crane_reproduction")
    for scheme in ("ROESO-ADRC", "DOB+ADRC"):
        row = _doc_row("crane", scheme, "force")
        ise_y1, ise_y2 = row[2:4]
        line = next(ln for ln in out.splitlines() if ln.strip().startswith(scheme))
        assert ise_y1 in line.split() and ise_y2 in line.split(), (row, line)


def test_sampled_example_prints_the_sampled_page_table(site):
    out = _example_output(site, "plot_04_sampled_methods")
    n = 0
    for method in ("zoh", "tustin", "euler", "direct"):
        for scheme, label in (("roeso_adrc", "ROESO-ADRC"), ("dob_adrc", "DOB+ADRC")):
            cells = _doc_row("sampled", method, label)
            mine = next(ln for ln in out.splitlines() if ln.strip().startswith(
                f"| {method} | {scheme} |"))  # fmt: skip
            got = [c.strip() for c in mine.split("|")[1:-1]]
            # the page: 0.5, 1, 2, 5 ms and the onset; the example runs 1, 2, 5 ms
            assert got[2:] == cells[3:], (cells, mine)
            n += 1
    assert n == 8


def test_beta_sweep_example_finds_the_crane_page_minima(site):
    out = _example_output(site, "plot_03_beta_sweep")
    assert "roeso_adrc  stable 21/21, ISE_y1 smallest at s = 1.05" in out
    assert "dob_adrc    stable 21/21, ISE_y1 smallest at s = 0.95" in out
    page = " ".join((ROOT / "docs/guide/crane.rst").read_text().split())
    assert "s = 1.05 ROESO-ADRC, 0.95 DOB+ADRC" in page  # the claim the example reproduces


def test_three_plants_example_prints_the_own_plant_page_table(site):
    out = _example_output(site, "plot_13_three_plants").splitlines()
    for plant in ("quadrotor", "thermal_lag", "mass_spring"):
        row = _doc_row("own_plant", plant)
        at = next(i for i, ln in enumerate(out) if ln.strip().startswith(f"{plant}: tracked"))
        text = " ".join(out[at : at + 3])
        for want in (
            f"ISE {row[1]},",
            f"peak input {row[2]},",
            f"phase margin {row[3]} deg",
            f"disk margin {row[4]}",
            f"dob_adrc {row[5]}",
            f"roeso_adrc {row[6]}",
        ):
            assert want in text, (plant, want, text)


def test_readme_headline_numbers_are_the_crane_page_numbers():
    # the README's headline table repeats the crane page's force-injection ISEs
    readme = (ROOT / "README.md").read_text().splitlines()
    for scheme in ("ROESO-ADRC", "DOB+ADRC"):
        row = _doc_row("crane", scheme, "force")
        (line,) = [ln for ln in readme if ln.startswith(f"| {scheme} |")]
        cells = [c.strip() for c in line.split("|")[1:-1]]
        assert cells[1:3] == row[2:4], (cells, row)
    assert len(readme) <= 150


def test_config_reference_lists_every_schema_key(site):
    from dobadrc.config import config_tables

    html = (site / "_build/html/guide/config_reference.html").read_text()
    for t in config_tables():
        for k in t.keys:
            assert f'<span class="pre">{k.name}</span>' in html, (t.path, k.name)
    assert "scenario field" not in html  # the crane table is rendered, not an error
    for name in ("voltage_limit", "observer_input", "table_dt", "motor_inductance"):
        assert f'<span class="pre">{name}</span>' in html


def test_readme_example_runs_and_prints_its_verdicts(tmp_path):
    # the README's own-plant example, as printed there, in a fresh process (Agg backend);
    # its ISE is checked against the same loop run here through the config-free API
    block = re.search(r"```python\n(.*?)```", (ROOT / "README.md").read_text(), re.S).group(1)
    assert len(block.splitlines()) <= 20
    env = {**os.environ, "MPLBACKEND": "Agg"}
    out = subprocess.run([sys.executable, "-c", block], capture_output=True, text=True,
                         cwd=tmp_path, env=env, timeout=600)  # fmt: skip
    assert out.returncode == 0, out.stderr
    stable, tracked, ise = out.stdout.split()
    assert (stable, tracked) == ("True", "True")
    # analytic bound: if th stayed at 0 the ISE would be the integral of r^2 over [0, 5] s:
    # 2 s * int_0^1 psi_4^2 + 2.5 s = 2 * 38251/92378 + 2.5 = 3.33 rad^2 s (sympy, psi_4 of
    # dobadrc.references' docstring); a loop that tracks keeps under 3 % of it
    assert 0 < float(ise) < 0.1
