"""The command line of pictures: `replay export` and the picture flags of `run`."""

from __future__ import annotations

import argparse
import math
from pathlib import Path
from typing import TYPE_CHECKING, Any

from beaconswarm.errors import UserError, output_path, short
from beaconswarm.robotics import is_export_path

if TYPE_CHECKING:  # matplotlib loads only when a picture is drawn
    from beaconswarm.pictures.scene import SceneStyle, Track

VIDEO_SPEED = 10.0  # simulated seconds per video second, by default
OUT_HELP = "the snapshot's file: .svg or .pdf (vector), .png"
SPEED_HELP = f"simulated seconds per video second (default {VIDEO_SPEED:g})"
REPLAY_HELP = ("a replay file: the viewer's HTML page (run --replay FILE.html, demo) or JSON "
               "(run --replay FILE.json)")


def size_arg(text: str) -> tuple[int, int]:
    """An argparse type: a video size 'WIDTHxHEIGHT' in pixels."""
    parts = text.lower().split("x")
    if len(parts) != 2 or not all(p.strip().isdigit() and len(p) < 20 for p in parts):
        raise argparse.ArgumentTypeError(
            f"expected WIDTHxHEIGHT in pixels, e.g. 1280x720, got {short(text)}")
    from beaconswarm import checks

    try:
        return checks.video_size([int(p) for p in parts], "--size")
    except checks.FieldError as exc:
        raise argparse.ArgumentTypeError(exc.problem) from None


def _number(text: str, low: float, what: str) -> float:
    """A finite number of at least `low`, or an argparse error."""
    try:
        value = float(text)
    except ValueError:
        value = math.nan
    if not math.isfinite(value) or value < low:
        raise argparse.ArgumentTypeError(f"expected {what}, got {short(text)}")
    return value


def _positive(text: str) -> float:
    """An argparse type: a finite number above 0."""
    value = _number(text, 0.0, "a finite number above 0")
    if value == 0:
        raise argparse.ArgumentTypeError(f"expected a finite number above 0, got {short(text)}")
    return value


def _seconds(text: str) -> float:
    """An argparse type: seconds, 0 or more."""
    return _number(text, 0.0, "seconds, 0 or more")


def snapshot_time(text: str) -> float:
    """An argparse type: `t=SECONDS` (or SECONDS), or `t=end` (infinity: the last frame)."""
    value = text[2:] if text.startswith("t=") else text
    if value == "end":
        return math.inf
    try:
        return _seconds(value)
    except argparse.ArgumentTypeError:
        raise argparse.ArgumentTypeError(f"expected t=SECONDS or t=end, got {short(text)}"
                                         ) from None


def add_picture_args(p: argparse.ArgumentParser, video_help: str, out_help: str = OUT_HELP,
                     speed_help: str = SPEED_HELP) -> None:
    """The flags of videos and snapshots (`run`, `replay export`)."""
    g = p.add_argument_group("pictures (docs/viewer.md)")
    g.add_argument("--video", metavar="FILE", help=video_help)
    g.add_argument("--snapshot", type=snapshot_time, metavar="t=SECONDS",
                   help="draw the trial at this time (or t=end) into --out")
    g.add_argument("--out", metavar="FILE", help=out_help)
    g.add_argument("--fps", type=_positive, help="video frames per second (mp4 20, GIF 10)")
    g.add_argument("--speed", type=_positive, help=speed_help)
    g.add_argument("--size", type=size_arg, metavar="WxH",
                   help="video size in pixels (mp4 1280x720, GIF 640x360)")
    g.add_argument("--trail", type=_seconds, default=5.0, metavar="SECONDS",
                   help="each explorer's last SECONDS drawn as a fading line (0: none; default 5)")
    g.add_argument("--hops", choices=("none", "fwd", "rev"), default="fwd",
                   help="the beacons' hop-counts shown: forwards (default), reverse or none")
    g.add_argument("--quiet", action="store_true", help="no progress bar")


def wants_pictures(args: argparse.Namespace) -> bool:
    """Whether the flags ask for a video or a snapshot."""
    return bool(args.video) or args.snapshot is not None


def check_picture_args(args: argparse.Namespace) -> None:
    """Refuse picture flags that do not fit together, before any work is done."""
    from beaconswarm.pictures.scene import check_snapshot_path
    from beaconswarm.pictures.video import check_video_path

    if args.snapshot is None and args.out is not None:
        raise UserError("--out applies with --snapshot (the snapshot's file)"
                        + ("; a .mcap or .rrd of the trial: --record FILE"
                           if is_export_path(args.out) else ""))
    if args.snapshot is not None:
        if args.out is None:
            raise UserError("--snapshot needs --out FIG (.svg, .pdf or .png)")
        check_snapshot_path(args.out, "--out")
        output_path(args.out, "--out")
    if args.video:
        output_path(args.video, "--video")
        check_video_path(args.video, "--video")
        if args.fps is not None:  # the frames' count waits for the trial's length
            from beaconswarm import checks

            checks.number(args.fps, "--fps", *checks.VIDEO_FPS, low_ok=True)


def style_of(args: argparse.Namespace) -> SceneStyle:
    """The scene style the flags ask for."""
    from beaconswarm.pictures.scene import SceneStyle

    return SceneStyle(trail_s=args.trail, hops=args.hops)


def export_pictures(track: Track, args: argparse.Namespace) -> list[Path]:
    """Write the video and the snapshot the flags ask for; the paths written."""
    from beaconswarm.pictures.scene import save_snapshot
    from beaconswarm.pictures.video import write_video

    written = []
    if args.snapshot is not None:
        t = track.end if math.isinf(args.snapshot) else args.snapshot
        if t > track.end + 1e-9:
            raise UserError(f"--snapshot t={t:g}: after the trial's end ({track.end:.1f} s)")
        written.append(save_snapshot(track, t, args.out, style_of(args)))
    if args.video:
        written.append(write_video(track, args.video, fps=args.fps,
                                   speed=args.speed or VIDEO_SPEED,
                                   size=args.size, style=style_of(args),
                                   progress=False if args.quiet else None,
                                   name=lambda key: f"--{key}"))
    return written


def export_result(result: dict[str, Any], args: argparse.Namespace) -> list[Path]:
    """The pictures of a trial result that has a replay (`run --video ...`)."""
    from beaconswarm.pictures.scene import Track

    return export_pictures(Track.from_replay(result["replay"], result), args)


def cmd_replay_export(args: argparse.Namespace) -> int:
    """Turns a replay file into a video, a snapshot, an MCAP file or a Rerun recording."""
    from beaconswarm.pictures.replay_file import load_replay
    from beaconswarm.pictures.scene import Track

    robotics = args.out is not None and is_export_path(args.out)
    if not (wants_pictures(args) or robotics):
        raise UserError("replay export: give --video FILE and/or --snapshot t=SECONDS --out "
                        "FIG, or --out FILE.mcap / FILE.rrd")
    if robotics:
        _check_export_out(args)
    else:
        check_picture_args(args)
    replay, summary = load_replay(args.replay)
    if wants_pictures(args):
        for path in export_pictures(Track.from_replay(replay, summary), args):
            print(f"wrote {path}")
    if robotics:
        from beaconswarm.robotics import export

        print(f"wrote {export(replay, args.out, summary, '--out')}")
    return 0


def _check_export_out(args: argparse.Namespace) -> None:
    """`replay export --out FILE.mcap|.rrd`: the file, its library, and no snapshot."""
    from beaconswarm.robotics import check_export

    if args.snapshot is not None:
        raise UserError("--snapshot needs --out FIG (.svg, .pdf or .png): write the "
                        f"{Path(args.out).suffix} in a command of its own")
    check_export(args.out, "--out")
    if args.video:
        check_picture_args(argparse.Namespace(**{**vars(args), "out": None}))


def cmd_replay_view(args: argparse.Namespace) -> int:
    """Opens a replay file in the Rerun viewer."""
    from beaconswarm.pictures.replay_file import load_replay
    from beaconswarm.robotics import need

    if not args.rerun:
        raise UserError("replay view: give --rerun (the Rerun viewer); the HTML replay "
                        "opens in a browser as it is")
    need("rrd", "--rerun")
    from beaconswarm.robotics.rerun_file import view, viewer_problem

    problem = viewer_problem()
    if problem is not None:
        raise UserError(f"--rerun: {problem}")
    replay, summary = load_replay(args.replay)
    view(replay, summary)
    print(f"{args.replay}: sent to the Rerun viewer")
    return 0


def add_replay_parser(sub: Any) -> None:
    """`replay export REPLAY --video FILE | --snapshot t=T --out FIG | --out FILE.mcap|.rrd`
    and `replay view REPLAY --rerun`."""
    replay = sub.add_parser("replay", help="videos, figures and robotics files of a replay "
                            "file; a replay in the Rerun viewer")
    commands = replay.add_subparsers(dest="replay_command", metavar="COMMAND", required=True)
    export = commands.add_parser("export", help="a replay as a video (mp4, GIF), a snapshot, "
                                 "an MCAP file of ROS 2 messages or a Rerun recording")
    export.add_argument("replay", metavar="REPLAY", help=REPLAY_HELP)
    add_picture_args(export, "write the replay as a video: .mp4 (needs ffmpeg: "
                     "pip install 'beaconswarm[video]') or .gif",
                     out_help=OUT_HELP + "; or the trial as an MCAP file of ROS 2 messages "
                     "(.mcap: Foxglove, ros2 bag) or a Rerun recording (.rrd); these need "
                     "pip install -e '.[robotics]'")
    export.set_defaults(func=cmd_replay_export)
    view = commands.add_parser("view", help="open a replay in a viewer: --rerun")
    view.add_argument("replay", metavar="REPLAY", help=REPLAY_HELP)
    view.add_argument("--rerun", action="store_true",
                      help="spawn the Rerun viewer (rerun-sdk ships it: "
                      "pip install -e '.[robotics]'; it needs a display)")
    view.set_defaults(func=cmd_replay_view)
