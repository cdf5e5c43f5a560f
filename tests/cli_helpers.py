"""What the command-line tests share: running the CLI in-process and writing inputs."""

import json

from suspension_ctrl.cli import main


def run(capsys, *args):
    """``main(args)`` (each argument as text): the exit code, stdout and stderr."""
    code = main([str(a) for a in args])
    out = capsys.readouterr()
    return code, out.out, out.err


def write(tmp_path, obj, name="model.json"):
    """``obj`` (JSON-encoded unless it is text already) as the file ``tmp_path/name``."""
    path = tmp_path / name
    path.write_text(obj if isinstance(obj, str) else json.dumps(obj))
    return path
