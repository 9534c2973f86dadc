"""Every public function and class of the toolkit documents every parameter (numpydoc)."""

import importlib
import inspect

import pytest

numpydoc = pytest.importorskip("numpydoc.docscrape")

PACKAGES = ("packings", "transfer", "theory", "transmissibility.study", "transmissibility.runs")


def _public(pkg):
    mod = importlib.import_module(pkg)
    for name in mod.__all__:
        obj = getattr(mod, name)
        if inspect.isfunction(obj):
            yield f"{pkg}.{name}", obj, numpydoc.FunctionDoc(obj)
        elif (
            inspect.isclass(obj)
            and not hasattr(obj, "__dataclass_fields__")
            and "__init__" in obj.__dict__
        ):
            yield f"{pkg}.{name}", obj.__init__, numpydoc.ClassDoc(obj)


CASES = [case for pkg in PACKAGES for case in _public(pkg)]


@pytest.mark.parametrize(("name", "func", "doc"), CASES, ids=[c[0] for c in CASES])
def test_every_parameter_is_documented(name, func, doc):
    params = [
        p
        for p, v in inspect.signature(func).parameters.items()
        if p not in ("self", "cls") and v.kind not in (v.VAR_POSITIONAL, v.VAR_KEYWORD)
    ]
    documented = {
        n.strip().lstrip("*") for item in doc["Parameters"] for n in item.name.split(",")
    }
    assert not [p for p in params if p not in documented], f"{name}: undocumented parameters"
    assert doc["Summary"], f"{name}: no summary line"
