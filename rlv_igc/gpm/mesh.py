"""The GPM mesh: segments of [-1, 1] and their numbers of LG points.

The time interval [t0, tf] maps to tau in [-1, 1] by
``t = t0 + (tau + 1) (tf - t0) / 2`` (Benson et al. 2006, eq. (6)). The
mesh splits [-1, 1] at ``breaks``; segment k holds ``degrees[k]`` LG
points. Node layout (shared by the transcription and the solution): each
segment contributes its start point and its LG points, then the final
point ``tau = 1`` closes the grid; break points are shared by neighbours.
"""

import numpy as np

from rlv_igc.errors import DimensionError
from rlv_igc.gpm.nodes import differentiation_matrix, lg_interpolation_matrix, lg_nodes

__all__ = ["Mesh"]


class Mesh:
    """Segments of [-1, 1] with an LG degree each.

    Parameters
    ----------
    breaks : array_like, shape (K + 1,)
        Strictly increasing, from -1 to 1.
    degrees : int or array_like of int, shape (K,)
        Number of LG points per segment (>= 1).

    Attributes
    ----------
    n_segments, n_points, n_lg : int
        Segments, grid points (all nodes incl. ends), LG points.
    tau : ndarray, shape (n_points,)
        Global tau of every node.
    is_lg : ndarray of bool, shape (n_points,)
        True at LG (collocation) points.
    start : ndarray of int, shape (K + 1,)
        Node index of each segment start; ``start[K]`` is the final node.

    Examples
    --------
    >>> m = Mesh.uniform(2, 3)
    >>> m.n_segments, m.n_points, m.n_lg
    (2, 9, 6)
    >>> m.start.tolist()
    [0, 4, 8]
    """

    def __init__(self, breaks, degrees):
        b = np.asarray(breaks, dtype=float).ravel()
        if b.size < 2 or not np.all(np.isfinite(b)):
            raise DimensionError(f"breaks must hold >= 2 finite values; found {b}")
        if abs(b[0] + 1.0) > 1e-12 or abs(b[-1] - 1.0) > 1e-12:
            raise ValueError(f"breaks must run from -1 to 1; found {b[0]} .. {b[-1]}")
        if np.any(np.diff(b) <= 0):
            raise ValueError(f"breaks must be strictly increasing; found {b}")
        b[0], b[-1] = -1.0, 1.0
        k = b.size - 1
        d = np.asarray(degrees)
        d = np.full(k, d) if d.ndim == 0 else d.ravel()
        if d.shape != (k,):
            raise DimensionError(f"degrees must have shape ({k},); found {d.shape}")
        # a float or bool degree is refused, not truncated
        if not np.issubdtype(d.dtype, np.integer) or np.any(d < 1):
            raise ValueError(f"degrees must be integers >= 1; found {d}")
        self.breaks = b
        self.degrees = d.astype(int)
        self.n_segments = k
        self.start = np.concatenate(([0], np.cumsum(self.degrees + 1)))
        self.n_points = int(self.start[-1]) + 1
        self.n_lg = int(self.degrees.sum())
        tau = np.empty(self.n_points)
        is_lg = np.zeros(self.n_points, dtype=bool)
        for s in range(k):
            loc, _ = lg_nodes(int(self.degrees[s]))
            i = self.start[s]
            tau[i] = b[s]
            tau[i + 1:i + 1 + self.degrees[s]] = self.to_global(s, loc)
            is_lg[i + 1:i + 1 + self.degrees[s]] = True
        tau[-1] = 1.0
        self.tau = tau
        self.is_lg = is_lg
        self._segments = [self._segment(s) for s in range(k)]

    @classmethod
    def uniform(cls, n_segments, degree):
        """Equal segments with the same degree.

        Examples
        --------
        >>> Mesh.uniform(4, 5).breaks.tolist()
        [-1.0, -0.5, 0.0, 0.5, 1.0]
        """
        if (isinstance(n_segments, bool) or not isinstance(n_segments, (int, np.integer))
                or n_segments < 1):
            raise ValueError(f"n_segments must be an int >= 1; found {n_segments!r}")
        return cls(np.linspace(-1.0, 1.0, int(n_segments) + 1), degree)

    def to_global(self, s, local):
        """Map local segment tau in [-1, 1] of segment ``s`` to global tau."""
        a, b = self.breaks[s], self.breaks[s + 1]
        return a + 0.5 * (np.asarray(local) + 1.0) * (b - a)

    def segment_data(self, s):
        """LG points, weights, D matrix and node indices of segment ``s``.

        Returns
        -------
        dict
            ``tau`` (local LG points), ``w`` (weights), ``D`` (N, N+1),
            ``nodes`` (indices of the N + 1 support nodes), ``end`` (index of
            the segment end node), ``half`` ((b - a) / 2, d tau_global /
            d tau_local), ``ends`` (control extrapolation matrix to the
            segment ends, (2, N)). Precomputed; treat as read-only.
        """
        return self._segments[s]

    def _segment(self, s):
        n = int(self.degrees[s])
        tau, w = lg_nodes(n)
        i = int(self.start[s])
        return {"tau": tau, "w": w, "D": differentiation_matrix(n),
                "nodes": np.arange(i, i + n + 1), "end": int(self.start[s + 1]),
                "half": 0.5 * (self.breaks[s + 1] - self.breaks[s]),
                "ends": lg_interpolation_matrix(n, "lg", [-1.0, 1.0])}

    def segment_of(self, tau):
        """Index of the segment holding each global tau (clipped to the mesh)."""
        k = np.searchsorted(self.breaks, np.asarray(tau, dtype=float), side="right") - 1
        return np.clip(k, 0, self.n_segments - 1)

    def same_as(self, other):
        """True if ``other`` is a mesh with the same breaks and degrees."""
        return (isinstance(other, Mesh) and other.n_segments == self.n_segments
                and np.array_equal(other.degrees, self.degrees)
                and np.allclose(other.breaks, self.breaks, rtol=0, atol=1e-14))

    def __repr__(self):
        return f"Mesh(n_segments={self.n_segments}, degrees={self.degrees.tolist()})"
