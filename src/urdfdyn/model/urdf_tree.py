"""The one walk of a URDF's kinematic tree: roots, parents, children and depth-first order.

Every part of urdfdyn that needs the tree's shape (the linter, the tree engine, the planar-arm
reader) builds a :class:`UrdfTree` from ``(joint name, parent link, child link)`` triples and reads
the answer, so they agree on what the root is, which links a loop cuts off and in which order
the joints come. Children are ordered by joint name, as urdfdom (and so Pinocchio) orders them;
the walk is iterative (no recursion limit on long chains).
"""

from __future__ import annotations

from collections.abc import Iterable
from dataclasses import dataclass, field

__all__ = ["Edge", "UrdfTree"]


@dataclass(frozen=True)
class Edge:
    """One joint seen as a tree edge.

    Attributes:
        joint: the joint name.
        parent: the parent link name.
        child: the child link name.
        index: position of the joint in the file (0-based), to keep file order where needed.
    """

    joint: str | None
    parent: str
    child: str
    index: int = 0


@dataclass
class UrdfTree:
    """The shape of a URDF's link/joint graph.

    Build it with :meth:`build`. Joints with no parent or child link are left out by the caller.

    Attributes:
        links: link names in file order.
        edges: the edges kept (a child's first parent joint wins), in file order.
        conflicts: ``(edge, first joint name)`` for every joint whose child already had a parent
            (a second parent: a URDF is a tree).
        roots: links without a parent joint, sorted by name.
        depth: per kept joint name, the depth of its parent link below a root (root: 0); joints
            not reached from a root are absent.
        order: the kept edges reached from the roots, depth first, children by joint name.
        reached: links reached from a root.
    """

    links: list[str]
    edges: list[Edge] = field(default_factory=list)
    conflicts: list[tuple[Edge, str]] = field(default_factory=list)
    roots: list[str] = field(default_factory=list)
    depth: dict[str | None, int] = field(default_factory=dict)
    order: list[Edge] = field(default_factory=list)
    reached: set[str] = field(default_factory=set)
    _children: dict[str, list[Edge]] | None = field(default=None, repr=False)

    @classmethod
    def build(cls, links: Iterable[str], joints: Iterable[tuple[str, str, str]]) -> "UrdfTree":
        """Walk the tree of ``links`` joined by ``joints``.

        Args:
            links: link names (duplicates are counted once).
            joints: ``(joint name, parent link, child link)`` per joint, in file order.

        Returns:
            The tree; nothing is raised, callers decide what a loop or a second root means.
        """
        names = list(dict.fromkeys(links))
        tree = cls(names)
        parent_joint: dict[str, str] = {}
        for index, (joint, parent, child) in enumerate(joints):
            edge = Edge(joint, parent, child, index)
            if child in parent_joint:
                tree.conflicts.append((edge, parent_joint[child]))
                continue
            parent_joint[child] = joint
            tree.edges.append(edge)
        tree.roots = sorted(n for n in names if n not in parent_joint)
        tree._walk()
        return tree

    def children(self, link: str) -> list[Edge]:
        """The kept joints whose parent is ``link``, by joint name."""
        return list(self._kids().get(link, ()))

    @property
    def root(self) -> str | None:
        """The first root by name, or ``None`` when every link is a child (a loop)."""
        return self.roots[0] if self.roots else None

    @property
    def unreachable(self) -> list[str]:
        """Links not reached from any root (cut off by a loop), sorted by name."""
        return sorted(n for n in self.links if n not in self.reached)

    def walk(self, start: str, seen: set[str] | None = None) -> list[tuple[Edge, int]]:
        """The joints below ``start``, depth first, children by joint name, each link once.

        Args:
            start: the link to start from.
            seen: links already reached (updated; a link in it is not entered again).

        Returns:
            ``(edge, depth)`` pairs; ``depth`` counts links between ``start`` and the edge's
            parent (0 for ``start``'s own joints).
        """
        kids = self._kids()
        seen = set() if seen is None else seen
        seen.add(start)
        out: list[tuple[Edge, int]] = []
        stack = [(e, 0) for e in reversed(kids.get(start, []))]
        while stack:
            edge, depth = stack.pop()
            if edge.child in seen:
                continue
            seen.add(edge.child)
            out.append((edge, depth))
            stack.extend((e, depth + 1) for e in reversed(kids.get(edge.child, [])))
        return out

    def subtree(self, link: str) -> list[str]:
        """``link`` and every link below it, depth first (each link once)."""
        return [link] + [edge.child for edge, _ in self.walk(link)]

    def _kids(self) -> dict[str, list[Edge]]:
        if self._children is None:
            self._children = {}
            for edge in sorted(self.edges, key=lambda e: (e.joint or "", e.index)):
                self._children.setdefault(edge.parent, []).append(edge)
        return self._children

    def _walk(self) -> None:
        for root in self.roots:
            for edge, depth in self.walk(root, self.reached):
                self.depth[edge.joint] = depth
                self.order.append(edge)
