"""Sensing with a commodity camera (Section III-C of the paper), for any task.

* :mod:`~compskill.sensing.camera` -- :class:`PinholeCamera`: a fixed camera's pose and
  intrinsics, projection, back-projection onto a known plane, pixel noise and quantisation;
* :mod:`~compskill.sensing.segments` -- :class:`Segment`: what a camera tracks, two end points
  of a capsule geom or of two sites;
* :mod:`~compskill.sensing.stream` -- :class:`SegmentCamera`: frames at the camera's rate with a
  random phase, delivered late, with lost detections where another geom hides a point
  (:class:`Frame`);
* :mod:`~compskill.sensing.tracking` -- :class:`SegmentTracker`: the frames through the
  dual-rate predictive filter (Eq. (11)-(13)) to an estimate of every end point, its velocity
  and variances at the control rate; :class:`HeldFrames`, the raw frames held, its baseline.

``docs/sensing.md`` describes the model, its defaults and what it leaves out.
"""

from compskill.sensing.camera import PinholeCamera
from compskill.sensing.segments import Segment
from compskill.sensing.stream import Frame, SegmentCamera
from compskill.sensing.tracking import HeldFrames, SegmentTracker

__all__ = ["Frame", "HeldFrames", "PinholeCamera", "Segment", "SegmentCamera", "SegmentTracker"]
