"""Executes docs/examples/tutorial.ipynb from top to bottom with Debian's nbclient and ipykernel
and fails on any error (ctest Python.Tutorial); also fails when the committed notebook carries
outputs (it is kept stripped, so that its diff is its code).

    PYTHONPATH=build/python /usr/bin/python3 tests/python/run_notebook.py docs/examples/tutorial.ipynb
"""

import sys
from pathlib import Path

import nbformat
from nbclient import NotebookClient

path = Path(sys.argv[1])
notebook = nbformat.read(path, as_version=4)
carrying = [i for i, c in enumerate(notebook.cells) if c.cell_type == "code" and (c.outputs or c.execution_count)]
if carrying:
    sys.exit(f"{path}: cells {carrying} carry outputs; commit the notebook stripped (Jupyter: Clear All Outputs)")
NotebookClient(notebook, timeout=600, kernel_name="python3", resources={"metadata": {"path": str(path.parent)}}).execute()
print(f"{path}: {sum(c.cell_type == 'code' for c in notebook.cells)} code cells ran without an error")
