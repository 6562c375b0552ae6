"""Re-run the README's quoted commands and rewrite their blocks (``make docs``).

A quoted block in README.md is marked like this::

    <!-- docs:run jerkplan bound configs/planar2dof.yaml | head -3 -->
    ```text
    ...whatever the command printed...
    ```
    <!-- /docs:run -->

Each command runs from the repository root with the scripts folder of this interpreter's
environment (the venv's ``jerkplan``) first on PATH, and its stdout and stderr, together, as a
terminal would show them, become the block. An argument ``out/...`` names a file in a fresh
temporary folder, which is removed afterwards; that folder's path is printed back as ``out``,
so the block reads as the command does. After the command, ``|``-separated filters trim the
output, in order (they are this script's, not a shell's):

- ``head -N``: the first N lines; ``tail -N``: the last N lines;
- ``grep REGEX``: the lines matching REGEX (Python syntax); ``grep -v REGEX``: the others.

The block shows ``$ COMMAND`` (without the filters), then the trimmed output with trailing
spaces removed. A command that exits non-zero, or output that still holds an absolute path of
this machine, stops the script with exit 1 and a message, and nothing is written. README.md
is rewritten atomically (a temporary file, then `os.replace`) and only when a block changed.
Quote only deterministic output: no wall times (``jerkplan solve`` prints none).
"""

from __future__ import annotations

import os
import re
import shlex
import subprocess
import sys
import sysconfig
import tempfile
from collections.abc import Callable, Sequence
from dataclasses import dataclass
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent
README = ROOT / "README.md"
OUT = "out"
TIMEOUT_S = 300

OPEN = "<!-- docs:run "
BLOCK = re.compile(
    r"(?P<open><!-- docs:run (?P<spec>[^\n]*?) -->\n)"
    r"(?P<fence>```[A-Za-z]*\n)(?P<body>.*?)```\n"
    r"(?P<close><!-- /docs:run -->)",
    re.DOTALL,
)


class RenderError(Exception):
    """A marked block that cannot be rendered; the message says which and why."""


@dataclass(frozen=True)
class Spec:
    """One marker: the command to run and the filters that trim its output.

    Attributes:
        command: the command line as written (shell words, no shell features).
        filters: the ``|``-separated filters after it, each as written.
    """

    command: str
    filters: tuple[str, ...]

    @classmethod
    def parse(cls, text: str) -> Spec:
        """Split ``COMMAND | FILTER | ...`` and check every filter is one this script has."""
        command, *filters = (part.strip() for part in text.split(" | "))
        if not command:
            raise RenderError(f"docs:run {text!r}: no command")
        spec = cls(command=command, filters=tuple(filters))
        for line_filter in spec.filters:
            _filter_function(line_filter)  # raises on an unknown filter
        return spec


@dataclass(frozen=True)
class Block:
    """A marked block of the README: its marker and where its body sits in the text.

    Attributes:
        spec: the marker's command and filters.
        body: the block's current text (between the fences).
        start: offset of the body in the README text.
        end: offset just past the body.
    """

    spec: Spec
    body: str
    start: int
    end: int


def find_blocks(text: str) -> list[Block]:
    """Every marked block of ``text``, in order; a marker without its closing line is an error."""
    blocks = [
        Block(Spec.parse(match["spec"]), match["body"], match.start("body"), match.end("body"))
        for match in BLOCK.finditer(text)
    ]
    if text.count(OPEN) != len(blocks):
        raise RenderError(
            f"{text.count(OPEN)} '{OPEN}...' markers but {len(blocks)} complete blocks: each "
            "needs a fenced code block right after it and '<!-- /docs:run -->' right after that"
        )
    return blocks


def _filter_function(text: str) -> Callable[[list[str]], list[str]]:
    """The function a filter names: ``head -N``, ``tail -N``, ``grep REGEX``, ``grep -v REGEX``."""
    name, _, argument = text.partition(" ")
    if name in ("head", "tail") and re.fullmatch(r"-\d+", argument):
        count = int(argument[1:])
        if name == "head":
            return lambda lines: lines[:count]
        return lambda lines: lines[-count:] if count else []
    if name == "grep" and argument:
        invert = argument.startswith("-v ")
        pattern = re.compile(argument[3:] if invert else argument)
        return lambda lines: [line for line in lines if bool(pattern.search(line)) != invert]
    raise RenderError(
        f"unknown filter {text!r} (known: 'head -N', 'tail -N', 'grep REGEX', 'grep -v REGEX')"
    )


def _environment() -> dict[str, str]:
    """The commands' environment: the venv's scripts first, no colour, one BLAS thread."""
    env = {key: value for key, value in os.environ.items() if key not in ("COLUMNS", "LINES")}
    env.pop("JERKPLAN_DEBUG", None)
    scripts = sysconfig.get_path("scripts")
    env["PATH"] = os.pathsep.join([scripts, env.get("PATH", "")])
    env.update(
        NO_COLOR="1",
        TERM="dumb",
        PYTHONHASHSEED="0",
        OMP_NUM_THREADS="1",
        OPENBLAS_NUM_THREADS="1",
        MKL_NUM_THREADS="1",
    )
    return env


def _arguments(command: str, out_dir: Path) -> list[str]:
    """The command's words, with every ``out`` or ``out/...`` moved into ``out_dir``."""
    words = shlex.split(command)
    return [
        str(out_dir) + word[len(OUT) :] if word == OUT or word.startswith(f"{OUT}/") else word
        for word in words
    ]


def run(spec: Spec, out_dir: Path | None = None) -> str:
    """Run one marker's command and return the block's new body (``$ COMMAND``, then output).

    Args:
        spec: the command and filters.
        out_dir: the folder ``out/`` stands for; a temporary one, removed after, by default.

    Raises:
        RenderError: the command could not start, exited non-zero, took over TIMEOUT_S, or
            printed an absolute path of this machine that the filters did not remove.
    """
    if out_dir is None:
        with tempfile.TemporaryDirectory(prefix="jerkplan-docs-") as folder:
            return run(spec, Path(folder))
    arguments = _arguments(spec.command, out_dir)
    try:
        done = subprocess.run(
            arguments,
            cwd=ROOT,
            env=_environment(),
            stdout=subprocess.PIPE,
            stderr=subprocess.STDOUT,
            text=True,
            timeout=TIMEOUT_S,
            check=False,
        )
    except (OSError, subprocess.TimeoutExpired) as exc:
        raise RenderError(f"{spec.command}: could not run: {exc}") from None
    output = done.stdout
    if done.returncode != 0:
        tail = "\n".join(output.splitlines()[-10:])
        raise RenderError(f"{spec.command}: exit code {done.returncode}\n{tail}")
    for folder in {str(out_dir.resolve()), str(out_dir)}:
        output = output.replace(folder, OUT)
    lines = [line.rstrip() for line in output.splitlines()]
    for line_filter in spec.filters:
        lines = _filter_function(line_filter)(lines)
    body = "\n".join([f"$ {spec.command}", *lines]) + "\n"
    if str(ROOT) in body:
        raise RenderError(
            f"{spec.command}: the output quotes this machine's path {ROOT}; trim it with "
            "'| grep -v REGEX' or quote another command"
        )
    return body


def render(text: str, report: Callable[[str], None] = print) -> str:
    """``text`` with every marked block re-run; ``report`` is told each block that changed."""
    pieces: list[str] = []
    last = 0
    for block in find_blocks(text):
        body = run(block.spec)
        if body != block.body:
            line = text.count("\n", 0, block.start) + 1
            old, new = block.body.count("\n"), body.count("\n")
            report(f"README.md:{line}: {block.spec.command}: rewritten ({old} -> {new} lines)")
        pieces += [text[last : block.start], body]
        last = block.end
    pieces.append(text[last:])
    return "".join(pieces)


def write_atomically(path: Path, text: str) -> None:
    """Replace ``path`` by ``text`` through a temporary file in the same folder."""
    handle, temporary = tempfile.mkstemp(prefix=f".{path.name}.", dir=path.parent)
    try:
        with os.fdopen(handle, "w", encoding="utf-8", newline="") as stream:
            stream.write(text)
        os.chmod(temporary, path.stat().st_mode & 0o777)
        os.replace(temporary, path)
    except BaseException:
        Path(temporary).unlink(missing_ok=True)
        raise


def main(args: Sequence[str] | None = None) -> int:
    """Render README.md (or the file given) in place; the exit code is 0, or 1 on an error."""
    arguments = list(sys.argv[1:] if args is None else args)
    path = Path(arguments[0]) if arguments else README
    text = path.read_text(encoding="utf-8")
    try:
        rendered = render(text)
    except RenderError as exc:
        print(f"docs/render.py: {path}: {exc}", file=sys.stderr)
        print(f"docs/render.py: {path} left unchanged", file=sys.stderr)
        return 1
    if rendered == text:
        print(f"{path.name}: {len(find_blocks(text))} quoted blocks, all up to date")
        return 0
    write_atomically(path, rendered)
    print(f"{path.name}: rewritten")
    return 0


if __name__ == "__main__":
    sys.exit(main())
