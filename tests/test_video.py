import numpy as np
import pytest

from compskill.video import VideoRecorder, frame_strip, write_video

imageio = pytest.importorskip("imageio.v2")


def _frames(n=6, h=24, w=32):
    rng = np.random.default_rng(0)
    return [rng.integers(0, 255, size=(h, w, 3), dtype=np.uint8) for _ in range(n)]


def test_gif_round_trip(tmp_path):
    frames = _frames()
    path = write_video(frames, tmp_path / "trial.gif", fps=10)
    back = imageio.mimread(path)
    assert len(back) == len(frames)
    assert back[0].shape[:2] == frames[0].shape[:2]


def test_mp4_pads_odd_sizes(tmp_path):
    pytest.importorskip("imageio_ffmpeg")
    frames = _frames(n=5, h=23, w=31)
    path = write_video(frames, tmp_path / "trial.mp4", fps=25)
    reader = imageio.get_reader(path)
    first = reader.get_data(0)
    n = sum(1 for _ in reader)
    reader.close()
    assert first.shape == (24, 32, 3)
    assert n == 5


def test_bad_inputs_are_named(tmp_path):
    with pytest.raises(ValueError, match="frames"):
        write_video([], tmp_path / "a.gif")
    with pytest.raises(ValueError, match=r"frames\[1\]"):
        write_video([np.zeros((4, 4, 3)), np.zeros((5, 4, 3))], tmp_path / "a.gif")
    with pytest.raises(ValueError, match="path"):
        write_video(_frames(), tmp_path / "a.avi")
    with pytest.raises(ValueError, match="fps"):
        write_video(_frames(), tmp_path / "a.gif", fps=0)


def test_frame_strip_tiles_in_rows():
    frames = _frames(n=5, h=4, w=6)
    strip = frame_strip(frames, columns=2)
    assert strip.shape == (12, 12, 3)
    np.testing.assert_array_equal(strip[4:8, 6:12], frames[3])
    assert (strip[8:12, 6:12] == 255).all()


class _FakeEnv:
    def __init__(self):
        self.calls = 0

    def render(self):
        self.calls += 1
        return np.full((4, 6, 3), self.calls, dtype=np.uint8)


def test_recorder_keeps_every_nth_frame(tmp_path):
    env = _FakeEnv()
    rec = VideoRecorder(fps=5, every=3)
    for _ in range(7):
        rec.capture(env)
    assert env.calls == 3 and len(rec.frames) == 3
    assert [int(f[0, 0, 0]) for f in rec.frames] == [1, 2, 3]
    assert rec.save(tmp_path / "x.gif").exists()


def test_recorder_rejects_envs_without_frames():
    class NoFrames:
        def render(self):
            return None

    with pytest.raises(ValueError, match="rgb_array"):
        VideoRecorder().capture(NoFrames())
