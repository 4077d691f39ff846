"""The frame a playback traces by default: ``tip``, else the end of the robot's first chain."""

from __future__ import annotations

import re

from ..errors import InvalidInput

__all__ = ["end_effector_frame", "EE_WORDS"]

EE_WORDS = frozenset({"tcp", "tool", "ee", "hand", "effector"})
"""Name parts (split at non-letters) that mark a link as the end effector: ``panda_hand_tcp``,
``tool0``, ``ee_link``, ``end_effector``."""


def end_effector_frame(model, ee_frame: str | None = None) -> int:
    """Index of the traced frame.

    ``ee_frame`` if given, else ``tip`` if the model has one, else a link at the end of the
    robot's first chain: from the root, follow the joints while each has exactly one child joint;
    the joint where the tree branches (a gripper's fingers) or ends is the end of the chain. Of
    the links rigidly attached to that joint, the last whose name has a part in
    :data:`EE_WORDS` (``tcp``, ``tool``, ``ee``, ``hand``, ``effector``), else the last link.
    The Panda traces ``panda_hand_tcp`` (its fingers branch after the wrist), the UR5 ``tool0``.

    Raises:
        InvalidInput: ``ee_frame`` is not a frame of the model (the message lists them).
    """
    names = [f.name for f in model.frames]
    if ee_frame is not None:
        if ee_frame not in names:
            raise InvalidInput(f"no frame {ee_frame!r} in {model.name}; frames: "
                               f"{', '.join(names)}")
        return names.index(ee_frame)
    if "tip" in names:
        return names.index("tip")
    children: dict[int, list[int]] = {}
    for j in range(1, model.njoints):
        children.setdefault(int(model.parents[j]), []).append(j)
    joint = 0
    while len(children.get(joint, [])) == 1:
        joint = children[joint][0]
    links = [i for i, f in enumerate(model.frames)
             if f.parentJoint == joint and "BODY" in str(f.type)]
    if not links:   # no link on that joint (a model without bodies): its last frame
        links = [i for i, f in enumerate(model.frames) if f.parentJoint == joint] or [0]
    named = [i for i in links
             if EE_WORDS.intersection(re.split(r"[^a-z]+", names[i].lower()))]
    return (named or links)[-1]
