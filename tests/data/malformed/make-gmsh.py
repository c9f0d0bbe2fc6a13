"""Makes the malformed Gmsh files of this folder: a one-hexahedron .msh 4.1 with node data,
each broken one way. Run from this folder: `python3 make-gmsh.py` (no dependencies)."""

NODES = [(0, 0, 0), (1, 0, 0), (1, 1, 0), (0, 1, 0), (0, 0, 1), (1, 0, 1), (1, 1, 1), (0, 1, 1)]


def msh(elem_type=5, elem_nodes="1 2 3 4 5 6 7 8", values=None, data=True, fmt="4.1 0 8",
        extra=""):
    values = values or [str(i) for i in range(1, 9)]
    tags = "\n".join(str(i + 1) for i in range(8))
    coords = "\n".join(f"{x} {y} {z}" for x, y, z in NODES)
    text = f"$MeshFormat\n{fmt}\n$EndMeshFormat\n$Nodes\n1 8 1 8\n3 1 0 8\n{tags}\n{coords}\n$EndNodes\n"
    text += f"$Elements\n1 1 1 1\n3 1 {elem_type} 1\n1 {elem_nodes}\n$EndElements\n"
    if data:
        rows = "\n".join(f"{i + 1} {v}" for i, v in enumerate(values))
        text += f'$NodeData\n1\n"f"\n1\n0.0\n3\n0\n1\n{len(values)}\n{rows}\n$EndNodeData\n'
    return text + extra


files = {
    "gmsh-truncated.msh": msh()[:200],
    "gmsh-pyramid.msh": msh(elem_type=7, elem_nodes="1 2 3 4 5"),
    "gmsh-serendipity.msh": msh(elem_type=17, elem_nodes=" ".join(["1"] * 20)),
    "gmsh-node-count.msh": msh(elem_nodes="1 2 3 4 5 6 7"),
    "gmsh-missing-node.msh": msh(elem_nodes="1 2 3 4 5 6 7 9"),
    "gmsh-missing-value.msh": msh(values=[str(i) for i in range(1, 8)]),
    "gmsh-no-data.msh": msh(data=False),
    "gmsh-nan.msh": msh(values=["1", "2", "nan", "4", "5", "6", "7", "8"]),
    "gmsh-version.msh": msh(fmt="3.0 0 8"),
    "gmsh-binary.msh": msh(fmt="4.1 1 8"),
    "gmsh-missing-scheme.msh": msh(
        data=False,
        extra='$ElementNodeData\n2\n"g"\n"S"\n1\n0.0\n3\n0\n1\n1\n1 8 1 2 3 4 5 6 7 8\n$EndElementNodeData\n'),
    "gmsh-element-data.msh": msh(
        data=False, extra='$ElementData\n1\n"e"\n1\n0.0\n3\n0\n1\n1\n1 2.5\n$EndElementData\n'),
    "gmsh-absurd-count.msh": msh().replace("$Nodes\n1 8 1 8", "$Nodes\n1 800000000 1 8"),
    "gmsh-degenerate.msh": msh(elem_nodes="1 1 3 4 5 6 7 8"),
}
for name, text in files.items():
    with open(name, "w") as f:
        f.write(text)

# Binary 4.1, from Gmsh's own binary file: cut short, and a block count beyond the file.
with open("../gmsh/hex-o3.nodedata.bin.msh", "rb") as f:
    binary = f.read()
with open("gmsh-binary-truncated.msh", "wb") as f:
    f.write(binary[:3000])
at = binary.index(b"$Nodes\n") + len(b"$Nodes\n")
with open("gmsh-binary-absurd.msh", "wb") as f:
    f.write(binary[:at] + (1 << 40).to_bytes(8, "little") + binary[at + 8:])
