"""The ``overt-attention`` command: ``node``, ``check-config``, ``standin-robot``, ``sim``, ``demo``,
``view``, ``record``, ``replay``."""

from __future__ import annotations

import argparse
import os
import sys
from typing import List, Optional


def _check_config(args: argparse.Namespace) -> int:
    from .config import ConfigError, load_config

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
    from .config import load_config_for_command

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


def main(argv: Optional[List[str]] = None) -> int:
    parser = argparse.ArgumentParser(prog="overt-attention", description="Overt attention for the Pepper robot.")
    sub = parser.add_subparsers(dest="command", required=True)

    p_node = sub.add_parser("node", help="run the overtAttention ROS node")
    p_node.add_argument("--config", help="configuration file (default: the package's config/overtAttentionConfiguration.ini)")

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

    args, rest = parser.parse_known_args(argv)
    if args.command == "node":
        unknown = [a for a in rest if ":=" not in a]
        if unknown:
            parser.error(f"unrecognised arguments: {' '.join(unknown)}")
        return _node(args, rest)
    if args.command == "standin-robot":
        return _standin_robot(args, rest)
    if args.command == "sim":
        return _sim(rest)
    if args.command == "view":
        return _view(rest)
    if args.command == "record":
        return _record(rest)
    if args.command == "replay":
        return _replay(rest)
    if rest:
        parser.error(f"unrecognised arguments: {' '.join(rest)}")
    if args.command == "check-config":
        return _check_config(args)
    return _demo(args)


if __name__ == "__main__":
    sys.exit(main())
