"""Makes the VTU files of this folder that test the readers' memory limits (Python 3, zlib),
from ../small-ascii.vtu: run from this folder, `python make-vtu-limits.py`.

- zlib-bomb.vtu: the field's compressed block (raw appended data) declares the 144 bytes its 18
  values need, but its 10 KB stream inflates to 10 MB of zeros.
- absurd-components.vtu: the points array declares 10⁹ components.
"""
import struct
import zlib

with open("../small-ascii.vtu") as f:
    small = f.read().rstrip()

field = '<DataArray type="Float64" Name="u" format="ascii">0.0 1.0 4.0 2.0 3.0 4.0 7.0 5.0 2.0 3.0 6.0 5.0 2.5 4.75 4.0 3.5 4.0 5.5</DataArray>'
assert field in small

stream = zlib.compress(bytes(10_000_000), 9)
want = 18 * 8
header = struct.pack("<4I", 1, want, want, len(stream))
bomb = small.replace(field, '<DataArray type="Float64" Name="u" format="appended" offset="0"/>')
bomb = bomb.replace('byte_order="LittleEndian"', 'byte_order="LittleEndian" compressor="vtkZLibDataCompressor"')
bomb = bomb.replace("</VTKFile>", '<AppendedData encoding="raw">\n_').encode()
with open("zlib-bomb.vtu", "wb") as out:
    out.write(bomb + header + stream + b"\n</AppendedData>\n</VTKFile>\n")

points = '<DataArray type="Float32" NumberOfComponents="3" format="ascii">'
assert points in small
with open("absurd-components.vtu", "w") as out:
    out.write(small.replace(points, points.replace('"3"', '"1000000000"')))
