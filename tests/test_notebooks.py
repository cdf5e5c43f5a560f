"""Execute every notebook in ``notebooks/``; a cell that raises fails its notebook's test.

The kernel is this interpreter (``sys.executable``), whatever kernel specs are installed
for the user or the system: the test writes a ``python3`` kernel spec launching
``sys.executable -m ipykernel_launcher`` into a temporary folder and gives the kernel
manager a spec store holding only that folder. No kernel needs to be installed, so the
test runs in a fresh ``pip install -e '.[dev]'`` virtualenv.
"""

from __future__ import annotations

import re
import sys
from pathlib import Path

import nbformat
import pytest
from ipykernel.kernelspec import write_kernel_spec
from jupyter_client.kernelspec import KernelSpecManager
from jupyter_client.manager import AsyncKernelManager
from nbclient import NotebookClient
from nbclient.exceptions import CellExecutionError

NOTEBOOK_DIR = Path(__file__).resolve().parents[1] / "notebooks"
NOTEBOOKS = sorted(NOTEBOOK_DIR.glob("*.ipynb"))
KERNEL_NAME = "python3"
CELL_TIMEOUT = 600  # seconds, per cell

# Appended to each notebook: reports which interpreter and matplotlib backend ran it.
PROBE = "import os, sys\nprint(sys.prefix)\nprint(os.environ.get('MPLBACKEND'))"
ANSI_ESCAPE = re.compile(r"\x1b\[[0-9;]*m")  # IPython colours its tracebacks


@pytest.fixture(scope="session")
def kernel_specs(tmp_path_factory: pytest.TempPathFactory) -> KernelSpecManager:
    """A kernel spec store holding only ``python3``, run by this interpreter with Agg."""
    root = tmp_path_factory.mktemp("kernels")
    write_kernel_spec(root / KERNEL_NAME, overrides={"env": {"MPLBACKEND": "Agg"}})
    specs = KernelSpecManager(kernel_dirs=[str(root)], ensure_native_kernel=False)
    spec = specs.get_kernel_spec(KERNEL_NAME)
    assert Path(spec.resource_dir) == root / KERNEL_NAME
    assert spec.argv[0] == sys.executable
    return specs


@pytest.mark.parametrize("path", NOTEBOOKS, ids=[p.name for p in NOTEBOOKS])
def test_notebook_runs(path: Path, kernel_specs: KernelSpecManager) -> None:
    nb = nbformat.read(path, as_version=4)
    kernel = nb.metadata.get("kernelspec", {}).get("name")
    assert kernel == KERNEL_NAME, f"{path.name}: kernel {kernel!r}, expected {KERNEL_NAME!r}"
    nb.cells.append(nbformat.v4.new_code_cell(PROBE))

    km = AsyncKernelManager(kernel_name=KERNEL_NAME, kernel_spec_manager=kernel_specs)
    client = NotebookClient(
        nb, km=km, timeout=CELL_TIMEOUT, resources={"metadata": {"path": str(path.parent)}}
    )
    error = None
    try:
        # cleanup_kc: shut the kernel down afterwards although the client does not own `km`
        client.execute(cleanup_kc=True)
    except CellExecutionError as err:
        error = ANSI_ESCAPE.sub("", str(err))
    if error is not None:
        pytest.fail(f"{path.name}: a cell raised an exception\n{error}", pytrace=False)

    probe = "".join(
        out.get("text", "") for out in nb.cells[-1].outputs if out.get("name") == "stdout"
    )
    assert probe.splitlines() == [sys.prefix, "Agg"], f"kernel ran elsewhere: {probe!r}"


@pytest.mark.parametrize("path", NOTEBOOKS, ids=[p.name for p in NOTEBOOKS])
def test_notebook_saved_without_outputs(path: Path) -> None:
    nb = nbformat.read(path, as_version=4)
    with_outputs = [
        i
        for i, cell in enumerate(nb.cells)
        if cell.cell_type == "code" and (cell.outputs or cell.execution_count is not None)
    ]
    assert not with_outputs, f"{path.name}: clear the outputs of cells {with_outputs}"
