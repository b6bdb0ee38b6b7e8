"""What the plot scripts share: one-line errors, reading JSON, and running gnuplot."""
import json
import os
import subprocess
import sys
import tempfile


def fail(program, message):
    """Exits with `PROGRAM: error: MESSAGE`, one line."""
    sys.exit(f"{program}: error: {message}")


def load_json(path, program):
    """The JSON document in `path`, or a one-line error."""
    try:
        with open(path) as f:
            return json.load(f)
    except (OSError, ValueError) as e:
        fail(program, f"{path}: {e}")


def terminal(out):
    """The gnuplot terminal for OUT.svg or OUT.png."""
    return "svg size 800,560" if out.endswith(".svg") else "pngcairo size 800,560"


def draw(script, out, program):
    """Runs `script` (its terminal writing to standard output) and writes the picture to `out`,
    through a temporary file beside it. Exits with a one-line `PROGRAM: error:` on failure."""
    try:
        picture = subprocess.run(["gnuplot"], input=script.encode(), capture_output=True, check=True).stdout
    except FileNotFoundError:
        fail(program, "gnuplot is not installed (Debian: apt-get install gnuplot-nox)")
    except subprocess.CalledProcessError as e:
        lines = e.stderr.decode(errors="replace").strip().splitlines()
        fail(program, "gnuplot failed" + (": " + lines[-1] if lines else ""))
    if not picture:
        fail(program, "gnuplot drew nothing")
    folder = os.path.dirname(os.path.abspath(out))
    try:
        with tempfile.NamedTemporaryFile(dir=folder, delete=False, suffix=".tmp") as f:
            f.write(picture)
        os.chmod(f.name, 0o644)  # a temporary file is private; the picture is not
        os.replace(f.name, out)
    except OSError as e:
        fail(program, f"{out}: {e}")
