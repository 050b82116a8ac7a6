"""Frames of a tether deployment for :meth:`tether_env.env.TetherReelEnv.render`.

:class:`EnvRenderer` draws one RGB frame per call from the env's state:

- left panel: the tether in the vertical plane, relative to the lead projectile
  (downrange offset against altitude offset [ft], equal aspect, fixed limits of about
  +-1.1 tether lengths so successive frames line up), the lead (munition) and the follower
  (sensor platform) as markers and the line through the nodes; the title gives the time;
- right panel: a strip chart of the line paid out [ft] (left axis, 0 to 1.05 tether
  lengths) and the tension at the reel exit [lbf] (right axis) against time since release [s].

With ``human=False`` the frame is drawn on a :class:`matplotlib.figure.Figure` with the
Agg canvas and never touches :mod:`matplotlib.pyplot`, so it works headless, in worker
processes and without changing matplotlib's global state. With ``human=True`` a pyplot
window is updated at every call (paused ``1 / fps`` s when the backend is interactive).

The figure, axes and artists are made once, on the first :meth:`EnvRenderer.draw`; later
calls only update their data. Off screen, the axes, ticks and labels are drawn only when an
axis limit changes (the time and tension axes grow in steps of 1, 1.5, 2, 3, 4, 5, 6, 8 times
a power of ten); other frames restore that background and draw just the moving artists
(blitting), several times cheaper than a full redraw.
"""

from __future__ import annotations

import io
import math
from typing import Any

import numpy as np
from matplotlib.artist import Artist
from matplotlib.axes import Axes
from matplotlib.backends.backend_agg import FigureCanvasAgg
from matplotlib.figure import Figure
from matplotlib.lines import Line2D
from numpy.typing import ArrayLike, NDArray

__all__ = ["EnvRenderer"]

#: How far the tether panel reaches either side of the lead, in tether lengths.
SHAPE_SPAN = 1.1
#: Top of the pay-out axis, in tether lengths.
PAYOUT_SPAN = 1.05
#: Mantissas of the steps in which the time and tension axes grow.
_NICE_STEPS = (1.0, 1.5, 2.0, 3.0, 4.0, 5.0, 6.0, 8.0, 10.0)


class EnvRenderer:
    """Draws the tether shape and a pay-out/tension strip chart as RGB frames.

    Parameters
    ----------
    human : bool
        Show the frames in a pyplot window (``True``) or draw them off screen on an Agg
        canvas (``False``).
    fps : int
        Frames per second of the human window: each :meth:`draw` pauses ``1 / fps`` [s].
    width_px, height_px : int
        Size of the frame [pixel] (``human=False``; a human window's frame follows the
        window's size and the screen's pixel ratio).
    dpi : float
        Resolution of the figure [pixel/inch]; sets the size of text and lines.

    Examples
    --------
    >>> r = EnvRenderer(human=False, fps=10)
    >>> frame = r.draw(
    ...     node_positions_ft=np.array([[0.0, 0.0, 0.0], [-50.0, 0.0, -80.0]]),
    ...     time_s=np.array([0.0, 0.1]),
    ...     payout_ft=np.array([0.0, 95.0]),
    ...     tension_lbf=np.array([0.0, 12.0]),
    ...     tether_length_ft=1000.0,
    ... )
    >>> frame.shape, frame.dtype
    ((400, 800, 3), dtype('uint8'))
    >>> r.close()
    """

    def __init__(
        self, human: bool = False, fps: int = 10, *, width_px: int = 800, height_px: int = 400, dpi: float = 100.0
    ) -> None:
        if not isinstance(human, bool):
            raise ValueError(f"human must be True or False, got {human!r}")
        if isinstance(fps, bool) or not isinstance(fps, int | float) or not 0 < fps <= 1000:
            raise ValueError(f"fps must be a number in (0, 1000], got {fps!r}")
        for name, value in (("width_px", width_px), ("height_px", height_px)):
            if isinstance(value, bool) or not isinstance(value, int) or not 100 <= value <= 8000:
                raise ValueError(f"{name} must be an integer in [100, 8000], got {value!r}")
        if not isinstance(dpi, int | float) or not 10.0 <= dpi <= 1000.0:
            raise ValueError(f"dpi must be a number in [10, 1000], got {dpi!r}")
        self.human = human
        self.fps = fps
        self.width_px = width_px
        self.height_px = height_px
        self.dpi = float(dpi)
        self._fig: Figure | None = None
        self._limits: tuple[float, ...] = ()
        self._background: Any = None
        self._moving: list[Artist] = []
        self._ax_shape: Axes
        self._ax_payout: Axes
        self._ax_tension: Axes
        self._line: Line2D
        self._lead: Line2D
        self._follower: Line2D
        self._payout: Line2D
        self._tension: Line2D

    # -- set-up ------------------------------------------------------------------------------
    def _build(self) -> Figure:
        """Make the figure, its axes and artists (once; :meth:`draw` updates their data)."""
        figsize = (self.width_px / self.dpi, self.height_px / self.dpi)
        if self.human:
            import matplotlib.pyplot as plt

            fig = plt.figure(figsize=figsize, dpi=self.dpi)
        else:
            fig = Figure(figsize=figsize, dpi=self.dpi)
            FigureCanvasAgg(fig)
        fig.subplots_adjust(left=0.09, right=0.92, bottom=0.14, top=0.88, wspace=0.3)
        grid = fig.add_gridspec(1, 2, width_ratios=(1.0, 1.25))
        small = 8.0

        ax = fig.add_subplot(grid[0, 0])
        ax.set_aspect("equal", adjustable="box")
        ax.set_xlabel("downrange offset from lead [ft]", fontsize=small)
        ax.set_ylabel("altitude offset from lead [ft]", fontsize=small)
        ax.tick_params(labelsize=small)
        ax.grid(True, linewidth=0.5, alpha=0.5)
        ax.axhline(0.0, color="0.6", linewidth=0.6, zorder=1)
        ax.axvline(0.0, color="0.6", linewidth=0.6, zorder=1)
        (self._line,) = ax.plot([], [], "-", color="0.15", linewidth=1.2, label="tether", zorder=2)
        (self._lead,) = ax.plot([0.0], [0.0], "o", color="tab:red", markersize=11, label="lead (munition)", zorder=4)
        (self._follower,) = ax.plot([], [], "s", color="tab:blue", markersize=7, label="follower (sensor)", zorder=3)
        ax.legend(loc="lower left", fontsize=6.5, framealpha=0.8)
        ax.set_title(" ", fontsize=9)
        self._ax_shape = ax

        ax_p = fig.add_subplot(grid[0, 1])
        ax_t = ax_p.twinx()
        (self._payout,) = ax_p.plot([], [], "-", color="tab:blue", linewidth=1.4)
        (self._tension,) = ax_t.plot([], [], "-", color="tab:red", linewidth=1.0)
        ax_p.set_xlabel("time since release [s]", fontsize=small)
        ax_p.set_ylabel("paid out [ft]", color="tab:blue", fontsize=small)
        ax_t.set_ylabel("reel tension [lbf]", color="tab:red", fontsize=small)
        ax_p.tick_params(labelsize=small)
        ax_p.tick_params(axis="y", colors="tab:blue")
        ax_t.tick_params(labelsize=small, colors="tab:red")
        ax_p.grid(True, linewidth=0.5, alpha=0.5)
        ax_p.set_title("pay-out and reel tension", fontsize=9)
        self._ax_payout, self._ax_tension = ax_p, ax_t

        # Blitting (off screen): these are left out of the background and drawn on it, in this
        # order, at every frame. Marked after the legend, which copies its handles' flags.
        self._moving = [self._line, self._follower, self._lead, ax.title, self._payout, self._tension]
        for artist in self._moving:
            artist.set_animated(not self.human)
        self._background = None
        self._limits = ()

        if self.human:
            import matplotlib.pyplot as plt

            if self._interactive(fig):
                plt.show(block=False)
        return fig

    def _set_limits(self, length_ft: float, t_hi: float, f_lo: float, f_hi: float) -> bool:
        """Set the axis limits [ft, s, lbf]; return whether any changed (the background is stale)."""
        limits = (length_ft, t_hi, f_lo, f_hi)
        if limits == self._limits:
            return False
        self._limits = limits
        span = SHAPE_SPAN * length_ft
        self._ax_shape.set_xlim(-span, span)
        self._ax_shape.set_ylim(-span, span)
        self._ax_payout.set_ylim(0.0, PAYOUT_SPAN * length_ft)
        self._ax_payout.set_xlim(0.0, t_hi)
        self._ax_tension.set_ylim(f_lo, f_hi)
        return True

    @staticmethod
    def _interactive(fig: Figure) -> bool:
        """Whether the figure's canvas belongs to an interactive (windowed) backend."""
        return getattr(type(fig.canvas), "required_interactive_framework", None) is not None

    # -- drawing -----------------------------------------------------------------------------
    def draw(
        self,
        node_positions_ft: ArrayLike,
        time_s: ArrayLike,
        payout_ft: ArrayLike,
        tension_lbf: ArrayLike,
        tether_length_ft: float = 1000.0,
    ) -> NDArray[np.uint8]:
        """Draw one frame and return it.

        Parameters
        ----------
        node_positions_ft : array_like, shape (n_nodes, 3)
            Node positions [ft] in the kernel frame (x downrange, y lateral, z down):
            node 0 is the lead, node -1 the follower, the rest are tether beads.
        time_s : array_like, shape (n,)
            Times since release [s] of the history so far (n >= 1).
        payout_ft : array_like, shape (n,)
            Line paid out [ft] at those times.
        tension_lbf : array_like, shape (n,)
            Tension at the reel exit [lbf] at those times.
        tether_length_ft : float
            Full length of the line [ft]; sets the axis limits.

        Returns
        -------
        numpy.ndarray, shape (height, width, 3), dtype uint8
            The RGB frame; the same shape at every call of one off-screen renderer.

        Raises
        ------
        ValueError
            If the shapes do not match or ``tether_length_ft`` is not a positive number.
        """
        pos = np.asarray(node_positions_ft, dtype=float)
        if pos.ndim != 2 or pos.shape[0] < 1 or pos.shape[1] != 3:
            raise ValueError(f"node_positions_ft must have shape (n_nodes, 3), got {pos.shape}")
        t = np.asarray(time_s, dtype=float).reshape(-1)
        s = np.asarray(payout_ft, dtype=float).reshape(-1)
        f = np.asarray(tension_lbf, dtype=float).reshape(-1)
        if t.size < 1 or s.size != t.size or f.size != t.size:
            raise ValueError(
                f"time_s, payout_ft and tension_lbf must be 1-D of one length >= 1, got {t.size}, {s.size}, {f.size}"
            )
        length = float(tether_length_ft)
        if not math.isfinite(length) or length <= 0.0:
            raise ValueError(f"tether_length_ft must be a positive number, got {tether_length_ft!r}")

        if self._fig is None:
            self._fig = self._build()
        fig = self._fig

        # Tether shape relative to the lead: downrange offset, altitude offset (altitude = -z).
        dx = pos[:, 0] - pos[0, 0]
        dh = -(pos[:, 2] - pos[0, 2])
        self._line.set_data(dx, dh)
        self._follower.set_data(dx[-1:], dh[-1:])
        self._ax_shape.set_title(
            f"t = {_finite_or(t[-1], 0.0):6.2f} s   paid out {_finite_or(s[-1], 0.0):5.0f} of {length:.0f} ft",
            fontsize=9,
        )

        # Strip chart: the time axis grows with the episode, the tension axis with its extremes.
        self._payout.set_data(t, s)
        self._tension.set_data(t, f)
        t_hi = _nice_ceil(max(1.0, 1.02 * _nan_max(t, 0.0)))
        f_hi = _nice_ceil(max(10.0, 1.1 * _nan_max(f, 0.0)))
        f_min = _nan_min(f, 0.0)
        f_lo = -_nice_ceil(-1.1 * f_min) if f_min < 0.0 else 0.0
        stale = self._set_limits(length, t_hi, f_lo, f_hi)

        if self.human:
            return self._show(fig)
        canvas = fig.canvas
        assert isinstance(canvas, FigureCanvasAgg)
        if stale or self._background is None:
            canvas.draw()  # axes, ticks, labels and legend; the moving artists are left out
            self._background = canvas.copy_from_bbox(fig.bbox)
        else:
            canvas.restore_region(self._background)
        for artist in self._moving:
            fig.draw_artist(artist)
        return np.asarray(canvas.buffer_rgba())[..., :3].copy()

    def _show(self, fig: Figure) -> NDArray[np.uint8]:
        """Redraw the pyplot window, pause ``1 / fps`` [s] and return the frame."""
        import matplotlib.pyplot as plt

        canvas: Any = fig.canvas
        agg = isinstance(canvas, FigureCanvasAgg)
        interactive = self._interactive(fig)
        if agg:
            canvas.draw()
        elif interactive:
            canvas.draw_idle()
        if interactive and plt.fignum_exists(fig.number):
            plt.figure(fig.number)  # make it the active figure: plt.pause runs that one's event loop
            plt.pause(1.0 / self.fps)
        if agg:
            return np.asarray(canvas.buffer_rgba())[..., :3].copy()
        # A canvas without an Agg buffer (a cairo or vector backend): print the figure as raw RGBA.
        buffer = io.BytesIO()
        fig.savefig(buffer, format="rgba", dpi=self.dpi)
        raw = np.frombuffer(buffer.getvalue(), dtype=np.uint8)
        height = round(fig.get_size_inches()[1] * self.dpi)
        return raw.reshape(height, -1, 4)[..., :3].copy()

    def close(self) -> None:
        """Close the figure (and its window in human mode); safe to call twice.

        A later :meth:`draw` makes a new figure.
        """
        fig, self._fig = self._fig, None
        self._background = None
        self._moving = []
        if fig is None:
            return
        if self.human:
            import matplotlib.pyplot as plt

            plt.close(fig)
        else:
            fig.clear()


def _nan_max(x: NDArray[np.float64], default: float) -> float:
    """Largest finite entry of ``x``, or ``default`` when it has none."""
    finite = x[np.isfinite(x)]
    return float(finite.max()) if finite.size else default


def _nan_min(x: NDArray[np.float64], default: float) -> float:
    """Smallest finite entry of ``x``, or ``default`` when it has none."""
    finite = x[np.isfinite(x)]
    return float(finite.min()) if finite.size else default


def _nice_ceil(x: float) -> float:
    """Smallest step of 1, 1.5, 2, 3, 4, 5, 6, 8 times a power of ten that is >= ``x`` (> 0)."""
    if not math.isfinite(x) or x <= 0.0:
        return 1.0
    decade = 10.0 ** math.floor(math.log10(x))
    for step in _NICE_STEPS:
        if step * decade >= x * (1.0 - 1e-12):
            return step * decade
    return 10.0 * decade


def _finite_or(value: float, default: float) -> float:
    """``value`` if it is finite, else ``default``."""
    return float(value) if math.isfinite(value) else default
