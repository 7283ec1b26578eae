"""``ebn replay``: run a network over recorded demonstrations offline and compare with the teacher.

Exit status: 0 replayed every input, 1 error, 3 replayed but some inputs were skipped.
"""

from __future__ import annotations

import argparse
import json
import sys
from pathlib import Path

from ebn_core.analysis.replay import DEFAULT_TOP_MODULES

EXIT_SKIPPED = 3


def add_arguments(parser: argparse.ArgumentParser) -> None:
    """The options of ``ebn replay``."""
    parser.add_argument(
        "bags", nargs="+", metavar="BAGS", help="bag directories, .mcap files, folders of bags or globs"
    )
    parser.add_argument("--network", required=True, metavar="NET.yaml", help="the network file to replay")
    parser.add_argument(
        "--plot", metavar="OUT.png", help="plot a and h of the top modules over one demonstration"
    )
    parser.add_argument(
        "--plot-index", type=int, default=0, help="which demonstration to plot (0-based, default the first)"
    )
    parser.add_argument(
        "--top",
        type=int,
        default=DEFAULT_TOP_MODULES,
        help=f"modules in the plot (default {DEFAULT_TOP_MODULES})",
    )
    parser.add_argument(
        "--reaction",
        default="auto",
        metavar="auto|STEPS|SECONDS",
        help=(
            "also replay with the network shown what the teacher saw when giving each command: "
            "'auto' (default) estimates the reaction from the replayed demonstrations, as ebn learn "
            "does; STEPS or SECONDS gives it; 0 replays as recorded only"
        ),
    )
    parser.add_argument(
        "--rate",
        type=float,
        default=None,
        metavar="HZ",
        help=(
            "the demonstrations' rate, for --reaction SECONDS (default: the network's, else the "
            "bags' rate_hz, else the skill's step rate, else 5 Hz)"
        ),
    )
    parser.add_argument("--json", action="store_true", help="print the numbers as JSON")


def run(args: argparse.Namespace) -> int:
    """Replay bags through a network; see the module docstring for the exit status."""
    from ebn_core.analysis.replay import plot_replay, replay
    from ebn_core.ebn.network_file import NetworkFileError, load_network
    from ebn_core.io.bag_folders import load_demonstrations
    from ebn_core.learning.learner import demonstration_rate
    from ebn_core.learning.reaction import (
        ReactionError,
        estimate_demonstrations,
        given_reaction,
        parse_reaction,
        rate_problem,
    )
    from ebn_core.skills.bag_source import demonstration_reader
    from ebn_core.skills.model import SkillError
    from ebn_core.skills.paper import network_skill

    try:
        setting = parse_reaction(args.reaction)
    except ReactionError as error:
        print(f"ebn replay: {error}", file=sys.stderr)
        return 2
    if args.rate is not None and (problem := rate_problem(args.rate)) is not None:
        print(f"ebn replay: {problem}", file=sys.stderr)
        return 2
    try:
        network = load_network(args.network)
    except NetworkFileError as error:
        print(f"ebn replay: {error}", file=sys.stderr)
        return 1
    try:
        # the network's skill (for a file without one the paper's shipped skill of its percepts)
        # reads the percepts from the recorded messages, as the executor reads them live
        skill = network_skill(network, args.network)
    except SkillError as error:
        print(f"ebn replay: {error}", file=sys.stderr)
        return 1
    read = demonstration_reader(skill)
    demonstrations, skipped = load_demonstrations(args.bags, read=read)
    for path, reason in skipped:
        print(f"ebn replay: skipped {path}: {reason}", file=sys.stderr)
    if not demonstrations:
        print(f"ebn replay: no usable demonstrations in {' '.join(args.bags)}", file=sys.stderr)
        return 1
    report = replay(network, demonstrations)
    learned = network.source.get("reaction") if isinstance(network.source, dict) else None
    # the rate the network was learned at, else the replayed demonstrations' (their metadata, else
    # the network's skill's step rate, else 5 Hz), as ebn learn takes it
    rate = args.rate or (
        float(learned["rate_hz"])
        if isinstance(learned, dict) and isinstance(learned.get("rate_hz"), int | float)
        else demonstration_rate(demonstrations, skill)
    )
    if setting.auto:
        # the percepts ebn learn counted the estimate's cells over (the goals'), else all the network's
        counted = learned.get("percepts") if isinstance(learned, dict) else None
        percepts = (
            tuple(counted)
            if isinstance(counted, list) and counted and all(isinstance(name, str) for name in counted)
            else network.percept_names
        )
        reaction = estimate_demonstrations(demonstrations, percepts=percepts, rate_hz=rate)
    else:
        try:
            reaction = given_reaction(len(demonstrations), setting.given_steps(rate), rate)
        except ReactionError as error:
            print(f"ebn replay: {error}", file=sys.stderr)
            return 2
    # the agreement at the reaction: the network shown what the teacher saw (0 everywhere: as recorded)
    at_reaction = None if reaction.is_zero else replay(network, demonstrations, reactions=reaction.steps)
    if args.plot:
        if not 0 <= args.plot_index < len(report.replays):
            print(f"ebn replay: --plot-index must lie in 0..{len(report.replays) - 1}", file=sys.stderr)
            return 1
        Path(args.plot).parent.mkdir(parents=True, exist_ok=True)
        plot_replay(report.replays[args.plot_index], args.plot, top=args.top)
    data = report.to_json()
    data["skipped"] = [{"path": path, "reason": reason} for path, reason in skipped]
    data["reaction"] = {
        **reaction.to_source(),
        "line": reaction.summary(),
        "agreement": round((at_reaction or report).agreement, 4),
        "moving_agreement": round((at_reaction or report).moving_agreement, 4),
        "per_demonstration": [
            {"name": r.name, "reaction": d, "agreement": round(r.agreement, 4)}
            for r, d in zip((at_reaction or report).replays, reaction.steps, strict=True)
        ],
    }
    if args.plot:
        data["plot"] = args.plot
    if args.json:
        print(json.dumps(data, indent=2))
    else:
        print(f"network {args.network}: {len(network.modules)} modules")
        for entry in data["demonstrations"]:
            print(f"  {entry['name']}: {entry['steps']} steps, agreement {100 * entry['agreement']:.1f} %")
        idle = (
            f" ({data['idle_steps']} idle; on the other {data['steps'] - data['idle_steps']}, "
            f"the ones ebn learn learns from: {100 * data['moving_agreement']:.1f} %)"
            if data["idle_steps"]
            else ""
        )
        print(
            f"overall: {data['steps']} steps over {len(report.replays)} demonstrations, "
            f"agreement with the teacher {100 * data['agreement']:.1f} %{idle}"
        )
        if at_reaction is None:
            print(f"{reaction.summary()}: the agreement above is the agreement at the reaction")
        else:
            print(
                f"{reaction.summary()}\n  with the network shown what the teacher saw: agreement "
                f"{100 * at_reaction.agreement:.1f} % (moving steps "
                f"{100 * at_reaction.moving_agreement:.1f} %;"
                f" as recorded {100 * report.agreement:.1f} %)"
            )
        width = max([len(label) for label in report.labels] + [len("teacher \\ network")])
        print("confusion (rows: teacher, columns: network):")
        print(
            "  "
            + "teacher \\ network".ljust(width)
            + "".join(label.rjust(max(8, len(label) + 2)) for label in report.labels)
        )
        for label, row in zip(report.labels, report.confusion, strict=True):
            cells = "".join(
                str(int(count)).rjust(max(8, len(name) + 2))
                for count, name in zip(row, report.labels, strict=True)
            )
            print("  " + label.ljust(width) + cells)
        if args.plot:
            print(f"wrote {args.plot}")
    return EXIT_SKIPPED if skipped else 0
