"""Read back the VTK XML files of ``vesicle export`` (binary data appended raw, UInt64 headers).

pyevtk, which writes them, has no reader; this follows the VTK file-format description: the XML
part names each DataArray with its type, component count and the offset of its block in the
``AppendedData`` section, which starts after a ``_``; each block is its byte count (UInt64)
followed by the values.
"""

from __future__ import annotations

import xml.etree.ElementTree as ET
from pathlib import Path

import numpy as np

_TYPES = {"Float64": "f8", "Float32": "f4", "Int64": "i8", "Int32": "i4", "UInt8": "u1"}


def read_vtk_xml(path) -> tuple[ET.Element, dict[str, np.ndarray]]:
    """Return (the root element, {DataArray name: values}) of an appended-raw VTK XML file.

    Values of arrays with several components come back as (n, components).
    """
    data = Path(path).read_bytes()
    marker = data.index(b"<AppendedData")
    root = ET.fromstring(data[:marker] + b"</VTKFile>")
    assert root.get("header_type") == "UInt64" and root.get("byte_order") == "LittleEndian"
    start = data.index(b"_", marker) + 1
    arrays = {}
    for array in root.iter("DataArray"):
        offset = start + int(array.get("offset"))
        size = int(np.frombuffer(data, "<u8", count=1, offset=offset)[0])
        dtype = np.dtype("<" + _TYPES[array.get("type")])
        values = np.frombuffer(data, dtype, count=size // dtype.itemsize, offset=offset + 8)
        components = int(array.get("NumberOfComponents", 1))
        arrays[array.get("Name")] = values.reshape(-1, components) if components > 1 else values
    return root, arrays
