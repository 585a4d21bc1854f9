"""``doorbench label``: label a recording in the browser (a local web app)."""

from __future__ import annotations

import argparse
import ipaddress
import socket

from doorbench.data.arguments import add_recording_arguments, open_from_args
from doorbench.errors import DoorbenchError

DESCRIPTION = """\
Start a local web app to label the doors of a recording, and print its address. The page
shows a frame with a timeline to scrub; it offers the detector's doors on the frame and the
last labelled frame's doors carried over by the odometry, to accept, adjust or reject; doors
are drawn by clicking the ends of each post (snapped to the radial line through the image
centre) and of the lintel; state, double door and double lines may be "unknown". Every
change is written at once to LABELS.jsonl (an atomic rewrite), in the JSON Lines format of
labels/README.md with the clicked image points and the bearings derived from them.

The server listens on 127.0.0.1 only unless --host says otherwise, and serves only this
recording and this label file. Keys: see the page's "Keys" panel.

examples:
  doorbench label data/default.mcap --labels labels/default-hand.jsonl
  doorbench label run.mcap --labels run.jsonl --no-proposals --port 0
"""


def add_arguments(parser: argparse.ArgumentParser) -> None:
    add_recording_arguments(parser)
    parser.add_argument(
        "--host", default="127.0.0.1", help="address to listen on (default 127.0.0.1)"
    )
    parser.add_argument(
        "--port", type=int, default=8765, help="port (default 8765; 0 picks a free one)"
    )
    parser.add_argument(
        "--no-proposals", action="store_true", help="offer no detector or carried-over doors"
    )
    parser.add_argument("--params", metavar="PARAMS.yaml", help="composite parameters (detector)")


def _loopback(host: str) -> bool:
    try:
        return ipaddress.ip_address(host).is_loopback
    except ValueError:
        return host == "localhost"


def run(args: argparse.Namespace) -> int:
    if args.labels is None:
        raise DoorbenchError("--labels OUT.jsonl is required: the file the labels are saved to")
    import uvicorn

    from doorbench.detect.pipeline import DetectorParams
    from doorbench.labelling.server import create_app
    from doorbench.labelling.session import Session
    from doorbench.labelling.store import LabelStore

    out = args.labels
    args.labels = None  # the label file is written here, not read as a recording's labels
    recording = open_from_args(args)
    if args.params:
        from doorbench.config import load

        detector = load(args.params).detector
    else:
        detector = DetectorParams()
    store = LabelStore(out, recording.camera)
    try:
        session = Session(recording, store, proposals=not args.no_proposals, detector=detector)
        family = socket.AF_INET6 if ":" in args.host else socket.AF_INET
        sock = socket.socket(family, socket.SOCK_STREAM)
        sock.setsockopt(socket.SOL_SOCKET, socket.SO_REUSEADDR, 1)
        try:
            sock.bind((args.host, args.port))
        except OSError as exc:
            raise DoorbenchError(
                f"cannot listen on {args.host}:{args.port} ({exc.strerror})"
            ) from exc
        sock.listen(128)  # connections wait in the backlog until uvicorn takes them
        port = sock.getsockname()[1]
        hosts = [args.host, "127.0.0.1", "localhost", "[::1]"] if _loopback(args.host) else ["*"]
        app = create_app(session, allowed_hosts=hosts)
        shown = f"[{args.host}]" if family == socket.AF_INET6 else args.host
        print(f"doorbench label: {len(session.order)} frames of {recording.path}, labels -> {out}")
        print(f"doorbench label: open http://{shown}:{port}/  (Ctrl+C stops)", flush=True)
        server = uvicorn.Server(uvicorn.Config(app, log_level="warning", access_log=False))
        server.run(sockets=[sock])
    finally:
        store.close()
    return 0
