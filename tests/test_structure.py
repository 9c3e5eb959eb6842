"""The package's shape, read from its source: imports flow one way, files and packages stay
small, public functions take keyword arguments beyond the first three.

The graph is built from every ``import`` statement in ``src/dobadrc`` (those inside functions
included: a lazy import is still an arrow), resolved as Python resolves relative imports.
"""

import ast
import importlib
import inspect
import pathlib

import pytest

SRC = pathlib.Path(__file__).resolve().parents[1] / "src"
PKG = SRC / "dobadrc"

#: the layers, lowest first: a module may import its own layer's modules and any below it.
#: "dobadrc" is the top-level private helpers (``_numba``, ``_roots``, ...), references and
#: disturbances.  The entry points and façades stand above every layer: the flat public API
#: (``dobadrc/__init__.py``, lazy), ``dobadrc.results`` (re-exports the store's reader) and
#: ``python -m dobadrc`` / the console script (``dobadrc.__main__``).
ABOVE_ALL = {"dobadrc", "dobadrc.__main__", "dobadrc.results"}
LAYERS = [
    ["dobadrc"],
    ["dobadrc.design"],
    ["dobadrc.plants"],
    ["dobadrc.loop"],
    ["dobadrc.simulation", "dobadrc.analysis"],
    ["dobadrc.config", "dobadrc.studies", "dobadrc.codegen", "dobadrc.store"],
    ["dobadrc.experiments"],
    ["dobadrc.app"],
    ["dobadrc.cli"],
]


def _modules():
    out = {}
    for path in sorted(PKG.rglob("*.py")):
        parts = list(path.relative_to(SRC).with_suffix("").parts)
        is_pkg = parts[-1] == "__init__"
        name = ".".join(parts[:-1] if is_pkg else parts)
        out[name] = (path, is_pkg)
    return out


MODULES = _modules()


def _imports(name):
    path, is_pkg = MODULES[name]
    here = name.split(".") if is_pkg else name.split(".")[:-1]
    for node in ast.walk(ast.parse(path.read_text())):
        if isinstance(node, ast.Import):
            for a in node.names:
                if a.name.split(".")[0] == "dobadrc":
                    yield a.name
        elif isinstance(node, ast.ImportFrom):
            if node.level:
                base = here[: len(here) - node.level + 1]
                mod = ".".join(base + ([node.module] if node.module else []))
            else:
                mod = node.module or ""
            if mod.split(".")[0] != "dobadrc":
                continue
            for a in node.names:
                sub = f"{mod}.{a.name}"
                yield sub if sub in MODULES else mod


def _graph():
    return {m: sorted({t for t in _imports(m) if t in MODULES and t != m}) for m in MODULES}


def _package(module):
    """The top-level package of a module (``dobadrc`` for the top-level modules)."""
    parts = module.split(".")
    if len(parts) == 1:
        return "dobadrc"
    top = f"dobadrc.{parts[1]}"
    return top if MODULES.get(top, (None, False))[1] else "dobadrc"


def _cycles(graph):
    """Strongly connected components with more than one module (Tarjan)."""
    index, low, stack, on, out, counter = {}, {}, [], set(), [], [0]

    def visit(v):
        index[v] = low[v] = counter[0]
        counter[0] += 1
        stack.append(v)
        on.add(v)
        for w in graph[v]:
            if w not in index:
                visit(w)
                low[v] = min(low[v], low[w])
            elif w in on:
                low[v] = min(low[v], index[w])
        if low[v] == index[v]:
            comp = []
            while True:
                w = stack.pop()
                on.discard(w)
                comp.append(w)
                if w == v:
                    break
            if len(comp) > 1:
                out.append(sorted(comp))

    for v in graph:
        if v not in index:
            visit(v)
    return out


def test_the_graph_reader_sees_a_known_arrow_and_a_lazy_one():
    # controls for the reader itself: a top-of-file relative import and one inside a function
    g = _graph()
    assert "dobadrc.loop._rhs" in g["dobadrc.simulation._integrator"]
    assert "dobadrc.loop._rhs" in g["dobadrc.loop._stability"]  # imported inside a function
    assert _cycles({"a": ["b"], "b": ["a"], "c": []}) == [["a", "b"]]


def test_no_import_circles():
    assert _cycles(_graph()) == []


def test_imports_flow_down_the_layers():
    rank = {p: i for i, layer in enumerate(LAYERS) for p in layer}
    packages = {_package(m) for m in MODULES if m not in ABOVE_ALL}
    assert packages <= set(rank), packages - set(rank)  # every package has its layer
    upward = []
    for m, targets in _graph().items():
        if m in ABOVE_ALL:
            continue
        for t in targets:
            if t in ABOVE_ALL:
                upward.append((m, t))
            elif rank[_package(t)] > rank[_package(m)]:
                upward.append((m, t))
    assert upward == []


def test_analysis_never_imports_the_engine():
    g = _graph()
    wrong = [(m, t) for m in g if m.startswith("dobadrc.analysis") for t in g[m]
             if t.startswith("dobadrc.simulation")]  # fmt: skip
    assert wrong == []


def _lines(path):
    return len(path.read_text().splitlines())


def test_no_source_file_over_400_lines():
    big = {str(p.relative_to(SRC)): _lines(p) for p, _ in MODULES.values() if _lines(p) > 400}
    assert big == {}


def test_the_largest_package_holds_under_12_percent_of_the_source():
    # a package's own files (its subpackages count as packages of their own)
    total = sum(_lines(p) for p, _ in MODULES.values())
    own = {}
    for path, _ in MODULES.values():
        folder = path.parent
        own[folder] = own.get(folder, 0) + _lines(path)
    share = {str(f.relative_to(SRC)): n / total for f, n in own.items() if f != PKG}
    assert max(share.values()) < 0.12, sorted(share.items(), key=lambda kv: -kv[1])[:3]


#: the public modules that are not packages: namespaces of the flat API (scipy keeps a few too)
PUBLIC_MODULES = {"dobadrc.disturbances", "dobadrc.noise", "dobadrc.references",
                  "dobadrc.results"}  # fmt: skip


def test_implementation_modules_are_private():
    # scipy's rule: the public API is the packages' names; the files behind them start with _
    public = {n for n, (p, _) in MODULES.items() if p.name != "__init__.py"
              and not any(part.startswith("_") for part in n.split(".")[1:])}  # fmt: skip
    assert public - {"dobadrc.__main__"} == PUBLIC_MODULES, sorted(public ^ PUBLIC_MODULES)


def _public_modules():
    for name in MODULES:
        if any(part.startswith("_") for part in name.split(".")[1:]):
            continue
        yield name


def _public_functions():
    seen = set()
    for name in _public_modules():
        mod = importlib.import_module(name)
        for attr in getattr(mod, "__all__", ()):
            obj = getattr(mod, attr)
            candidates = [(f"{name}.{attr}", obj)]
            if inspect.isclass(obj):
                candidates = [(f"{name}.{attr}.{k}", v) for k, v in vars(obj).items()
                              if not k.startswith("_") and inspect.isfunction(v)]  # fmt: skip
            for qual, fn in candidates:
                if inspect.isfunction(fn) and id(fn) not in seen:
                    seen.add(id(fn))
                    yield qual, fn


#: positional by contract: the plant protocol ``f(t, x, u, p)``, ``h(t, x, u, p)`` users write,
#: and the kernels that numba compiles and compiled code calls positionally in the loop's inner
#: step
POSITIONAL_BY_CONTRACT = {
    "dobadrc.Plant.f", "dobadrc.Plant.h", "dobadrc.design.discrete.sample_bounds",
    "dobadrc.design.discrete.sample_step", "dobadrc.disturbances.disturbance_value",
    "dobadrc.noise.measured",
    "dobadrc.plants.crane.crane_accelerations",
    "dobadrc.plants.crane.motor_forces", "dobadrc.plants.crane.state_derivative",
    "dobadrc.references.reference_value",
}  # fmt: skip


def test_public_functions_take_at_most_three_positional_parameters():
    # the walk itself is checked on a known function: simulate's tolerances are keyword-only
    from dobadrc import simulate

    assert inspect.signature(simulate).parameters["rtol"].kind is inspect.Parameter.KEYWORD_ONLY
    positional = (inspect.Parameter.POSITIONAL_ONLY, inspect.Parameter.POSITIONAL_OR_KEYWORD)
    wrong = []
    walked = set()
    for qual, fn in _public_functions():
        walked.add(qual)
        params = [p for p in inspect.signature(fn).parameters.values() if p.kind in positional]
        if params and params[0].name in ("self", "cls"):
            params = params[1:]
        if len(params) > 3 and qual not in POSITIONAL_BY_CONTRACT:
            wrong.append(f"{qual}({', '.join(p.name for p in params)})")
    assert wrong == [], "\n".join(wrong)
    assert POSITIONAL_BY_CONTRACT <= walked, POSITIONAL_BY_CONTRACT - walked  # none stale


@pytest.mark.parametrize("name", ["dobadrc.simulation", "dobadrc.loop", "dobadrc.studies"])
def test_the_split_packages_say_what_they_hold(name):
    # each of the packages the loop model, the engine and the studies live in documents itself
    doc = importlib.import_module(name).__doc__ or ""
    assert len(doc.split()) >= 15, doc


def test_scheme_and_discretisation_names_are_written_once():
    # dobadrc/_vocabulary.py spells the tuples out; the library and the CLI read them there
    for literal in ('("zoh", "tustin", "euler", "direct")',
                    '("roeso_adrc", "dob_adrc", "leso_adrc", "pid", "gpi_adrc")'):  # fmt: skip
        where = [p.name for p, _ in MODULES.values() if literal in p.read_text()]
        assert where == ["_vocabulary.py"], (literal, where)
    from dobadrc import _vocabulary
    from dobadrc.cli import build_parser
    from dobadrc.design import SCHEMES

    assert tuple(SCHEMES) == _vocabulary.SCHEMES
    robust = build_parser()._subparsers._group_actions[0].choices["robust"]
    (disc,) = [a for a in robust._actions if a.dest == "discretization"]
    assert tuple(disc.choices) == _vocabulary.DISCRETIZATIONS
