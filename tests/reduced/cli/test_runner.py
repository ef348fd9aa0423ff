"""The command-line runner's process: it ends without the interpreter's last collections."""

from __future__ import annotations

import subprocess
import sys

import pytest

CYCLE = """
import sys
if sys.argv[1] == "runner":
    import reduced.cli.runner
class Node:
    def __del__(self):
        print("finalized", flush=True)
node = Node()
node.me = node
del node
print("done", flush=True)
"""


@pytest.mark.parametrize(
    ("imports", "lines"), [("plain", ["done", "finalized"]), ("runner", ["done"])]
)
def test_a_command_process_leaves_its_cycles_to_the_system(imports: str, lines: list[str]) -> None:
    """A plain interpreter collects a garbage cycle as it exits (its finaliser runs); a process
    that loaded the runner exits without that collection, its other output intact."""
    run = subprocess.run(
        [sys.executable, "-c", CYCLE, imports], capture_output=True, text=True, check=True
    )
    assert run.stdout.splitlines() == lines
