"""Image messages to the detector's pixels: an 8-bit grey or BGR array, or why not.

``sensor_msgs/msg/Image`` (raw) encodings, converted with OpenCV:

- ``mono8`` → grey; ``mono16`` → grey, scaled **full-range linear** to 8 bit
  (``round(v / 257)``: 0 → 0, 65535 → 255), the same for every frame so that contrast, and
  the detector's gradient thresholds, do not change with the scene;
- ``bgr8``, ``rgb8``, ``bgra8``, ``rgba8`` → BGR;
- ``bayer_rggb8``, ``bayer_bggr8``, ``bayer_gbrg8``, ``bayer_grbg8`` → BGR by OpenCV's
  demosaicing. OpenCV names a Bayer layout by the second row's second and third pixels, so
  ROS's ``bayer_rggb8`` is ``COLOR_BayerBG2BGR`` (as in cv_bridge), and so on;
- ``yuv422`` (ROS: UYVY byte order) and ``yuv422_yuy2`` (YUYV) → BGR, ITU-R BT.601 limited
  range (studio swing, Y 16-235), as OpenCV converts and UVC cameras send.

``is_bigendian`` is honoured for 16-bit data and ``step`` (bytes per row, rows may be
padded) for all. ``sensor_msgs/msg/CompressedImage``: anything ``cv2.imdecode`` reads (JPEG,
PNG, BMP, TIFF, WebP, ...); the ``format`` string may be image_transport's (``"bgr8; jpeg
compressed bgr8"``, ``"rgb8; png compressed bgr8"``: the pixels inside are stored in BGR
order, so OpenCV's decoded BGR is already right). A 16-bit PNG is scaled as ``mono16``.
``compressedDepth`` (depth images) is refused.
"""

from __future__ import annotations

from typing import Any

import cv2
import numpy as np

COLOUR = {
    "bgr8": None,
    "rgb8": cv2.COLOR_RGB2BGR,
    "bgra8": cv2.COLOR_BGRA2BGR,
    "rgba8": cv2.COLOR_RGBA2BGR,
}
BAYER = {
    "bayer_rggb8": cv2.COLOR_BayerBG2BGR,
    "bayer_bggr8": cv2.COLOR_BayerRG2BGR,
    "bayer_gbrg8": cv2.COLOR_BayerGR2BGR,
    "bayer_grbg8": cv2.COLOR_BayerGB2BGR,
}
YUV = {"yuv422": cv2.COLOR_YUV2BGR_UYVY, "yuv422_yuy2": cv2.COLOR_YUV2BGR_YUY2}
CHANNELS = {"mono8": 1, "mono16": 1, **dict.fromkeys(BAYER, 1), **dict.fromkeys(YUV, 2)}
CHANNELS.update({"bgr8": 3, "rgb8": 3, "bgra8": 4, "rgba8": 4})
ENCODINGS = tuple(CHANNELS)


def to_8bit(image: np.ndarray) -> np.ndarray:
    """Full-range linear 16 → 8 bit: ``round(v / 257)``."""
    return ((image.astype(np.uint32) * 255 + 32767) // 65535).astype(np.uint8)


def raw_image(msg: Any) -> np.ndarray | str:
    """Pixels of a ``sensor_msgs/msg/Image``, or why it cannot be used."""
    encoding = str(msg.encoding).lower()
    if encoding not in CHANNELS:
        return f"has encoding {msg.encoding!r}; doorbench reads {', '.join(ENCODINGS)}"
    height, width, step = int(msg.height), int(msg.width), int(msg.step)
    depth = 2 if encoding == "mono16" else 1
    row = width * CHANNELS[encoding] * depth
    data = np.asarray(msg.data, dtype=np.uint8)
    if height == 0 or width == 0 or data.size == 0:
        return "is empty (zero-length data)"
    if step < row or data.size < step * height:
        return (
            f"is cut short or inconsistent: {data.size} bytes for {height} rows of step {step} "
            f"({width} px of {row // width} bytes need step >= {row})"
        )
    rows = data[: step * height].reshape(height, step)[:, :row]
    if encoding == "mono16":
        words = np.ascontiguousarray(rows).view(">u2" if msg.is_bigendian else "<u2")
        return to_8bit(words.astype(np.uint16))
    pixels = np.ascontiguousarray(rows).reshape(height, width, CHANNELS[encoding])
    if encoding == "mono8":
        return pixels[:, :, 0]
    if encoding in BAYER:
        return cv2.cvtColor(pixels[:, :, 0], BAYER[encoding])
    if encoding in YUV:
        return cv2.cvtColor(pixels, YUV[encoding])
    code = COLOUR[encoding]
    return pixels if code is None else cv2.cvtColor(pixels, code)


def compressed_image(msg: Any) -> np.ndarray | str:
    """Pixels of a ``sensor_msgs/msg/CompressedImage``, or why it cannot be used."""
    fmt = str(msg.format)
    if "compresseddepth" in fmt.lower().replace(" ", ""):
        return f"is a depth image ({fmt!r}); doorbench reads camera images"
    data = np.asarray(msg.data, dtype=np.uint8)
    if data.size == 0:
        return "is empty (zero-length data)"
    try:
        image = cv2.imdecode(data, cv2.IMREAD_UNCHANGED)
    except cv2.error as exc:  # untrusted bytes
        return f"does not decode ({str(exc).strip()})"
    if image is None:
        return "does not decode"
    if image.dtype == np.uint16:
        image = to_8bit(image)
    if image.dtype != np.uint8:
        return f"decodes to {image.dtype}, not 8 or 16-bit"
    if image.ndim == 3 and image.shape[2] == 4:
        image = cv2.cvtColor(image, cv2.COLOR_BGRA2BGR)
    return image


def image_pixels(msg: Any) -> np.ndarray | str:
    """Grey or BGR uint8 pixels of an image message of either type, or a sentence saying
    why not (e.g. ``"png image does not decode"``)."""
    compressed = hasattr(msg, "format")
    pixels = compressed_image(msg) if compressed else raw_image(msg)
    if isinstance(pixels, str):
        kind = (msg.format or "compressed") if compressed else f"{msg.encoding or 'raw'} raw"
        return f"{kind} image {pixels}"
    return pixels
