"""The column caster on few columns, against the numpy reference of ``test_sim_render``:
cheap enough to hold the kernel run as plain Python (``make test-nojit``) to the same
assertions as the compiled one."""

import pytest
from test_sim_render import CAM, POSES, _cast_reference

from doorbench.records import Pose2D
from doorbench.sim.render import Renderer, RenderParams
from doorbench.sim.world import default_world


@pytest.mark.parametrize("max_hits", [24, 3])
def test_few_columns_hits_equal_the_numpy_reference(max_hits: int) -> None:
    renderer = Renderer(default_world(), CAM, RenderParams(columns=96, max_hits=max_hits))
    for pose in (POSES[0], POSES[3], Pose2D(6.0, 0.4, 1.2)):
        hd, hs, hu, hb, hn, _ = renderer.cast(pose)
        assert hn.size == 96
        got = [
            (hd[c, :n].tolist(), hs[c, :n].tolist(), hu[c, :n].tolist(), hb[c, :n].tolist())
            for c, n in enumerate(hn.tolist())
        ]
        assert got == _cast_reference(renderer, pose)
    assert max_hits > 3 or hn.max() == max_hits  # the truncation is exercised
