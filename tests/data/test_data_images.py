"""Image messages: every sensor_msgs/Image encoding doorbench reads and CompressedImage with
image_transport's format strings, against pixels the test builds (and hand formulas)."""

from __future__ import annotations

from pathlib import Path

import cv2
import numpy as np
import pytest
from data_recordings import make_frame

from doorbench.camera import OmniCamera
from doorbench.data import messages as m
from doorbench.data.images import image_pixels
from doorbench.data.reader import open_recording
from doorbench.data.topics import Topics
from doorbench.data.writer import RecordingWriter
from doorbench.errors import DoorbenchError

H, W = 6, 8


def bgr() -> np.ndarray:
    return np.random.default_rng(1).integers(0, 256, (H, W, 3), dtype=np.uint8)


def raw(data: np.ndarray, encoding: str, pad: int = 0, bigendian: bool = False) -> object:
    """An Image message of ``data`` (H x W x channels, any dtype) with ``pad`` bytes of
    padding after every row."""
    rows = data.reshape(data.shape[0], -1)
    if data.dtype == np.uint16:
        rows = rows.astype(">u2" if bigendian else "<u2")
    rows = rows.view(np.uint8).reshape(data.shape[0], -1)
    rows = np.hstack([rows, np.full((rows.shape[0], pad), 77, np.uint8)])
    msg = m.image_msg(0, rows.reshape(-1), encoding, data.shape[1], data.shape[0], rows.shape[1])
    msg.is_bigendian = int(bigendian)
    return msg


@pytest.mark.parametrize("pad", [0, 3])
def test_colour_and_mono_encodings(pad: int) -> None:
    image = bgr()
    assert np.array_equal(image_pixels(raw(image, "bgr8", pad)), image)
    assert np.array_equal(image_pixels(raw(image[:, :, ::-1], "rgb8", pad)), image)
    alpha = np.full((H, W, 1), 9, np.uint8)
    assert np.array_equal(image_pixels(raw(np.dstack([image, alpha]), "bgra8", pad)), image)
    rgba = np.dstack([image[:, :, ::-1], alpha])
    assert np.array_equal(image_pixels(raw(rgba, "rgba8", pad)), image)
    grey = image[:, :, 0]
    assert np.array_equal(image_pixels(raw(grey[:, :, None], "mono8", pad)), grey)


@pytest.mark.parametrize("bigendian", [False, True])
def test_mono16_full_range_linear(bigendian: bool) -> None:
    words = np.array([[0, 257, 65535, 32896, 128, 1000]], dtype=np.uint16).repeat(2, axis=0)
    out = image_pixels(raw(words[:, :, None], "mono16", pad=2, bigendian=bigendian))
    expected = np.round(words / 257.0).astype(np.uint8)  # 0->0, 65535->255
    assert np.array_equal(out, expected)
    assert out[0].tolist() == [0, 1, 255, 128, 0, 4]


@pytest.mark.parametrize(
    ("encoding", "layout"),
    [("bayer_rggb8", "RGGB"), ("bayer_bggr8", "BGGR"), ("bayer_gbrg8", "GBRG"),
     ("bayer_grbg8", "GRBG")],
)  # fmt: skip
def test_bayer_layouts_as_ros_names_them(encoding: str, layout: str) -> None:
    """A mosaic of one colour laid out as ROS names it (``rggb``: pixel (0,0) red, (0,1)
    green, (1,0) green, (1,1) blue) demosaics back to that colour."""
    colour = {"B": 10, "G": 100, "R": 200}
    mosaic = np.zeros((16, 16), np.uint8)
    for k, (dy, dx) in enumerate([(0, 0), (0, 1), (1, 0), (1, 1)]):
        mosaic[dy::2, dx::2] = colour[layout[k]]
    out = image_pixels(raw(mosaic[:, :, None], encoding, pad=1))
    assert out.shape == (16, 16, 3)
    assert out[4:12, 4:12].reshape(-1, 3).tolist() == [[10, 100, 200]] * 64


@pytest.mark.parametrize(("encoding", "order"), [("yuv422", "UYVY"), ("yuv422_yuy2", "YUYV")])
def test_yuv422_bt601(encoding: str, order: str) -> None:
    """Constant Y, U, V packed by hand; BGR by the BT.601 limited-range formula."""
    y, u, v = 100, 90, 160
    packed = np.zeros((4, 8, 2), np.uint8)
    values = {"Y": y, "U": u, "V": v}
    pairs = [(order[0], order[1]), (order[2], order[3])]  # per pixel: (chroma or Y, ...)
    for i, (first, second) in enumerate(pairs):
        packed[:, i::2, 0] = values[first]
        packed[:, i::2, 1] = values[second]
    out = image_pixels(raw(packed, encoding))
    c = 1.164 * (y - 16)
    expected = [c + 2.018 * (u - 128), c - 0.391 * (u - 128) - 0.813 * (v - 128),
                c + 1.596 * (v - 128)]  # fmt: skip
    assert np.abs(out.reshape(-1, 3) - np.array(expected)).max() <= 1.5


@pytest.mark.parametrize(
    ("fmt", "ext", "tolerance"),
    [("bgr8; jpeg compressed bgr8", ".jpg", 3), ("rgb8; png compressed bgr8", ".png", 0),
     ("jpeg", ".jpg", 3), ("png", ".png", 0)],
)  # fmt: skip
def test_compressed_formats(fmt: str, ext: str, tolerance: int) -> None:
    """Lossless formats give the pixels back; JPEG within ``tolerance`` grey levels on
    average (it subsamples colour)."""
    image = cv2.GaussianBlur(bgr().repeat(8, 0).repeat(8, 1), (9, 9), 3)  # smooth: JPEG-able
    data = cv2.imencode(ext, image, [cv2.IMWRITE_JPEG_QUALITY, 95] if ext == ".jpg" else [])[1]
    out = image_pixels(m.compressed_image_msg(0, data.tobytes(), fmt))
    assert out.shape == image.shape
    assert np.abs(out.astype(int) - image).mean() <= tolerance


def test_sixteen_bit_png_is_scaled_like_mono16() -> None:
    words = np.array([[0, 65535], [257, 32896]], dtype=np.uint16)
    data = cv2.imencode(".png", words)[1].tobytes()
    out = image_pixels(m.compressed_image_msg(0, data, "mono16; png compressed mono16"))
    assert out.tolist() == [[0, 255], [1, 128]]


@pytest.mark.parametrize(
    ("msg", "why"),
    [
        (m.compressed_image_msg(0, b"", "jpeg"), "jpeg image is empty"),
        (m.compressed_image_msg(0, b"\x89PNG garbage", "png"), "png image does not decode"),
        (m.compressed_image_msg(0, b"\x00" * 8, "16UC1; compressedDepth"), "depth image"),
        (m.image_msg(0, np.zeros(0, np.uint8), "mono8", 0, 0, 0), "mono8 raw image is empty"),
        (m.image_msg(0, np.zeros(10, np.uint8), "mono8", 4, 4, 4), "cut short"),
        (m.image_msg(0, np.zeros(16, np.uint8), "32FC1", 4, 1, 16), "doorbench reads mono8"),
    ],
)
def test_unusable_images_say_why(msg: object, why: str) -> None:
    assert why in image_pixels(msg)


def test_empty_and_bad_image_messages_are_skipped_named_frames(tmp_path: Path) -> None:
    """A zero-length or undecodable image is a skipped frame with its reason: no traceback."""
    path = tmp_path / "bad.mcap"
    with RecordingWriter(path, OmniCamera.fitted(64), {}, image_format="png") as w:
        w.write_image(100, make_frame(0).image)
        w.write_message(w.topics.image, "sensor_msgs/msg/CompressedImage", 200,
                        m.compressed_image_msg(200, b"", "jpeg"))  # fmt: skip
        w.write_message(w.topics.image, "sensor_msgs/msg/CompressedImage", 300,
                        m.compressed_image_msg(300, b"\xff\xd8 not a jpeg", "jpeg"))  # fmt: skip
        w.write_image(400, make_frame(1).image)
    rec = open_recording(path)
    assert [f.index for f in rec.frames()] == [0, 3]
    (one, two) = rec.skipped
    assert (one.index, two.index) == (1, 2)
    assert "log time 200 ns" in one.reason and "jpeg image is empty" in one.reason
    assert "jpeg image does not decode" in two.reason


def test_raw_image_topic_reads_like_compressed(
    tmp_path: Path, caplog: pytest.LogCaptureFixture
) -> None:
    """A recording whose only image topic is sensor_msgs/Image (another name) is read, with a
    one-line note saying which topic."""
    path = tmp_path / "raw.mcap"
    frames = [make_frame(i) for i in range(3)]
    with RecordingWriter(path, OmniCamera.fitted(64), {}) as w:
        for f in frames:
            img = f.image
            msg = m.image_msg(f.stamp_ns, img.reshape(-1), "bgr8", img.shape[1], img.shape[0],
                              img.shape[1] * 3)  # fmt: skip
            w.write_message("/camera/image_raw", "sensor_msgs/msg/Image", f.stamp_ns, msg)
            w.write("odom", f.stamp_ns, f.odom)
    rec = open_recording(path)
    assert "reading images from /camera/image_raw (the only image topic)" in caplog.text
    assert rec.topics.image == "/camera/image_raw"
    got = list(rec.frames())
    assert all(np.array_equal(a.image, b.image) for a, b in zip(got, frames, strict=True))


def test_several_image_topics_and_none_chosen_is_an_error_listing_them(tmp_path: Path) -> None:
    path = tmp_path / "two.mcap"
    f = make_frame(0)
    with RecordingWriter(path, OmniCamera.fitted(64), {}) as w:
        for topic in ("/left/image/compressed", "/right/image/compressed"):
            msg = m.compressed_image_msg(f.stamp_ns, w.encode_image(f.image), "jpeg")
            w.write_message(topic, "sensor_msgs/msg/CompressedImage", f.stamp_ns, msg)
    with pytest.raises(DoorbenchError, match="several image topics: /left/image/compressed, "
                       "/right/image/compressed. Choose one with --image-topic"):  # fmt: skip
        open_recording(path)
    chosen = open_recording(path, topics=Topics(image="/right/image/compressed"))
    assert len(list(chosen.frames())) == 1
