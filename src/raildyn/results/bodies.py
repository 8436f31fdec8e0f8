"""The bodies of a topology model and their motion in each mode: what a drawing of the mode
shapes as bodies in plan and side view needs (``raildyn.plotting.modal``, the HTML report).

Every body's five degrees of freedom in a mode are ``b = T q`` (``model.reduction``,
:func:`raildyn.model.topology.eliminate`): lateral y and vertical z of its reference point [m],
roll φ, pitch χ, yaw ψ [rad], complex (amplitude and phase), zero where the body does not have
the degree of freedom. A body is drawn as a box centred on its reference point, as long, wide
and deep as twice the largest |x|, |y|, |z| of its markers; where its markers do not span a
direction the box takes a representative size (:data:`WHEEL_WIDTH_FACTOR`,
:data:`CARBODY_WIDTH`, :data:`DEFAULT_SIZE`). A point p = (p_x, p_y, p_z) of the box moves by
(``raildyn.model.topology``, small rotations)::

    d_x = χ p_z − ψ p_y,   d_y = y + ψ p_x − φ p_z,   d_z = z + φ p_y − χ p_x
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

__all__ = ["BodyShapes", "BODY_DOFS", "CARBODY_WIDTH", "DEFAULT_SIZE", "MOTION_SHARE",
           "MAX_DRAWN_ROTATION", "outline"]

#: Degrees of freedom of a body, the order of :attr:`BodyShapes.shapes` (as the topology's).
BODY_DOFS = ("y", "z", "roll", "pitch", "yaw")
#: Drawn width of a body whose markers all lie on its centre line [m]: carbodies (a
#: representative 2.9 m, the order of the UIC loading gauge's width)…
CARBODY_WIDTH = 2.9
#: … running gear: the distance of the contact points, 2 e0, times 1 (wheels at the rails).
WHEEL_WIDTH_FACTOR = 1.0
#: Drawn length, width or depth of a body whose markers do not span that direction [m].
DEFAULT_SIZE = 1.0
#: The largest displacement of any body's outline in a mode drawing, as a share of the widest
#: body's width (the exaggeration that makes small motions visible).
MOTION_SHARE = 0.5
#: The largest drawn pitch or yaw [rad] (about 11°).
MAX_DRAWN_ROTATION = 0.2


@dataclass(frozen=True)
class BodyShapes:
    """The bodies of a topology model and their complex motion in each mode.

    Attributes
    ----------
    names, kinds : tuple of str
        ``Body.name`` and ``Body.kind``.
    x, height : ndarray (n_bodies,)
        Reference point along the train from the rear and above the rail plane [m].
    length, width, depth : ndarray (n_bodies,)
        Sizes of the drawn box, centred on the reference point [m] (module docstring).
    shapes : ndarray of complex (n_bodies, 5, n_modes)
        y, z [m], roll, pitch, yaw [rad] of each body in each mode (b = T q, with the mode
        shapes q normalised as in the result: largest coordinate 1).
    """

    names: tuple[str, ...]
    kinds: tuple[str, ...]
    x: np.ndarray
    height: np.ndarray
    length: np.ndarray
    width: np.ndarray
    depth: np.ndarray
    shapes: np.ndarray

    @classmethod
    def from_model(cls, model, shapes: np.ndarray) -> "BodyShapes | None":
        """Every body of ``model.reduction``'s topology (None for a model without one)."""
        red = getattr(model, "reduction", None)
        if red is None:
            return None
        bodies = red.topology.bodies
        # b = T q for every body degree of freedom and mode in one product; held ones stay 0
        idx = np.array([[red.index.get((b.name, d), -1) for d in BODY_DOFS] for b in bodies])
        held = idx < 0
        rows = red.T[np.where(held, 0, idx).ravel()]       # sparse: a sparse product
        out = np.asarray(rows @ shapes).reshape(len(bodies), len(BODY_DOFS), shapes.shape[1])
        out[held] = 0.0
        sizes = [_sizes(b, red.semi_gauge) for b in bodies]
        length, width, depth = (np.array(v) for v in zip(*sizes))
        return cls(tuple(b.name for b in bodies), tuple(b.kind for b in bodies),
                   np.array([b.x for b in bodies], float),
                   np.array([b.height for b in bodies], float), length, width, depth, out)

    def to_dataset_vars(self) -> tuple[dict, dict]:
        """(data variables, coordinates) for the modal result's Dataset."""
        m = ("body",)
        data = {
            "body_kind": (m, np.array(self.kinds, dtype=str)),
            "body_x": (m, self.x, {"units": "m", "long_name": "reference point along the "
                                   "train from the rear"}),
            "body_height": (m, self.height, {"units": "m", "long_name": "reference point "
                                             "above the rail plane"}),
            "body_length": (m, self.length, {"units": "m"}),
            "body_width": (m, self.width, {"units": "m"}),
            "body_depth": (m, self.depth, {"units": "m"}),
        }
        attrs = {"units": "m (y, z), rad (roll, pitch, yaw)",
                 "long_name": "body degrees of freedom in the mode, b = T q"}
        data["body_shape_real"] = (("body", "body_dof", "mode"), self.shapes.real, attrs)
        data["body_shape_imag"] = (("body", "body_dof", "mode"), self.shapes.imag, attrs)
        return data, {"body": list(self.names), "body_dof": list(BODY_DOFS)}

    def scale(self, i: int) -> float:
        """Factor on mode ``i``'s motion for a drawing: the largest displacement of any corner
        of any body's box, in plan or side view, is MOTION_SHARE × the widest body's width
        [-] (the modulus over the period: the drawn motion never exceeds it), and no drawn
        pitch or yaw exceeds MAX_DRAWN_ROTATION (the small-rotation drawing stays a rigid
        box to the eye)."""
        y, z, _, chi, psi = (self.shapes[:, k, i] for k in range(5))
        hl, hw, hd = 0.5 * self.length, 0.5 * self.width, 0.5 * self.depth
        peak = max(np.max(np.abs(y) + np.abs(psi) * hl), np.max(np.abs(psi) * hw),
                   np.max(np.abs(z) + np.abs(chi) * hl), np.max(np.abs(chi) * hd))
        if peak <= 0:
            return 1.0
        turn = max(np.max(np.abs(chi)), np.max(np.abs(psi)))
        scale = MOTION_SHARE * float(self.width.max()) / peak
        return min(scale, MAX_DRAWN_ROTATION / turn) if turn > 0 else scale

    @classmethod
    def from_dataset(cls, ds) -> "BodyShapes | None":
        """Read back what :meth:`to_dataset_vars` wrote (None when the Dataset has no
        bodies)."""
        if "body_shape_real" not in ds:
            return None
        return cls(tuple(str(n) for n in ds["body"].values),
                   tuple(str(k) for k in ds["body_kind"].values), ds["body_x"].values,
                   ds["body_height"].values, ds["body_length"].values, ds["body_width"].values,
                   ds["body_depth"].values,
                   ds["body_shape_real"].values + 1j * ds["body_shape_imag"].values)


def _sizes(body, semi_gauge: float) -> tuple[float, float, float]:
    """Length, width, depth of a body's drawn box [m] (module docstring)."""
    # the markers' largest |x|, |y|, |z| (plain floats: a body has a handful of markers)
    half = [max((abs(float(getattr(m, a))) for m in body.markers), default=0.0)
            for a in ("x", "y", "z")]
    wheel = body.wheel_radius > 0.0
    length = 2 * half[0] if half[0] > 0 else (2 * body.wheel_radius if wheel else DEFAULT_SIZE)
    width = 2 * half[1] if half[1] > 0 else (
        2 * semi_gauge * WHEEL_WIDTH_FACTOR if wheel and semi_gauge > 0
        else CARBODY_WIDTH if body.station is None else DEFAULT_SIZE)
    depth = 2 * half[2] if half[2] > 0 else (2 * body.wheel_radius if wheel else DEFAULT_SIZE)
    return float(length), float(width), float(depth)


def outline(view: str, x: float, height: float, length: float, size: float,
            dof: np.ndarray, scale: float) -> tuple[np.ndarray, np.ndarray]:
    """Corners of a body's box displaced by ``scale`` × its motion ``dof`` (real, the five
    body degrees of freedom) in one view.

    Parameters
    ----------
    view : {"plan", "side"}
        Plan: (x, y) corners at p_z = 0; side: (x, z) corners at p_y = 0 [m].
    x, height : float
        Reference point along the train and above the rail [m].
    length, size : float
        Box length and width (plan) or depth (side) [m].
    dof : ndarray (5,)
        y, z [m], roll, pitch, yaw [rad].
    scale : float
        Factor on the motion (drawing exaggeration) [-].

    Returns
    -------
    (X, Y) : ndarray (4,), ndarray (4,)
        Along the train and lateral (plan) or vertical (side) coordinates [m] of the corners
        (−L/2, −s/2), (L/2, −s/2), (L/2, s/2), (−L/2, s/2).
    """
    # the roll moves no point of the plan (p_z = 0) or side (p_y = 0) outline
    y, z, _roll, chi, psi = scale * np.asarray(dof, float)
    px = np.array([-0.5, 0.5, 0.5, -0.5]) * length
    pq = np.array([-0.5, -0.5, 0.5, 0.5]) * size
    if view == "plan":              # p = (px, pq, 0)
        return x + px - psi * pq, pq + y + psi * px
    if view == "side":              # p = (px, 0, pq)
        return x + px + chi * pq, height + pq + z - chi * px
    raise ValueError(f"view must be 'plan' or 'side', got {view!r}")
