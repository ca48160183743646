"""Serial chains of N revolute joints, for timing the control step on robots other than the
shipped arms (docs/performance.md, "Fewer joints than a chunk").

    python3 benches/data/chain_urdf.py 1 3 4 5 6 7 8   # writes benches/data/chainN.urdf

Each link has its own mass, first moment and a full (non-diagonal) inertia; the axes cycle
through z, y, y, x, y, z, y and each joint frame is offset and rolled, so that no transform is
the identity. The numbers are arbitrary but fixed: the files are checked in.
"""
import os
import sys

AXES = ["0 0 1", "0 1 0", "0 1 0", "1 0 0", "0 1 0", "0 0 1", "0 1 0"]


def chain(n):
    out = ['<?xml version="1.0"?>', f'<robot name="chain{n}">', '<link name="base"/>']
    for i in range(n):
        out.append(
            f'<link name="l{i}"><inertial><origin xyz="0.01 0.02 {0.1 + 0.01 * i:g}" rpy="0 0 0"/>'
            f'<mass value="{1.5 - 0.1 * i:g}"/><inertia ixx="{0.02 + 0.001 * i:g}" ixy="0.001" '
            f'ixz="0.0005" iyy="{0.018 + 0.001 * i:g}" iyz="0.0002" izz="{0.01 + 0.001 * i:g}"/>'
            '</inertial></link>'
        )
        parent = "base" if i == 0 else f"l{i - 1}"
        out.append(
            f'<joint name="j{i}" type="revolute"><parent link="{parent}"/><child link="l{i}"/>'
            f'<origin xyz="0.0 0.05 {0.2 if i else 0.1:g}" rpy="{0.1 * i:g} 0 0"/>'
            f'<axis xyz="{AXES[i % len(AXES)]}"/>'
            '<limit lower="-3" upper="3" effort="100" velocity="5"/></joint>'
        )
    out.append("</robot>")
    return "\n".join(out) + "\n"


if __name__ == "__main__":
    here = os.path.dirname(os.path.abspath(__file__))
    for arg in sys.argv[1:]:
        with open(os.path.join(here, f"chain{int(arg)}.urdf"), "w") as f:
            f.write(chain(int(arg)))
