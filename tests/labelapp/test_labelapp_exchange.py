"""Round trips through CVAT for images 1.1 XML and Label Studio JSON give the same records,
and the commands that do them (``doorbench labels export|import``) agree."""

from __future__ import annotations

import json
import xml.etree.ElementTree as ET
from pathlib import Path

import pytest
from eval_recording import CAMERA, stamp, write_recording

from doorbench.cli import main
from doorbench.data.exchange.cvat import from_cvat, to_cvat
from doorbench.data.exchange.labelstudio import from_labelstudio, to_labelstudio
from doorbench.data.hand_labels import HandDoor, HandFrame, read_hand_labels, records_text
from doorbench.errors import DoorbenchError


def frames(with_partless: bool = True) -> list[HandFrame]:
    a = HandDoor(
        'door1 "<&>"',
        ((250.125, 210.5, 292.0, 243.75), (230.0, 224.0, 297.25, 286.0)),
        (236.0, 214.0, 224.0, 220.0),
        post_double=(True, None),
        lintel_double=None,
        double_door=True,
        state="ajar",
        open_angle=0.35,
        distance=2.5,
        contrast=0.3,
    )
    b = HandDoor(
        "porte-é", (None, (120.0, 150.0, 60.0, 110.0)), (118.0, 160.0, 131.0, 222.0), state=None
    )
    c = HandDoor("door3", ((100.0, 300.0, 80.0, 340.0), None), None, post_double=(None, False))
    out = [
        HandFrame(stamp(0), (a, b), "corridor <a> & b", 1),
        HandFrame(stamp(1), ()),
        HandFrame(stamp(2), (c,), "corridor <a> & b", 1),
    ]
    if with_partless:
        out.append(HandFrame(stamp(3), (HandDoor("far", state=None),), "x"))
    return out


def jsonl(tmp_path: Path, fs: list[HandFrame]) -> Path:
    path = tmp_path / "labels.jsonl"
    path.write_text(records_text(fs, CAMERA))
    return path


def parsed(path_or_text: Path | str) -> list[dict]:
    text = path_or_text.read_text() if isinstance(path_or_text, Path) else path_or_text
    return [json.loads(line) for line in text.splitlines()]


def test_jsonl_to_cvat_to_jsonl_is_the_identity(tmp_path: Path) -> None:
    path = jsonl(tmp_path, frames())
    read = list(read_hand_labels(path).values())
    xml = to_cvat(read, CAMERA.width, CAMERA.height)
    root = ET.fromstring(xml)
    assert root.findtext("version") == "1.1"
    posts = [p for p in root.iter("polyline") if p.get("label") == "post"]
    assert len(posts) == 4 and all(len(p.get("points").split(";")) == 2 for p in posts)
    back = from_cvat(xml)
    assert parsed(records_text(back, CAMERA)) == parsed(path)


def test_jsonl_to_label_studio_to_jsonl_is_the_identity(tmp_path: Path) -> None:
    path = jsonl(tmp_path, frames(with_partless=False))
    tasks, dropped = to_labelstudio(read_hand_labels(path).values(), CAMERA.width, CAMERA.height)
    assert dropped == 0
    back = from_labelstudio(json.dumps(tasks))
    assert parsed(records_text(back, CAMERA)) == parsed(path)
    # a door with nothing drawn cannot be a keypoint: left out, and said so
    assert to_labelstudio(frames(), CAMERA.width, CAMERA.height)[1] == 1


def test_a_cvat_polyline_of_more_points_keeps_its_ends() -> None:
    xml = """<annotations><version>1.1</version>
      <image id="0" name="1000000000.png" width="388" height="388">
        <polyline label="post" points="250,210;270,225;292,243">
          <attribute name="door_id">d</attribute></polyline></image>
      <image id="1" name="1100000000.png" width="388" height="388"/></annotations>"""
    (only,) = from_cvat(xml)
    assert only.stamp_ns == 10**9 and only.doors[0].posts[0] == (250.0, 210.0, 292.0, 243.0)


def test_bad_exchange_files_name_the_place() -> None:
    with pytest.raises(DoorbenchError, match="image 'frame7.png'.*stamp_ns"):
        from_cvat(
            '<annotations><image name="frame7.png"><tag label="frame"/></image></annotations>'
        )
    with pytest.raises(DoorbenchError, match="task 0.*stamp_ns"):
        from_labelstudio('[{"data": {"image": "a.png"}}]')


def test_export_and_import_commands_round_trip(tmp_path: Path) -> None:
    rec = write_recording(tmp_path / "rec.mcap", frames=4, labelled=False)
    path = jsonl(tmp_path, frames(with_partless=False))
    for fmt, name in (("cvat", "x.xml"), ("labelstudio", "x.json")):
        out, back = tmp_path / name, tmp_path / f"back-{fmt}.jsonl"
        args = ["labels", "export", str(rec), str(path), "--format", fmt, "--out", str(out)]
        assert main([*args, "--images", str(tmp_path / "img")]) == 0
        assert (
            main(["labels", "import", str(rec), str(out), "--format", fmt, "--out", str(back)]) == 0
        )
        assert parsed(back) == parsed(path)
    assert sorted(p.name for p in (tmp_path / "img").iterdir()) == [
        f"{stamp(i)}.png" for i in range(3)
    ]
