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
