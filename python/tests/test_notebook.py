"""The example notebook runs from top to bottom (so it cannot rot)."""

import pathlib

import nbclient
import nbformat

NB = pathlib.Path(__file__).resolve().parents[2] / "examples" / "spanwind.ipynb"


def test_the_example_notebook_executes():
    nb = nbformat.read(NB, as_version=4)
    client = nbclient.NotebookClient(
        nb, timeout=600, kernel_name="python3", resources={"metadata": {"path": str(NB.parent)}}
    )
    client.execute()
    errors = [
        o for c in nb.cells if c.cell_type == "code" for o in c.get("outputs", [])
        if o.get("output_type") == "error"
    ]
    assert not errors
