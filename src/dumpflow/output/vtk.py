"""VTK XML files (ParaView's own format) written with NumPy: a rectilinear grid with
cell data (``.vtr``) and a cloud of points with point data (``.vtu``).

The layout is VTK's "XML file formats" (VTK User's Guide, ch. 19; the same files
pyevtk writes): binary ``raw`` appended data after the XML header, each array
preceded by its size in bytes as a UInt64 (``header_type="UInt64"``), little-endian,
grid arrays with x varying fastest.  We write it ourselves rather than through pyevtk
because pyevtk packs every number through ``struct.pack`` one by one: in the 2D
hopper (51 frames of 2,700 cells, 700 beads, 38,000 markers) that was 3.9 s of a
15 s run; ``ndarray.tobytes`` writes the same bytes in ~0.1 s.
"""
from __future__ import annotations

from pathlib import Path

import numpy as np

from .files import write_atomic

_TYPES = {np.dtype(np.float64): "Float64", np.dtype(np.float32): "Float32", np.dtype(np.int64): "Int64",
          np.dtype(np.int32): "Int32", np.dtype(np.uint8): "UInt8"}


class _Appended:
    """The appended-data block and the XML DataArray lines that point into it."""

    def __init__(self):
        self.blocks: list[bytes] = []
        self.offset = 0

    def array(self, name: str, data: np.ndarray, components: int) -> str:
        data = np.asarray(data)
        if data.dtype == np.bool_:
            data = data.astype(np.int32)
        if data.dtype not in _TYPES:
            data = data.astype(np.float64)
        raw = np.ascontiguousarray(data).astype(data.dtype.newbyteorder("<"), copy=False)
        line = (f'<DataArray Name="{name}" NumberOfComponents="{components}" type="{_TYPES[data.dtype]}" '
                f'format="appended" offset="{self.offset}"/>')
        self.blocks += [np.uint64(raw.nbytes).astype("<u8").tobytes(), memoryview(raw).cast("B")]
        self.offset += 8 + raw.nbytes
        return line

    def document(self, kind: str, body: list[str], attrs: str = "") -> list:
        """The file as its pieces, the arrays' own buffers among them: written one after the other
        (``files.write_atomic``), not joined, the arrays are not copied under the interpreter's lock
        (in the files' thread that lock is the one the model's thread waits for after each kernel)."""
        head = ['<?xml version="1.0"?>',
                f'<VTKFile type="{kind}" version="1.0" byte_order="LittleEndian" header_type="UInt64">',
                f"<{kind}{attrs}>", *body, f"</{kind}>", '<AppendedData encoding="raw">', "_"]
        tail = "\n</AppendedData>\n</VTKFile>\n"
        return ["\n".join(head).encode(), *self.blocks, tail.encode()]


def _grid_order(a: np.ndarray) -> tuple[np.ndarray, int]:
    """A cell array (nx, ny, nz) or vector (nx, ny, nz, 3) in VTK's order (x fastest)."""
    a = np.asarray(a)
    if a.ndim == 4:
        return a.transpose(2, 1, 0, 3).reshape(-1, a.shape[3]), a.shape[3]
    return a.transpose(2, 1, 0).reshape(-1), 1


def write_vtr(path: str | Path, x, y, z, cell_data: dict) -> Path:
    """A rectilinear grid with faces x, y, z [m] and cell arrays (nx, ny, nz) or
    vectors (nx, ny, nz, 3), written atomically."""
    nx, ny, nz = len(x) - 1, len(y) - 1, len(z) - 1
    ext = f"0 {nx} 0 {ny} 0 {nz}"
    ap = _Appended()
    body = [f'<Piece Extent="{ext}">', "<CellData>"]
    for name, a in cell_data.items():
        flat, comp = _grid_order(a)
        if flat.shape[0] != nx * ny * nz:
            raise ValueError(f"cell array {name} has shape {np.shape(a)}, the grid {nx, ny, nz}")
        body.append(ap.array(name, flat, comp))
    body += ["</CellData>", "<Coordinates>"]
    body += [ap.array(n, np.asarray(c, np.float64), 1) for n, c in (("x", x), ("y", y), ("z", z))]
    body += ["</Coordinates>", "</Piece>"]
    return write_atomic(path, ap.document("RectilinearGrid", body, f' WholeExtent="{ext}"'))


def write_points_vtu(path: str | Path, points, point_data: dict) -> Path:
    """Points (n, 3) [m] as vertex cells with point arrays (n,) or (n, 3), written atomically."""
    pts = np.asarray(points, np.float64).reshape(-1, 3)
    n = len(pts)
    ap = _Appended()
    body = [f'<Piece NumberOfPoints="{n}" NumberOfCells="{n}">', "<Points>", ap.array("points", pts, 3),
            # Int32 cell arrays (as pyevtk): 38,000 markers a frame, Int64 would add 0.3 MB each
            "</Points>", "<Cells>", ap.array("connectivity", np.arange(n, dtype=np.int32), 1),
            ap.array("offsets", np.arange(1, n + 1, dtype=np.int32), 1),
            ap.array("types", np.ones(n, np.uint8), 1), "</Cells>", "<PointData>"]
    for name, a in point_data.items():
        a = np.asarray(a)
        if a.shape[0] != n:
            raise ValueError(f"point array {name} has {a.shape[0]} values for {n} points")
        body.append(ap.array(name, a, 1 if a.ndim == 1 else a.shape[1]))
    body += ["</PointData>", "</Piece>"]
    return write_atomic(path, ap.document("UnstructuredGrid", body))


def read_vtk(path: str | Path) -> dict:
    """The arrays of a file written here, by name (points as ``points``), for tests and tools."""
    import re
    raw = Path(path).read_bytes()
    start = raw.index(b'<AppendedData encoding="raw">')
    data = raw[raw.index(b"_", start) + 1:]
    out = {}
    for m in re.finditer(rb'<DataArray Name="(\w+)" NumberOfComponents="(\d+)" type="(\w+)" '
                         rb'format="appended" offset="(\d+)"/>', raw[:start]):
        name, comp, kind, off = m.group(1).decode(), int(m.group(2)), m.group(3).decode(), int(m.group(4))
        size = int(np.frombuffer(data[off:off + 8], "<u8")[0])
        dtype = {v: k for k, v in _TYPES.items()}[kind].newbyteorder("<")
        a = np.frombuffer(data[off + 8:off + 8 + size], dtype)
        out[name] = a.reshape(-1, comp) if comp > 1 else a
    return out
