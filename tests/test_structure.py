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
    assert "dobadrc.loop.rhs" in g["dobadrc.simulation.integrator"]
    assert "dobadrc.loop.rhs" in g["dobadrc.loop.stability"]  # imported inside a function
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
#: step (with the Python twin of the loop's right-hand side, which mirrors that call)
POSITIONAL_BY_CONTRACT = {
    "dobadrc.Plant.f", "dobadrc.Plant.h", "dobadrc.design.discrete.sample_bounds",
    "dobadrc.design.discrete.sample_step", "dobadrc.disturbances.disturbance_value",
    "dobadrc.loop.rhs.loop_rhs_py", "dobadrc.plants.crane.crane_accelerations",
    "dobadrc.plants.crane.motor_forces", "dobadrc.plants.crane.state_derivative",
    "dobadrc.references.reference_value",
}  # fmt: skip


#: not yet keyword-only: the public functions that took more than three positional parameters
#: when this test was written.  Converting them touches about 120 call sites (also inside
#: doctests, starred calls and code run in subprocesses by the tests), so it is done one
#: function at a time; this list may only shrink, and no new function may join it
NOT_YET_KEYWORD_ONLY = {
    "dobadrc.crane_plant",
    "dobadrc.dc_motor",
    "dobadrc.design_from_bandwidths",
    "dobadrc.design_from_paper",
    "dobadrc.DiscreteController.step",
    "dobadrc.grid_points",
    "dobadrc.monte_carlo_points",
    "dobadrc.pendulum",
    "dobadrc.simulate",
    "dobadrc.tuning_from_bandwidth",
    "dobadrc.two_mass",
    "dobadrc.analysis.FrequencyResponse.plot",
    "dobadrc.analysis.disturbance_sensitivities",
    "dobadrc.analysis.fig2",
    "dobadrc.analysis.max_stable_sample_time",
    "dobadrc.analysis.noise.noise_figure",
    "dobadrc.analysis.noise.rms_input",
    "dobadrc.analysis.sampled.sampled_e_xi",
    "dobadrc.app.server.serve",
    "dobadrc.codegen.CController.step",
    "dobadrc.codegen.c_source",
    "dobadrc.codegen.compare_pil",
    "dobadrc.codegen.export_c",
    "dobadrc.codegen.float_error_bound",
    "dobadrc.codegen.load_c_controller",
    "dobadrc.codegen.simulate_pil",
    "dobadrc.design.compose_dob_adrc",
    "dobadrc.design.direct_design",
    "dobadrc.design.discretize",
    "dobadrc.design.discretize_controller",
    "dobadrc.design.make_controller",
    "dobadrc.experiments.crane.simulate_crane",
    "dobadrc.experiments.crane.reproduce.reproduce",
    "dobadrc.experiments.crane.sampled_study.instability_onset",
    "dobadrc.experiments.crane.sampled_study.sampled_study",
    "dobadrc.loop.budget.check_run",
    "dobadrc.loop.rhs.sc_reference",
    "dobadrc.loop.stability.holding_rest",
    "dobadrc.plants.crane.rest_pose",
    "dobadrc.plants.crane.drawing.draw_crane",
    "dobadrc.plants.crane.drawing.plot_poses",
    "dobadrc.plants.lti.lti_plant",
    "dobadrc.simulation.run_batch",
    "dobadrc.simulation.reference_engine.run_reference",
    "dobadrc.store.open_store",
    "dobadrc.studies.robust.robust_set",
    "dobadrc.studies.robust.scale_interval",
    "dobadrc.studies.tune.tuned_config",
}


def test_public_functions_take_at_most_three_positional_parameters():
    positional = (inspect.Parameter.POSITIONAL_ONLY, inspect.Parameter.POSITIONAL_OR_KEYWORD)
    wrong = []
    for qual, fn in _public_functions():
        params = [p for p in inspect.signature(fn).parameters.values() if p.kind in positional]
        if params and params[0].name in ("self", "cls"):
            params = params[1:]
        if len(params) > 3 and qual not in POSITIONAL_BY_CONTRACT | NOT_YET_KEYWORD_ONLY:
            wrong.append(f"{qual}({', '.join(p.name for p in params)})")
    assert wrong == [], "\n".join(wrong)
    assert "dobadrc.run_sweep" not in NOT_YET_KEYWORD_ONLY  # the ratchet has moved once


@pytest.mark.parametrize("name", ["dobadrc.simulation", "dobadrc.loop", "dobadrc.studies"])
def test_the_split_packages_say_what_they_hold(name):
    # each of the packages the loop model, the engine and the studies live in documents itself
    doc = importlib.import_module(name).__doc__ or ""
    assert len(doc.split()) >= 15, doc
