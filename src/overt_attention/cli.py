"""The ``overt-attention`` command: ``node``, ``naoqi``, ``check-config``, ``standin-robot``,
``standin-naoqi``, ``sim``, ``demo``, ``view``, ``record``, ``replay``."""

from __future__ import annotations

import argparse
import logging
import os
import sys
from typing import List, NoReturn, Optional


def _check_config(args: argparse.Namespace) -> int:
    from .settings.config import ConfigError, load_config

    try:
        config = load_config(args.file)
    except ConfigError as error:
        for problem in error.problems:
            print(f"error: {problem}", file=sys.stderr)
        print(f"{args.file}: {len(error.problems)} problem(s)", file=sys.stderr)
        return 1
    for line in config.describe():
        print(line)
    print(f"{args.file}: OK")
    return 0


def single_threaded_numerics() -> None:
    """One thread for numpy's OpenBLAS and for OpenCV in this process (call before numpy is imported).

    The node's matrices and images are small: on a robot's few cores, shared with its other
    nodes, the libraries' worker threads cost more than they save (a small matrix product from
    OpenBLAS's threads took 10-100x its single-thread time on a busy two-core machine). An
    explicit ``OPENBLAS_NUM_THREADS`` in the environment is kept.
    """
    os.environ.setdefault("OPENBLAS_NUM_THREADS", "1")
    import cv2

    cv2.setNumThreads(1)


def _node(args: argparse.Namespace, ros_args: List[str]) -> int:
    sys.argv = [sys.argv[0]] + ros_args  # rospy reads remappings (name:=value) from sys.argv
    single_threaded_numerics()
    from .ros import node

    return node.main(args.config)


def _standin_robot(args: argparse.Namespace, rest: List[str]) -> int:
    from .settings.config import load_config_for_command

    config = load_config_for_command(args.config)
    if config is None:
        return 1
    ros_args = [a for a in rest if ":=" in a]
    sys.argv = [sys.argv[0]] + ros_args
    from .ros import standin_robot

    return standin_robot.run(config, [a for a in rest if ":=" not in a])


def _sim(rest: List[str]) -> int:
    from .ros import sim_node

    return sim_node.run([a for a in rest if ":=" not in a], [a for a in rest if ":=" in a])


def _naoqi(args: argparse.Namespace) -> int:
    from .naoqi import QiMissingError, require_qi

    try:
        require_qi()
    except QiMissingError as error:
        print(f"overt-attention naoqi: {error}", file=sys.stderr)
        return 1
    from .naoqi.robot import NaoqiSettings
    from .naoqi import shell

    width, _, height = args.resolution.partition("x")
    try:
        size = (int(width), int(height))
    except ValueError:
        print(f"overt-attention naoqi: --resolution must be WxH (e.g. 320x240); got {args.resolution!r}", file=sys.stderr)
        return 1
    settings = NaoqiSettings(url=args.url, listen=args.listen, width_px=size[0], height_px=size[1], head_command=args.head_command)
    exit_past_qi(shell.main(args.config, settings))


def exit_past_qi(code: int) -> NoReturn:
    """End a process that used qi with ``code``, its output flushed, without the interpreter's
    teardown: the shell has closed its session, but libqi's own threads may still be running, and
    destroying its objects under them then aborts the process (SIGABRT, exit -6: seen twice in a
    full test run, when the robot went away and at a stop on SIGTERM)."""
    logging.shutdown()
    sys.stdout.flush()
    sys.stderr.flush()
    os._exit(code)


def _standin_naoqi(rest: List[str]) -> int:
    from .naoqi import QiMissingError, require_qi

    try:
        require_qi()
    except QiMissingError as error:
        print(f"overt-attention standin-naoqi: {error}", file=sys.stderr)
        return 1
    from .naoqi import standin_naoqi

    exit_past_qi(standin_naoqi.main(rest))


def _view(rest: List[str]) -> int:
    from .ros import live_view

    return live_view.run([a for a in rest if ":=" not in a], [a for a in rest if ":=" in a])


def _record(rest: List[str]) -> int:
    from .ros import recording

    return recording.record_main([a for a in rest if ":=" not in a], [a for a in rest if ":=" in a])


def _replay(rest: List[str]) -> int:
    from .ros import replay

    return replay.main(rest)


def _demo(args: argparse.Namespace) -> int:
    from .ros import demo

    return demo.main(output_dir=args.output)


def _parser() -> argparse.ArgumentParser:
    parser = argparse.ArgumentParser(prog="overt-attention", description="Overt attention for the Pepper robot.")
    sub = parser.add_subparsers(dest="command", required=True)

    p_node = sub.add_parser("node", help="run the overtAttention ROS node")
    p_node.add_argument("--config", help="configuration file (default: the package's config/overtAttentionConfiguration.ini)")

    p_naoqi = sub.add_parser("naoqi", help="run overt attention on a NAOqi robot, without ROS (needs qi)")
    p_naoqi.add_argument("--url", default="tcp://127.0.0.1:9559", help="the robot's NAOqi endpoint, tcp://ROBOT:9559")
    p_naoqi.add_argument("--config", help="configuration file (default: the package's config/overtAttentionConfiguration.ini)")
    p_naoqi.add_argument("--listen", default="tcp://127.0.0.1:0",
                         help="where this process serves OvertAttention to the robot's clients: the default when it "
                              "runs on the robot; tcp://ADDRESS:0 with an address the robot reaches when it runs elsewhere")
    p_naoqi.add_argument("--resolution", default="320x240", help="top camera resolution WxH (an ALVideoDevice size)")
    p_naoqi.add_argument("--head-command", default="interpolation", choices=("interpolation", "stream"),
                         help="head trajectories as ALMotion.angleInterpolation calls, or streamed with setAngles")

    sub.add_parser("standin-naoqi", help="run a stand-in NAOqi robot driven by the simulator (for tests)",
                   add_help=False)

    p_check = sub.add_parser("check-config", help="validate a configuration file without ROS")
    p_check.add_argument("file")

    p_robot = sub.add_parser("standin-robot", help="run a stand-in robot: head action server, joints, base, pose")
    p_robot.add_argument("--config", help="configuration file whose topics to serve")

    sub.add_parser("sim", help="run the simulated Pepper in a scenario (see `overt-attention sim -h`)",
                   add_help=False)

    sub.add_parser("view", help="serve a live view of the node's attention in the browser (needs rerun-sdk)",
                   add_help=False)
    sub.add_parser("record", help="record the node's inputs to a rosbag", add_help=False)
    sub.add_parser("replay", help="feed a recording through the core offline and print the decisions",
                   add_help=False)

    p_demo = sub.add_parser("demo", help="start a master, the robot and the node, and drive the modes")
    p_demo.add_argument("--output", default="output", help="folder for the demo's outputs")

    return parser


def main(argv: Optional[List[str]] = None) -> int:
    parser = _parser()
    args, rest = parser.parse_known_args(argv)
    if args.command == "node":
        unknown = [a for a in rest if ":=" not in a]
        if unknown:
            parser.error(f"unrecognised arguments: {' '.join(unknown)}")
        return _node(args, rest)
    if args.command == "standin-robot":
        return _standin_robot(args, rest)
    passing_on = {"sim": _sim, "standin-naoqi": _standin_naoqi, "view": _view, "record": _record, "replay": _replay}
    if args.command in passing_on:
        return passing_on[args.command](rest)
    if rest:
        parser.error(f"unrecognised arguments: {' '.join(rest)}")
    if args.command == "check-config":
        return _check_config(args)
    if args.command == "naoqi":
        return _naoqi(args)
    return _demo(args)


if __name__ == "__main__":
    sys.exit(main())
