"""A body with several joints, as Pinocchio's MJCF parser reads it, split into those joints.

Pinocchio's MJCF parser turns the joints of one body (dm_control's planar walkers:
rootx, rootz, rooty on the torso) into one `JointModelComposite` named
"Composite_<first joint>", whose sub-joints carry no names but sit consecutively in q
and v in the file's order. :func:`split` rebuilds the model with each sub-joint a joint
of its own, named as MuJoCo names the body's joints, chained by the composite's own
placements: the same kinematics and dynamics, the same q and v (the joints are added
in Pinocchio's order, the sub-joints in theirs), and every later step (joints matched by
name, RNEA by name, the body-by-body comparison) sees one-dof joints it can match.
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence

import pinocchio as pin

from validate.errors import ValidateError

PREFIX = "Composite_"
_COPIED = (
    "armature", "damping", "friction", "effortLimit", "velocityLimit",
    "lowerPositionLimit", "upperPositionLimit", "rotorInertia", "rotorGearRatio",
)  # fmt: skip


def has_composite(model: pin.Model) -> bool:
    """Whether any joint of the model is a JointModelComposite."""
    return any(j.shortname() == "JointModelComposite" for j in model.joints)


def name_unnamed(model: pin.Model, mujoco_names: Sequence[str | None]) -> None:
    """Names the joints MuJoCo leaves unnamed as MuJoCo's harness names them ("#j").

    Pinocchio's parser makes up names of its own for them ("a_free", "cJoint_0",
    "BisJoint_0"); both libraries take the file's joints in the same order (depth first,
    in the file's order), a composite taking its body's. The names are given only when
    every joint MuJoCo names sits at the same place in Pinocchio's reading: otherwise the
    readings differ, which the cross-check reports by name.

    Args:
        model: Pinocchio's model from its MJCF parser, before :func:`split`; renamed in place.
        mujoco_names: MuJoCo's joint names in its order, None for an unnamed joint.
    """
    renamed, j = {}, 0
    for i in range(1, model.njoints):
        joint, name = model.joints[i], str(model.names[i])
        composite = joint.shortname() == "JointModelComposite"
        count = joint.extract().njoints if composite else 1
        if j + count > len(mujoco_names):
            return
        first = mujoco_names[j]
        if first is None:
            renamed[i] = f"{PREFIX if composite else ''}#{j}"
        elif name != (PREFIX + first if composite else first):
            return
        j += count
    for i, name in renamed.items():
        model.names[i] = name


def split(model: pin.Model, body_joints: Mapping[str, tuple[str, ...]]) -> pin.Model:
    """The model with every composite joint replaced by its sub-joints, named.

    Args:
        model: Pinocchio's model, from its MJCF parser; not changed.
        body_joints: First joint's name -> the names of all the joints of its body, in
            the file's order (MuJoCo's), for each body with several joints.

    Raises:
        ValidateError: a composite whose first joint MuJoCo does not have as the first of
            a body's joints, or whose sub-joints MuJoCo counts otherwise (one line).
    """
    new = pin.Model()
    new.name = model.name
    new.gravity = model.gravity
    new_id = {0: 0}
    for i in range(1, model.njoints):
        joint, name = model.joints[i], str(model.names[i])
        parent, placement = new_id[int(model.parents[i])], model.jointPlacements[i]
        if joint.shortname() != "JointModelComposite":
            new_id[i] = new.addJoint(parent, joint, placement, name)
        else:
            composite = joint.extract()
            names = _names(name, composite.njoints, body_joints)
            jid = parent
            for k, (sub, at) in enumerate(
                zip(composite.joints, composite.jointPlacements, strict=True)
            ):
                # Sub-joint k is placed in the frame of the one before it (the first in
                # the composite's parent frame, at the composite's own placement).
                jid = new.addJoint(jid, sub, placement * at if k == 0 else at, names[k])
            new_id[i] = jid
        new.appendBodyToJoint(new_id[i], model.inertias[i], pin.SE3.Identity())
    for attr in _COPIED:
        setattr(new, attr, getattr(model, attr).copy())
    # Frames in the same order keep their indices (the universe's is 0 in both); each on
    # its joint's new index, a composite's on its last sub-joint: the composite's
    # output frame. Their inertias are already in the joints' (no appending).
    for frame in list(model.frames)[1:]:
        copy = pin.Frame(frame)
        copy.parentJoint = new_id[int(frame.parentJoint)]
        new.addFrame(copy, False)
    return new


def _names(name: str, count: int, body_joints: Mapping[str, tuple[str, ...]]) -> tuple[str, ...]:
    first = name.removeprefix(PREFIX)
    names = body_joints.get(first)
    if names is None:
        raise ValidateError(
            f"Pinocchio merges several joints into {name!r}, and MuJoCo has no body whose "
            f"first of several joints is {first!r}; give each joint of such a body a name"
        )
    if len(names) != count:
        raise ValidateError(
            f"Pinocchio reads {count} joints in the body of joint {first!r} ({name}), "
            f"MuJoCo {len(names)} ({', '.join(names)}); joints are matched by name and order"
        )
    return names
