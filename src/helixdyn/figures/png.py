"""PNG files of figures drawn with Agg, written without matplotlib's ``savefig``: the figure is drawn once on its
Agg canvas and its pixels go to the file as 8-bit RGB rows, each differenced from the row above (PNG filter
"Up") and deflated at a low zlib level. The same pixels as ``savefig(dpi=fig.dpi)`` (no transparency: the
figures are drawn on white), encoded in about a third of the CPU time of Pillow's encoder at its lowest level,
into a file of about the same size (a figure is mostly flat colour: most rows repeat the one above).
"""
from __future__ import annotations

import struct
import zlib

import numpy as np

#: zlib level of the image data (1: fastest; the filtered rows of a figure are mostly zeros)
COMPRESSION = 1


def _chunk(kind: bytes, data: bytes) -> bytes:
    return struct.pack(">I", len(data)) + kind + data + struct.pack(">I", zlib.crc32(kind + data))


def encode_png(rgb: np.ndarray, software: str = "helixdyn") -> bytes:
    """The PNG file of an image.

    Parameters
    ----------
    rgb : numpy.ndarray
        (height, width, 3) of uint8, or (height, width, 4) whose alpha is dropped.
    software : str
        The file's ``Software`` text.

    Returns
    -------
    bytes
    """
    if rgb.ndim != 3 or rgb.shape[2] not in (3, 4) or rgb.dtype != np.uint8:
        raise ValueError(f"rgb: an (height, width, 3 or 4) uint8 image, not {rgb.dtype} of shape {rgb.shape}")
    h, w = rgb.shape[:2]
    rows = np.ascontiguousarray(rgb[..., :3]).reshape(h, 3 * w)
    data = np.empty((h, 3 * w + 1), np.uint8)
    data[:, 0] = 2  # "Up": each byte less the one above it (modulo 256)
    data[0, 0] = 0  # the first row as it is
    data[0, 1:] = rows[0]
    np.subtract(rows[1:], rows[:-1], out=data[1:, 1:])
    return b"".join([b"\x89PNG\r\n\x1a\n",
                     _chunk(b"IHDR", struct.pack(">IIBBBBB", w, h, 8, 2, 0, 0, 0)),  # 8-bit RGB
                     _chunk(b"tEXt", b"Software\0" + software.encode("latin-1", "replace")),
                     _chunk(b"IDAT", zlib.compress(data.tobytes(), COMPRESSION)),
                     _chunk(b"IEND", b"")])


def save_png(fig, path, dpi: float) -> None:
    """Draw `fig` at `dpi` on an Agg canvas and write it to `path` as PNG (`encode_png`): the pixels of
    ``fig.savefig(path, dpi=dpi)`` for a figure on an opaque face colour, with ``savefig.facecolor`` the figure's
    own and no ``bbox_inches`` (helixdyn's style)."""
    import matplotlib
    from matplotlib.backends.backend_agg import FigureCanvasAgg

    own = fig.dpi
    canvas = fig.canvas if isinstance(fig.canvas, FigureCanvasAgg) else FigureCanvasAgg(fig)
    try:
        fig.set_dpi(dpi)
        canvas.draw()
        image = encode_png(np.asarray(canvas.buffer_rgba()), f"helixdyn (matplotlib {matplotlib.__version__})")
    finally:
        fig.set_dpi(own)
    with open(path, "wb") as f:
        f.write(image)
