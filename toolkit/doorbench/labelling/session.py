"""One labelling session: the recording and the label file it was started with, nothing else.

Frames are addressed by their index in the recording; the session reads the recording once
at the start for each frame's stamp, odometry and (simulated recordings) sequence name, and
decodes an image only when the page asks for it. Everything the page sees is built here as
plain JSON-ready data; :mod:`doorbench.labelling.server` only routes.
"""

from __future__ import annotations

import re
import threading
from collections import OrderedDict
from dataclasses import dataclass
from typing import Any

import cv2

from doorbench.data.carry import carry
from doorbench.data.hand_labels import HandDoor, HandFrame, door_from_record, door_record
from doorbench.data.reader import Recording
from doorbench.detect.pipeline import DetectorParams, detect
from doorbench.errors import DoorbenchError
from doorbench.evaluate.matching import MatchParams
from doorbench.labelling.proposals import ProposalParams, propose, unresolved
from doorbench.labelling.review import frame_errors
from doorbench.labelling.store import LabelStore
from doorbench.records import Detection, Pose2D


class NotFound(DoorbenchError):
    """A frame index the recording does not have."""


class BadRequest(DoorbenchError):
    """A request the page should not have sent (bad labels, bad JSON)."""


@dataclass(frozen=True)
class FrameInfo:
    index: int
    stamp_ns: int
    odom: Pose2D | None
    sequence: str  # from the recording's own labels (simulator), else ""


_ID = re.compile(r"^door(\d+)$")


class Session:
    def __init__(
        self,
        recording: Recording,
        store: LabelStore,
        proposals: bool = True,
        detector: DetectorParams | None = None,
        match: MatchParams | None = None,
        proposal_params: ProposalParams | None = None,
    ) -> None:
        self.recording = recording
        self.camera = recording.camera
        self.store = store
        self.proposals_on = proposals
        self.detector = detector or DetectorParams()
        self.match = match or MatchParams()
        self.proposal_params = proposal_params or ProposalParams()
        self._lock = threading.Lock()  # the recording's reader is not shared between threads
        self._images: OrderedDict[int, bytes] = OrderedDict()
        self._detections: dict[int, list[Detection]] = {}
        self.frames: dict[int, FrameInfo] = {}
        for frame in recording.frames():
            pose = frame.odom.pose if frame.odom is not None else None
            seq = frame.labels.sequence if frame.labels is not None else ""
            self.frames[frame.index] = FrameInfo(frame.index, frame.stamp_ns, pose, seq)
        if not self.frames:
            raise DoorbenchError(f"{recording.path}: no readable frame to label")
        self.order = sorted(self.frames)
        by_stamp = {f.stamp_ns for f in self.frames.values()}
        foreign = sorted(set(store.records) - by_stamp)
        if foreign:
            raise DoorbenchError(
                f"{store.path}: {len(foreign)} record(s) are not of an image of "
                f"{recording.path} (first stamp_ns {foreign[0]}); is it the right label file?"
            )

    # ---- frames ---------------------------------------------------------------------------
    def info(self, index: int) -> FrameInfo:
        if index not in self.frames:
            raise NotFound(f"no frame {index} (the recording has {len(self.frames)} frames)")
        return self.frames[index]

    def image_png(self, index: int) -> bytes:
        self.info(index)
        with self._lock:
            if index in self._images:
                self._images.move_to_end(index)
                return self._images[index]
            frame = next(iter(self.recording.frames([index])))
            ok, buf = cv2.imencode(".png", frame.image)
            if not ok:
                raise DoorbenchError(f"{self.recording.path}: frame {index} does not encode")
            self._images[index] = buf.tobytes()
            if len(self._images) > 64:
                self._images.popitem(last=False)
            return self._images[index]

    def detections(self, index: int) -> list[Detection]:
        with self._lock:
            if index not in self._detections:
                frame = next(iter(self.recording.frames([index])))
                self._detections[index] = detect(frame.image, self.camera, self.detector)
            return self._detections[index]

    def sequences(self) -> dict[int, str]:
        """Each frame's sequence: its label's, else the recording's, else the one before's
        (a sequence runs from the frame where it is first named), else the file's name."""
        out: dict[int, str] = {}
        current = self.recording.path.stem
        for i in self.order:
            f = self.frames[i]
            record = self.store.records.get(f.stamp_ns)
            current = (record or {}).get("sequence") or f.sequence or current
            out[i] = current
        return out

    def labelled(self) -> list[int]:
        return [i for i in self.order if self.frames[i].stamp_ns in self.store.records]

    def progress(self) -> list[dict[str, Any]]:
        seqs = self.sequences()
        done = set(self.labelled())
        names = list(dict.fromkeys(seqs.values()))
        return [
            {
                "sequence": s,
                "labelled": sum(1 for i in self.order if seqs[i] == s and i in done),
                "total": sum(1 for i in self.order if seqs[i] == s),
            }
            for s in names
        ]

    def summary(self) -> dict[str, Any]:
        c = self.camera
        return {
            "recording": self.recording.path.name,
            "labels": self.store.path.name,
            "frames": self.order,
            "labelled": self.labelled(),
            "progress": self.progress(),
            "proposals": self.proposals_on,
            "camera": {
                "width": c.width,
                "height": c.height,
                "cx": c.centre[0],
                "cy": c.centre[1],
                "radius": c.radius,
            },
        }

    # ---- one frame ------------------------------------------------------------------------
    def _previous_labelled(self, index: int) -> FrameInfo | None:
        before = [i for i in self.labelled() if i < index]
        return self.frames[before[-1]] if before else None

    def _new_ids(self, n: int) -> list[str]:
        used = [
            int(m.group(1))
            for r in self.store.records.values()
            for d in r["doors"]
            if (m := _ID.match(d["id"]))
        ]
        start = max(used, default=0) + 1
        return [f"door{k}" for k in range(start, start + n)]

    def frame(self, index: int) -> dict[str, Any]:
        f = self.info(index)
        record = self.store.records.get(f.stamp_ns)
        prev = self._previous_labelled(index)
        carried: list[HandDoor] = []
        if prev is not None:
            for door in self.store.frame(prev.stamp_ns).doors:  # type: ignore[union-attr]
                moved = carry(door, prev.odom, f.odom, self.camera)
                if moved.lintel is not None or moved.posts != (None, None):  # still in view
                    carried.append(moved)
        proposals = []
        if self.proposals_on:
            dets = self.detections(index)
            new_ids = self._new_ids(len(dets))
            offered = propose(dets, carried, new_ids, self.camera, self.proposal_params)
            if record is not None:
                done = self.store.frame(f.stamp_ns).doors  # type: ignore[union-attr]
                offered = unresolved(offered, done, self.camera, self.proposal_params)
            proposals = [
                {"door": door_record(p.door, self.camera), "source": p.source} for p in offered
            ]
        return {
            "index": index,
            "stamp_ns": f.stamp_ns,
            "sequence": self.sequences()[index],
            "odometry": f.odom is not None,
            "labelled": record is not None,
            "doors": record["doors"] if record else [],
            "revision": self.store.revision(f.stamp_ns),
            "proposals": proposals,
            "carried": [door_record(d, self.camera) for d in carried],
            "previous": prev.index if prev else None,
            "next_id": self._new_ids(1)[0],
        }

    def save(self, index: int, body: Any) -> dict[str, Any]:
        """Store the page's labels of a frame (``labelled: false`` unlabels it)."""
        f = self.info(index)
        if not isinstance(body, dict) or not isinstance(body.get("revision"), str):
            raise BadRequest("expected {revision, labelled, doors}")
        if body.get("labelled") is False:
            frame = None
        else:
            doors = body.get("doors")
            if not isinstance(doors, list):
                raise BadRequest("doors: expected a list")
            try:
                parsed = tuple(door_from_record(d, f"doors[{i}]") for i, d in enumerate(doors))
            except ValueError as exc:
                raise BadRequest(str(exc)) from exc
            ids = [d.id for d in parsed]
            if len(set(ids)) != len(ids):
                raise BadRequest(f"two doors of frame {index} have the same id")
            frame = HandFrame(f.stamp_ns, parsed, self.sequences()[index])
        with self._lock:
            revision = self.store.put(frame, f.stamp_ns, body["revision"])
        record = self.store.records.get(f.stamp_ns)
        return {
            "index": index,
            "revision": revision,
            "labelled": record is not None,
            "doors": record["doors"] if record else [],
            "progress": self.progress(),
            "labelled_frames": self.labelled(),
        }

    def errors(self) -> dict[str, Any]:
        """The detector's false and missed doors on every labelled frame so far."""
        rows = []
        for i in self.labelled():
            frame = self.store.frame(self.frames[i].stamp_ns)
            assert frame is not None
            row = frame_errors(self.detections(i), frame.doors, self.camera, self.match)
            rows.append({"index": i, **row})
        return {
            "frames": rows,
            "false": sum(len(r["false"]) for r in rows),
            "missed": sum(len(r["missed"]) for r in rows),
            "found": sum(r["found"] for r in rows),
            "tolerance_deg": self.match.bearing_tolerance_deg,
        }
