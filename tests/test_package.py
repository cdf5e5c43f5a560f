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
                "suspension_ctrl.measurements.rig", "suspension_ctrl.measurements.damper_fit",
                "suspension_ctrl.comfort.weighting", "suspension_ctrl.comfort.metrics"):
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


#: Modules that cost tens to hundreds of milliseconds to import and that the package
#: imports only where a command needs them.
HEAVY = ("xarray", "pandas", "scipy.optimize", "scipy.linalg", "scipy.integrate",
         "scipy.signal", "scipy.interpolate", "scipy.sparse", "scipy.fft", "scipy.special",
         "control", "matplotlib", "sympy", "tqdm", "dask", "distributed")


def _loaded(code):
    probe = (f"{code}; import sys; "
             f"print(' '.join(m for m in {HEAVY!r} if m in sys.modules))")
    out = subprocess.run([sys.executable, "-c", probe], capture_output=True, text=True,
                         check=True)
    return out.stdout.split()


def test_import_loads_no_heavy_module():
    assert _loaded("import suspension_ctrl") == []


def test_one_point_spectrum_loads_only_what_it_uses():
    code = ("import contextlib, io; from suspension_ctrl.cli import main; "
            "buf = io.StringIO(); ctx = contextlib.redirect_stdout(buf); ctx.__enter__(); "
            "main(['spectrum', '--ratio', '2', '--zeta', '0.3', '--format', 'json']); "
            "ctx.__exit__(None, None, None)")
    assert _loaded(code) == []
