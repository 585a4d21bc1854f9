"""World YAML: the schema's errors name the field; the default and random worlds are valid."""

from pathlib import Path

import pytest
import yaml

from doorbench.cli import main
from doorbench.errors import DoorbenchError
from doorbench.sim.world import (
    default_world,
    load_world,
    random_world,
    world_from_mapping,
    world_to_mapping,
)


def _write(tmp_path: Path, data: object) -> Path:
    path = tmp_path / "world.yaml"
    path.write_text(yaml.safe_dump(data))
    return path


def _office() -> dict:
    return world_to_mapping(default_world())


def test_a_bad_width_names_file_door_and_field(tmp_path: Path) -> None:
    data = _office()
    data["doors"][3]["width"] = -0.8
    with pytest.raises(
        DoorbenchError, match=r"^world\.yaml: doors\[3\]\.width: expected a number > 0\.3.*-0\.8"
    ):
        load_world(_write(tmp_path, data))


@pytest.mark.parametrize(
    ("path", "value", "message"),
    [
        (
            ("doors", 0, "state"),
            "half-open",
            r"doors\[0\]\.state: expected one of closed, open, ajar",
        ),
        (("doors", 1, "case_colour"), "grey", r"doors\[1\]\.case_colour: expected a colour"),
        (("doors", 2, "post_edges"), ["double"], r"doors\[2\]\.post_edges: expected two of"),
        (("doors", 2, "leaves"), 1.5, r"doors\[2\]\.leaves: expected an integer"),
        (("corridor", "width"), "wide", r"corridor\.width: expected a number > 0\.8"),
        (("distractors", 0, "cls"), "sofa", r"distractors\[0\]\.cls: expected one of pillar"),
        (("doors", 4, "hinge_side"), "left", r"doors\[4\]\.hinge_side: unknown field"),
    ],
)
def test_each_bad_field_is_named(tmp_path: Path, path: tuple, value: object, message: str) -> None:
    data = _office()
    node = data
    for key in path[:-1]:
        node = node[key]
    node[path[-1]] = value
    with pytest.raises(DoorbenchError, match=message):
        load_world(_write(tmp_path, data))


def test_overlapping_doors_and_unknown_two_pass_door_are_rejected() -> None:
    data = _office()
    data["doors"][1]["x"] = data["doors"][0]["x"] + 0.5
    with pytest.raises(DoorbenchError, match=r"doors\[1\]\.x: door D2 overlaps doors\[0\] \(D1\)"):
        world_from_mapping(data)
    data = _office()
    data["two_pass_open"] = ["D99"]
    with pytest.raises(DoorbenchError, match=r"two_pass_open\[0\]: no door 'D99'"):
        world_from_mapping(data)


def test_cli_reports_the_field_and_exits_2(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    data = _office()
    data["doors"][3]["width"] = 0
    status = main(
        [
            "simulate",
            "--world",
            str(_write(tmp_path, data)),
            "--out",
            str(tmp_path / "x.mcap"),
            "--frames",
            "2",
            "--no-progress",
        ]
    )
    assert status == 2
    assert "doors[3].width" in capsys.readouterr().err
    assert not (tmp_path / "x.mcap").exists()


def test_world_mapping_round_trip_and_random_worlds_validate() -> None:
    office = default_world()
    assert world_from_mapping(world_to_mapping(office)) == office
    for seed in range(5):
        w = random_world(seed)
        assert world_from_mapping(world_to_mapping(w)) == w
        assert {d.side for d in w.doors} <= {"left", "right"}


def test_default_office_matches_the_issue() -> None:
    w = default_world()
    assert 25.0 <= w.corridor.length <= 30.0 and abs(w.corridor.width - 2.0) < 0.3
    widths = {d.width for d in w.doors}
    assert {0.79, 0.89} <= widths  # Lee's standard doors
    assert any(d.width < 0.7 for d in w.doors) and any(d.leaves == 2 for d in w.doors)
    assert {d.side for d in w.doors} == {"left", "right"}
    assert any("single" in d.post_edges for d in w.doors)
    assert len({d.recess for d in w.doors}) >= 3
    assert {x.cls for x in w.distractors} == {
        "pillar",
        "cabinet",
        "shelf",
        "picture",
        "poster",
        "window",
        "person",
    }
