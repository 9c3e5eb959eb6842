"""Every public name has a docstring and the docstring examples run (scipy style)."""

import doctest
import importlib
import inspect
import pkgutil

import pytest

import dobadrc

MODULES = [
    m.name
    for m in pkgutil.walk_packages(dobadrc.__path__, "dobadrc.")
    if m.name != "dobadrc.__main__"
]


@pytest.mark.parametrize("modname", MODULES)
def test_public_names_documented(modname):
    mod = importlib.import_module(modname)
    assert mod.__doc__, f"{modname} has no module docstring"
    for name in getattr(mod, "__all__", []):
        obj = getattr(mod, name)
        if inspect.isclass(obj) or inspect.isfunction(obj):
            assert inspect.getdoc(obj), f"{modname}.{name} has no docstring"
        if inspect.isclass(obj):
            for meth_name, meth in vars(obj).items():
                if not meth_name.startswith("_") and callable(meth):
                    assert inspect.getdoc(meth), f"{modname}.{name}.{meth_name} undocumented"


@pytest.mark.parametrize("modname", MODULES)
def test_doctests(modname):
    mod = importlib.import_module(modname)
    result = doctest.testmod(mod, optionflags=doctest.NORMALIZE_WHITESPACE)
    assert result.failed == 0
