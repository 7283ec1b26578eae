"""``ebn dot NET``: the network as a Graphviz graph (and SVG or PNG when Graphviz is installed).

Goals are ellipses, competence modules boxes. An edge runs the way activation flows, from the
goal or module that gives it to the module that receives it: goal and successor links are solid
green (activating), protected-goal and conflictor links dashed red (inhibiting); each is labelled
with its weight (gamma ex or -delta ex).
"""

from __future__ import annotations

import argparse
import shutil
import subprocess
import sys
from pathlib import Path

from ebn_core.ebn.links import LINK_KINDS, build_links
from ebn_core.ebn.network import Network
from ebn_core.ebn.network_file import NetworkFileError, load_network

FORMATS = ("svg", "png")


def add_arguments(parser: argparse.ArgumentParser) -> None:
    """The options of ``ebn dot``."""
    parser.add_argument("network", metavar="NET", help="network file (YAML)")
    parser.add_argument(
        "-o", "--output", metavar="FILE.dot", help="where to write the DOT text (default: standard output)"
    )
    parser.add_argument(
        "--format",
        choices=FORMATS,
        help="also render FILE.svg / FILE.png with Graphviz's dot (next to FILE.dot, or NET's name)",
    )
    parser.add_argument(
        "--kinds",
        default=",".join(LINK_KINDS),
        help=f"comma-separated link kinds to draw (default: all of {','.join(LINK_KINDS)})",
    )


def _quote(text: str) -> str:
    return '"' + text.replace("\\", "\\\\").replace('"', '\\"').replace("\n", "\\n") + '"'


def to_dot(network: Network, kinds: tuple[str, ...] = LINK_KINDS, name: str = "ebn") -> str:
    """Graphviz DOT text of the goals, modules and links of ``network`` (only the given kinds)."""
    parameters = network.parameters
    lines = [
        f"digraph {_quote(name)} {{",
        "  rankdir=LR;",
        '  node [fontname="Helvetica", fontsize=10];',
        '  edge [fontname="Helvetica", fontsize=8];',
    ]
    for goal in network.goals:
        condition = " and ".join(str(literal) for literal in goal.condition)
        label = f"{goal.name}\n{condition}\ni = {goal.importance:g}"
        lines.append(
            f'  {_quote("goal:" + goal.name)} [shape=ellipse, style=filled, fillcolor="#ffe9a8", '
            f"label={_quote(label)}];"
        )
    for module in network.modules:
        precondition = " and ".join(str(literal) for literal in module.precondition) or "always"
        label = f"{module.name}\n{precondition}\n-> {module.action}"
        lines.append(f"  {_quote('module:' + module.name)} [shape=box, label={_quote(label)}];")
    for view in build_links(network).views(network):
        if view.kind not in kinds:
            continue
        start = ("goal:" if view.kind in ("goal", "protected_goal") else "module:") + view.start
        weight = (parameters.gamma if view.activating else -parameters.delta) * view.probability
        style = 'color="#2e7d32"' if view.activating else 'color="#c62828", style=dashed'
        label = f"{view.literal} {weight:.2g}"
        lines.append(
            f"  {_quote(start)} -> {_quote('module:' + view.end)} [{style}, label={_quote(label)}, "
            f"tooltip={_quote(view.kind)}];"
        )
    lines.append("}")
    return "\n".join(lines) + "\n"


def render(dot_text: str, target: Path, file_format: str) -> str | None:
    """Render DOT text with Graphviz into ``target``; returns an error message, or None when done."""
    executable = shutil.which("dot")
    if executable is None:
        return "Graphviz's 'dot' is not installed (Debian: apt-get install graphviz)"
    try:
        result = subprocess.run(
            [executable, f"-T{file_format}", "-o", str(target)],
            input=dot_text.encode(),
            capture_output=True,
            timeout=300,
            check=False,
        )
    except (OSError, subprocess.TimeoutExpired) as error:
        return f"dot failed: {error}"
    if result.returncode != 0:
        message = result.stderr.decode(errors="replace").strip().splitlines()
        return f"dot failed: {message[0] if message else 'exit status ' + str(result.returncode)}"
    return None


def run(args: argparse.Namespace) -> int:
    """Write the DOT text (and the rendering); 1 when the network or the rendering fails."""
    kinds = tuple(kind.strip() for kind in args.kinds.split(",") if kind.strip())
    unknown = [kind for kind in kinds if kind not in LINK_KINDS]
    if unknown:
        print(f"ebn dot: unknown link kind {unknown[0]!r}; expected {', '.join(LINK_KINDS)}", file=sys.stderr)
        return 2
    try:
        network = load_network(args.network)
    except NetworkFileError as error:
        print(f"ebn dot: {error}", file=sys.stderr)
        return 1
    text = to_dot(network, kinds, Path(args.network).stem)
    if args.output:
        output = Path(args.output)
        try:
            output.write_text(text, encoding="utf-8")
        except OSError as error:
            print(f"ebn dot: cannot write {output}: {error.strerror or error}", file=sys.stderr)
            return 1
    else:
        sys.stdout.write(text)
    if args.format:
        base = Path(args.output) if args.output else Path(args.network)
        target = base.with_suffix("." + args.format)
        problem = render(text, target, args.format)
        if problem is not None:
            where = args.output or "standard output"
            message = f"ebn dot: no {args.format} written: {problem}; the DOT text is in {where}"
            print(message, file=sys.stderr)
            return 1
        print(f"ebn dot: wrote {target}", file=sys.stderr)
    return 0
