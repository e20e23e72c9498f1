"""The comparison notebooks (``notebooks/``) run end to end with small settings, and are stored
without outputs.

Each notebook runs in a fresh python3 kernel with the working directory ``notebooks/``,
``TEASTAR_NOTEBOOK_SMALL=1`` (few runs, few scenarios, short time limits) and
``TEASTAR_NOTEBOOK_OUT`` set to a temporary folder for the files it writes.
"""

from __future__ import annotations

import os
import time
from pathlib import Path

import nbformat
import pytest
from conftest import ROOT
from nbclient import NotebookClient

import teastar_ompl

NOTEBOOKS = ROOT / "notebooks"
# The kernel imports the same teastar_ompl as the tests (a checkout or an installed package).
PACKAGE_PARENT = Path(teastar_ompl.__file__).resolve().parents[1]

#: notebook -> (files it must write to TEASTAR_NOTEBOOK_OUT, text its outputs must contain)
EXPECTED: dict[str, tuple[list[str], list[str]]] = {
    "01-paper-reproduction.ipynb": (
        [
            "figures/figure2-astar.png",
            "figures/figure3-teastar.png",
            "01-time-length.png",
            "table2.md",
        ],
        [
            "Table 2 re-measured",
            "The paper's Table 2",
            "Against the paper's conventional A*",
            "holds",
        ],
    ),
    "02-ompl-benchmark.ipynb": (
        ["benchmark.db", "02-time.png", "02-length.png", "02-success.png"],
        ["geometric_TEAstar", "RRTConnect", "BITstar", "success"],
    ),
    "03-movingai.ipynb": (
        ["03-time-ratio.png", "03-length-ratio.png"],
        ["arena2", "random512-10-0", "of A*'s total time"],
    ),
}


def output_text(nb: nbformat.NotebookNode) -> str:
    """Everything the notebook's cells printed or displayed as text."""
    parts = []
    for cell in nb.cells:
        for out in cell.get("outputs", []):
            parts.append(out.get("text", ""))
            data = out.get("data", {})
            parts += [data.get("text/plain", ""), data.get("text/markdown", "")]
    return "\n".join(parts)


def test_every_notebook_is_tested() -> None:
    assert sorted(p.name for p in NOTEBOOKS.glob("*.ipynb")) == sorted(EXPECTED)


@pytest.mark.parametrize("name", sorted(EXPECTED))
def test_notebook_is_stored_without_outputs(name: str) -> None:
    nb = nbformat.read(NOTEBOOKS / name, as_version=4)
    nbformat.validate(nb)
    code = [cell for cell in nb.cells if cell.cell_type == "code"]
    assert code, f"{name} has no code cells"
    for i, cell in enumerate(code):
        assert cell.outputs == [], f"{name}: code cell {i} has stored outputs"
        assert cell.execution_count is None, f"{name}: code cell {i} has an execution count"
    assert nb.metadata.get("kernelspec", {}).get("name") == "python3"


@pytest.mark.slow
@pytest.mark.parametrize("name", sorted(EXPECTED))
def test_notebook_runs(name: str, tmp_path: Path, monkeypatch: pytest.MonkeyPatch) -> None:
    files, texts = EXPECTED[name]
    out = tmp_path / "out"
    monkeypatch.setenv("TEASTAR_NOTEBOOK_SMALL", "1")
    monkeypatch.setenv("TEASTAR_NOTEBOOK_OUT", str(out))
    path = [str(PACKAGE_PARENT), *filter(None, [os.environ.get("PYTHONPATH")])]
    monkeypatch.setenv("PYTHONPATH", os.pathsep.join(path))
    nb = nbformat.read(NOTEBOOKS / name, as_version=4)
    client = NotebookClient(
        nb,
        kernel_name="python3",
        timeout=600,
        resources={"metadata": {"path": str(NOTEBOOKS)}},
    )
    t0 = time.perf_counter()
    client.execute()  # raises CellExecutionError naming the cell if any cell fails
    elapsed = time.perf_counter() - t0
    errors = [o for c in nb.cells for o in c.get("outputs", []) if o.output_type == "error"]
    assert not errors
    for file in files:
        assert (out / file).is_file() and (out / file).stat().st_size > 0, f"{name}: no {file}"
    text = output_text(nb)
    for expected in texts:
        assert expected in text, f"{name}: {expected!r} not in its outputs"
    images = [o for c in nb.cells for o in c.get("outputs", []) if "image/png" in o.get("data", {})]
    assert images, f"{name} showed no figure"
    print(f"{name}: {elapsed:.1f} s")
