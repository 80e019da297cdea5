"""Tests of the segments a camera tracks: end points from geoms and sites, declaration errors."""

import math

import mujoco
import numpy as np
import pytest

from compskill.sensing import Segment, SegmentCamera


def _set_stick(data, x=0.0, z=0.0, angle=0.0):
    data.qpos[:3] = [x, z, angle]


@pytest.mark.parametrize("angle", [0.0, math.pi / 2, 0.7])
def test_geom_end_points_are_the_fromto_points(model, data, camera, angle):
    """End 0 is the ``from`` point (0, 0, 0.2), end 1 the ``to`` point, moved with the body."""
    cam = SegmentCamera(model, camera, [Segment("stick", geom="stick")])
    _set_stick(data, x=0.1, z=-0.05, angle=angle)
    pts = cam.true_points(data)
    # A hinge about +y turns body z = (0, 0, 1) into (sin a, 0, cos a).
    axis = np.array([math.sin(angle), 0.0, math.cos(angle)])
    centre = np.array([0.1, 0.0, -0.05])
    np.testing.assert_allclose(pts, [[centre + 0.2 * axis, centre - 0.2 * axis]], atol=1e-12)


def test_site_end_points_and_geom_end_points_agree(model, data, camera):
    segs = [Segment("by_geom", geom="stick"), Segment("by_sites", sites=("tip", "butt"))]
    cam = SegmentCamera(model, camera, segs)
    _set_stick(data, x=-0.2, z=0.1, angle=1.1)
    pts = cam.true_points(data)
    assert pts.shape == (2, 2, 3)
    np.testing.assert_allclose(pts[0], pts[1], atol=1e-12)
    assert cam.segment_names == ("by_geom", "by_sites")


def test_the_callers_data_is_read_not_written(model, data, camera):
    """The camera computes its own kinematics from qpos: data's stale positions are not used."""
    cam = SegmentCamera(model, camera, [Segment("stick", geom="stick")])
    _set_stick(data, x=0.3)  # no mj_forward: data.geom_xpos still holds the zeros of MjData()
    before = data.geom_xpos.copy()
    pts = cam.true_points(data)
    np.testing.assert_array_equal(data.geom_xpos, before)
    np.testing.assert_allclose(pts[0, :, 0], [0.3, 0.3])


@pytest.mark.parametrize(
    ("kwargs", "error", "match"),
    [
        (dict(name="s"), ValueError, "segment 's': give exactly one of geom and sites"),
        (dict(name="s", geom="g", sites=("a", "b")), ValueError, "give exactly one"),
        (dict(name=""), TypeError, "name: expected a non-empty string"),
        (dict(name="s", geom=3), TypeError, r"segment 's'.geom: expected a geom name"),
        (dict(name="s", sites=("a",)), ValueError, r"segment 's'.sites: expected two site"),
        (dict(name="s", sites="ab"), TypeError, r"segment 's'.sites: expected a sequence"),
        (dict(name="s", geom="g", ignore=("x", 1)), TypeError, r"segment 's'.ignore"),
    ],
)
def test_bad_segment_declarations_are_clear_errors(kwargs, error, match):
    with pytest.raises(error, match=match):
        Segment(**kwargs)


@pytest.mark.parametrize(
    ("segments", "error", "match"),
    [
        ([], ValueError, "segments: expected a non-empty sequence of Segment"),
        (Segment("s", geom="stick"), ValueError, "segments: expected a non-empty sequence"),
        (["stick"], TypeError, r"segments\[0\]: expected a Segment"),
        ([Segment("s", geom="stik")], ValueError, r"segments\[0\] \('s'\).geom: no geom named"),
        ([Segment("s", geom="box")], ValueError, "expected a capsule or cylinder geom, got box"),
        ([Segment("s", sites=("tip", "nose"))], ValueError, r"\.sites: no site named 'nose'"),
        ([Segment("s", geom="stick", ignore=("lnk",))], ValueError, r"\.ignore: no geom named"),
        (
            [Segment("s", geom="stick"), Segment("s", sites=("tip", "butt"))],
            ValueError,
            r"segments\[1\]: the name 's' is used twice",
        ),
    ],
)
def test_segments_the_model_lacks_are_clear_errors(model, camera, segments, error, match):
    with pytest.raises(error, match=match):
        SegmentCamera(model, camera, segments)


def test_a_cylinder_is_a_segment_too(camera):
    m = mujoco.MjModel.from_xml_string(
        '<mujoco><worldbody><geom name="c" type="cylinder" fromto="0 0 0 0.1 0 0" size="0.01"/>'
        "</worldbody></mujoco>"
    )
    cam = SegmentCamera(m, camera, [Segment("c", geom="c")])
    np.testing.assert_allclose(
        cam.true_points(mujoco.MjData(m)), [[[0, 0, 0], [0.1, 0, 0]]], atol=1e-15
    )
