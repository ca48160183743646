"""MuJoCo as an independent plant for the crate's controller.

:func:`load_urdf` turns a URDF into a ``mujoco.MjModel`` whose rigid-body dynamics are the
URDF's, as the crate's ``Robot`` reads them, and says what it changed to get there:

- ``<visual>`` and ``<collision>`` elements removed (their meshes are not needed and usually
  not found), and ``<mujoco><compiler discardvisual="true" inertiafromgeom="false"/></mujoco>``
  added under ``<robot>``;
- armature, damping and friction loss set to 0 on every degree of freedom (the crate's model
  has none; a URDF's ``<dynamics>`` would otherwise add them);
- joint position limits removed (``lower``/``upper``, and ``jnt_limited = 0``: the crate's
  plant has no joint-limit constraint) and contacts off (no geometry is left);
- the integrator set to RK4 with the given timestep (MuJoCo's default is Euler at 2 ms; the
  crate's sampled simulation is RK4 with the torque held over the control period);
- optionally a point-mass payload on a joint's child link, as the crate's ``[plant.payload]``
  (a fixed child link with that mass at the offset, inertia 1e-12 kg·m²).

Torques go into ``d.qfrc_applied`` (no actuators, no gear, no limits unless the caller clips).
``mujoco`` is imported lazily, so that ``ava_control`` works without it.
"""

from __future__ import annotations

import dataclasses
import pathlib
import xml.etree.ElementTree as ET
from typing import Optional, Sequence, Union

import numpy as np

__all__ = ["MujocoPlant", "load_urdf", "prepare_urdf"]


def prepare_urdf(urdf: str, payload: Optional[dict] = None) -> tuple[str, list[str]]:
    """The URDF text MuJoCo should load, and the list of changes made (in words).

    ``payload``: ``{"joint": name, "mass": kg, "offset": [x, y, z]}`` (metres, in the frame of
    the joint's child link), as a scenario's ``[plant.payload]``."""
    root = ET.fromstring(urdf)
    changes: list[str] = []
    removed = 0
    for link in root.iter("link"):
        for tag in ("visual", "collision"):
            for el in link.findall(tag):
                link.remove(el)
                removed += 1
    if removed:
        changes.append(f"removed {removed} <visual>/<collision> elements")
    for j in root.iter("joint"):
        for dyn in j.findall("dynamics"):
            nonzero = {k: v for k, v in dyn.attrib.items() if float(v) != 0.0}
            if nonzero:
                changes.append(f"joint {j.get('name')}: dropped <dynamics {nonzero}>")
            j.remove(dyn)
    limited = 0
    for j in root.iter("joint"):
        for lim in j.findall("limit"):
            for k in ("lower", "upper"):
                if k in lim.attrib:
                    del lim.attrib[k]
                    limited += 1
    if limited:
        changes.append("removed the joints' position limits (the crate's plant has none)")
    for old in root.findall("mujoco"):
        root.remove(old)
        changes.append("replaced an existing <mujoco> element")
    mj = ET.SubElement(root, "mujoco")
    ET.SubElement(mj, "compiler", discardvisual="true", inertiafromgeom="false",
                  fusestatic="true")
    changes.append('added <mujoco><compiler discardvisual="true" inertiafromgeom="false"/>')
    if payload is not None:
        joint = next((j for j in root.iter("joint") if j.get("name") == payload["joint"]), None)
        if joint is None:
            raise ValueError(f"payload joint {payload['joint']!r} is not in the URDF")
        child = joint.find("child").get("link")
        off = payload.get("offset", [0.0, 0.0, 0.0])
        link = ET.SubElement(root, "link", name="ava_payload")
        inertial = ET.SubElement(link, "inertial")
        ET.SubElement(inertial, "origin", xyz="0 0 0", rpy="0 0 0")
        ET.SubElement(inertial, "mass", value=repr(float(payload["mass"])))
        ET.SubElement(inertial, "inertia", ixx="1e-12", iyy="1e-12", izz="1e-12",
                      ixy="0", ixz="0", iyz="0")
        fixed = ET.SubElement(root, "joint", name="ava_payload_joint", type="fixed")
        ET.SubElement(fixed, "origin", xyz=" ".join(repr(float(x)) for x in off), rpy="0 0 0")
        ET.SubElement(fixed, "parent", link=child)
        ET.SubElement(fixed, "child", link="ava_payload")
        changes.append(f"added a {payload['mass']} kg point payload on {child} at {off}")
    return ET.tostring(root, encoding="unicode"), changes


@dataclasses.dataclass
class MujocoPlant:
    """A MuJoCo model and data of a URDF, with the permutation from the URDF's joint order
    (the crate's q) to MuJoCo's qpos/qvel (``perm[i]`` is the MuJoCo index of joint i)."""

    model: "object"
    data: "object"
    joint_names: list[str]
    perm: np.ndarray
    changes: list[str]

    @property
    def nv(self) -> int:
        return int(self.model.nv)

    def set_state(self, q, v) -> None:
        import mujoco

        self.data.qpos[self.perm] = q
        self.data.qvel[self.perm] = v
        self.data.qacc_warmstart[:] = 0
        mujoco.mj_forward(self.model, self.data)

    def state(self) -> tuple[np.ndarray, np.ndarray]:
        return self.data.qpos[self.perm].copy(), self.data.qvel[self.perm].copy()

    def mass_matrix(self, q) -> np.ndarray:
        """M(q) from ``mj_fullM`` (the crate's joint order)."""
        import mujoco

        self.set_state(q, np.zeros(self.nv))
        M = np.zeros((self.nv, self.nv))
        mujoco.mj_fullM(self.model, self.data, M)
        return M[np.ix_(self.perm, self.perm)]

    def bias(self, q, v) -> np.ndarray:
        """C(q, v) v + g(q): ``qfrc_bias`` (the crate's joint order)."""
        self.set_state(q, v)
        return self.data.qfrc_bias[self.perm].copy()

    def step(self, tau) -> None:
        """One ``mj_step`` (RK4 over the model's timestep) with ``tau`` applied throughout."""
        import mujoco

        self.data.qfrc_applied[self.perm] = tau
        mujoco.mj_step(self.model, self.data)


def load_urdf(
    urdf: Union[str, pathlib.Path],
    *,
    timestep: float = 1e-3,
    payload: Optional[dict] = None,
    joint_names: Optional[Sequence[str]] = None,
) -> MujocoPlant:
    """A :class:`MujocoPlant` of a URDF (a path, or the text itself), with the settings of the
    module docstring. ``joint_names`` (e.g. ``Robot.joint_names``) fixes the order of q; by
    default MuJoCo's own order."""
    import mujoco

    text = urdf
    if isinstance(urdf, pathlib.Path) or not str(urdf).lstrip().startswith("<"):
        text = pathlib.Path(urdf).read_text()
    prepared, changes = prepare_urdf(text, payload)
    m = mujoco.MjModel.from_xml_string(prepared)
    for name, arr in (("armature", m.dof_armature), ("damping", m.dof_damping),
                      ("frictionloss", m.dof_frictionloss)):
        if np.any(arr != 0):
            changes.append(f"set dof_{name} to 0 (was {arr.tolist()})")
        arr[:] = 0.0
    if np.any(m.jnt_limited):
        changes.append("switched joint limits off (jnt_limited = 0)")
    m.jnt_limited[:] = 0
    m.opt.disableflags |= mujoco.mjtDisableBit.mjDSBL_CONTACT
    m.opt.integrator = mujoco.mjtIntegrator.mjINT_RK4
    m.opt.timestep = timestep
    changes.append(f"integrator RK4, timestep {timestep} s")
    names = [m.joint(i).name for i in range(m.njnt)]
    order = list(joint_names) if joint_names is not None else names
    if sorted(order) != sorted(names):
        raise ValueError(f"joints differ: MuJoCo has {names}, expected {order}")
    perm = np.array([int(m.jnt_dofadr[names.index(n)]) for n in order])
    d = mujoco.MjData(m)
    return MujocoPlant(m, d, order, perm, changes)
