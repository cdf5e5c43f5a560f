"""Package-level properties: import cost, public API documentation."""

import inspect
import subprocess
import sys

import suspension_ctrl


def test_import_does_not_load_sympy_or_matplotlib():
    code = (
        "import sys, suspension_ctrl; "
        "print(','.join(m for m in ('sympy', 'matplotlib', 'control') if m in sys.modules))"
    )
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True)
    assert out.stdout.strip() == ""


def test_public_functions_document_their_parameters():
    missing = []
    for name in suspension_ctrl.__all__:
        obj = getattr(suspension_ctrl, name)
        if not callable(obj) or inspect.isclass(obj) and issubclass(obj, Exception):
            continue
        doc = inspect.getdoc(obj) or ""
        if not doc:
            missing.append(f"{name}: no docstring")
            continue
        if inspect.isfunction(obj):
            for p in inspect.signature(obj).parameters:
                if p not in doc:
                    missing.append(f"{name}: parameter {p!r} not documented")
    assert not missing, missing


def _public(module):
    names = getattr(module, "__all__", None) or [
        n for n, o in vars(module).items()
        if not n.startswith("_") and getattr(o, "__module__", None) == module.__name__]
    return [(n, getattr(module, n)) for n in names]


def test_public_functions_of_the_submodules_document_their_parameters():
    import importlib

    missing = []
    for mod in ("suspension_ctrl.hybrid", "suspension_ctrl.analysis.limit",
                "suspension_ctrl.measurements.rig", "suspension_ctrl.measurements.damper_fit"):
        module = importlib.import_module(mod)
        for name, obj in _public(module):
            if not inspect.isfunction(obj):
                continue
            doc = inspect.getdoc(obj) or ""
            if not doc:
                missing.append(f"{mod}.{name}: no docstring")
                continue
            for p in inspect.signature(obj).parameters:
                if p not in doc:
                    missing.append(f"{mod}.{name}: parameter {p!r} not documented")
    assert not missing, missing
