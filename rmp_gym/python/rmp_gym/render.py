"""Pure-numpy software renderer of the Reaction Mass Pendulum (RMP).

Draws one RMP state as an ``uint8`` RGB frame of shape ``(height, width, 3)``, for
Gymnasium's ``render_mode="rgb_array"``. No plotting library is used per frame: the
shapes are rasterised straight into a numpy array, each inside its own bounding box,
with a depth buffer (and a back-to-front order, so anti-aliased edges blend well).

Geometry (Sanyal & Goswami, Sec. 3.2.1), in SI units and in the inertial frame {I},
whose third axis ``e3`` points *down*, along gravity:

* the ankle (CoP) is at the origin;
* the hip, which is the CoM, is at ``b = rho R_L e3``; upright means ``R_L e3 = -e3``;
* the leg is the segment from the ankle to the hip, drawn as a telescopic rod in a
  sleeve;
* the PMA assembly sits at the hip with attitude ``R_P = R_L R_PL``: three orthogonal
  tracks along ``R_P e_i`` (red, green, blue for i = 1, 2, 3) and the six proof masses,
  coloured like their tracks, at ``b +- s_i R_P e_i``.

The picture has "up" = ``-e3``. The ground is the plane through the ankle with normal
``e3``, drawn with a 0.1 m grid (heavier lines every 0.5 m) that fades with distance.
A dashed line marks the upright direction above the ankle, an arc at the ankle spans the
tilt from that line to the leg (coloured like the tilt bar), a light straight above the
scene casts soft shadows (so the shadow of the hip is the ground projection of the CoM),
and a small bar in the top-left corner shows the tilt from upright on a 0-90 degree
scale (ticks every 15 degrees; green, amber, red as it grows; a red border beyond 90).

The camera is a fixed perspective camera looking at the ankle from a raised oblique
viewpoint. Its focal length and centre are fitted once, at construction, so that a
hemisphere of radius ``fit_radius`` above the ankle (by default 0.66 m: a leg up to
0.5 m plus the 0.15 m tracks, in any direction, tilted up to 90 degrees) fills the frame.
The static background (sky, ground, grid, reference line, bar frame) is rendered once.
"""

from __future__ import annotations

from typing import Any

import numpy as np
from numpy.typing import NDArray

__all__ = ["CAMERAS", "RMPMultiViewRenderer", "RMPRenderer", "tilt_from_upright_deg"]

CAMERAS: dict[str, tuple[float, float, float]] = {
    "oblique": (-58.0, 22.0, 3.5),
    "front": (-90.0, 15.0, 3.5),
    "side": (0.0, 15.0, 3.5),
    "top": (-90.0, 89.0, 3.5),
}
"""Named views, ``(azimuth_deg, elevation_deg, distance)``: ``oblique`` (the default),
``front`` (looking along ``e2``: shows the tilt about ``e2``), ``side`` (along ``e1``:
the tilt about ``e1``) and ``top`` (from above: the direction of the tilt). A tilt in
the plane through the camera is foreshortened in any single view; ``front`` and
``side`` together show every tilt at full size, as :class:`RMPMultiViewRenderer` does."""

FloatArray = NDArray[np.float32]

# Inertial {I} (e3 down) -> drawing world (z up): a rotation by pi about e1.
_I_TO_WORLD = np.diag([1.0, -1.0, -1.0])

# Colours (RGB in 0..1).
_SKY_TOP = np.array([0.62, 0.73, 0.87])
_SKY_HORIZON = np.array([0.91, 0.93, 0.95])
_GROUND = np.array([0.84, 0.82, 0.77])
_GRID_MINOR = np.array([0.68, 0.67, 0.63])
_GRID_MAJOR = np.array([0.52, 0.51, 0.49])
_REFERENCE = np.array([0.25, 0.30, 0.40])
_AXIS_COLOURS = (
    np.array([0.86, 0.18, 0.16]),
    np.array([0.16, 0.66, 0.24]),
    np.array([0.18, 0.38, 0.92]),
)
_LEG_SLEEVE = np.array([0.45, 0.48, 0.54])
_LEG_ROD = np.array([0.78, 0.80, 0.84])
_JOINT = np.array([0.22, 0.23, 0.26])

# Light, in camera coordinates (x right, y up, z towards the viewer).
_LIGHT = np.array([-0.45, 0.70, 0.55])
_LIGHT /= np.linalg.norm(_LIGHT)
_HALF = _LIGHT + np.array([0.0, 0.0, 1.0])
_HALF /= np.linalg.norm(_HALF)
_AMBIENT = 0.38
_DIFFUSE = 0.62
_SPECULAR = 0.45

# Sizes of the drawn parts (m).
_LEG_ROD_RADIUS = 0.011
_LEG_SLEEVE_RADIUS = 0.018
_LEG_SLEEVE_LENGTH = 0.20
_ANKLE_RADIUS = 0.024
_HIP_RADIUS = 0.021
_TRACK_RADIUS = 0.0065
_MASS_RADIUS = 0.029
_TILT_ARC_RADIUS = 0.13


def tilt_from_upright_deg(r_l: NDArray[np.floating]) -> float:
    """Tilt of the leg from upright, ``arccos(-e3^T R_L e3)``, in degrees."""
    return float(np.degrees(np.arccos(np.clip(-float(r_l[2, 2]), -1.0, 1.0))))


def _tilt_colour(fraction: float) -> NDArray[np.float64]:
    """Green (0) -> amber (0.5) -> red (1) for a tilt fraction of 90 degrees."""
    green: NDArray[np.float64] = np.array([0.20, 0.72, 0.30])
    amber: NDArray[np.float64] = np.array([0.96, 0.70, 0.10])
    red: NDArray[np.float64] = np.array([0.88, 0.16, 0.14])
    f = float(np.clip(fraction, 0.0, 1.0))
    if f < 0.5:
        return green + (amber - green) * (f / 0.5)
    return amber + (red - amber) * ((f - 0.5) / 0.5)


# A 5 × 7 bitmap font for the overlay: digits, the signs of numbers and the letters the
# labels use. Each glyph is seven rows of five bits ("#" = ink).
_GLYPHS: dict[str, tuple[str, ...]] = {
    "0": (" ### ", "#   #", "#  ##", "# # #", "##  #", "#   #", " ### "),
    "1": ("  #  ", " ##  ", "  #  ", "  #  ", "  #  ", "  #  ", " ### "),
    "2": (" ### ", "#   #", "    #", "   # ", "  #  ", " #   ", "#####"),
    "3": ("#####", "   # ", "  #  ", "   # ", "    #", "#   #", " ### "),
    "4": ("   # ", "  ## ", " # # ", "#  # ", "#####", "   # ", "   # "),
    "5": ("#####", "#    ", "#### ", "    #", "    #", "#   #", " ### "),
    "6": ("  ## ", " #   ", "#    ", "#### ", "#   #", "#   #", " ### "),
    "7": ("#####", "    #", "   # ", "  #  ", " #   ", " #   ", " #   "),
    "8": (" ### ", "#   #", "#   #", " ### ", "#   #", "#   #", " ### "),
    "9": (" ### ", "#   #", "#   #", " ####", "    #", "   # ", " ##  "),
    ".": ("     ", "     ", "     ", "     ", "     ", " ##  ", " ##  "),
    "-": ("     ", "     ", "     ", "#####", "     ", "     ", "     "),
    "+": ("     ", "  #  ", "  #  ", "#####", "  #  ", "  #  ", "     "),
    "=": ("     ", "     ", "#####", "     ", "#####", "     ", "     "),
    " ": ("     ",) * 7,
    "°": (" ##  ", "#  # ", "#  # ", " ##  ", "     ", "     ", "     "),
    "e": ("     ", "     ", " ### ", "#   #", "#####", "#    ", " ### "),
    "i": ("  #  ", "     ", " ##  ", "  #  ", "  #  ", "  #  ", " ### "),
    "l": (" ##  ", "  #  ", "  #  ", "  #  ", "  #  ", "  #  ", " ### "),
    "n": ("     ", "     ", "# ## ", "##  #", "#   #", "#   #", "#   #"),
    "f": ("  ## ", " #  #", " #   ", "###  ", " #   ", " #   ", " #   "),
    "a": ("     ", "     ", " ### ", "    #", " ####", "#   #", " ####"),
    "s": ("     ", "     ", " ####", "#    ", " ### ", "    #", "#### "),
    "t": (" #   ", " #   ", "###  ", " #   ", " #   ", " #  #", "  ## "),
    "V": ("#   #", "#   #", "#   #", "#   #", "#   #", " # # ", "  #  "),
}
_GLYPH_BITS = {
    c: np.array([[ch == "#" for ch in row] for row in rows], dtype=np.float32)
    for c, rows in _GLYPHS.items()
}


def _format_value(x: float, digits: int = 3) -> str:
    """A number for the overlay, in the font's characters (``inf``/``nan`` spelt)."""
    if not np.isfinite(x):
        return "nan" if np.isnan(x) else ("-inf" if x < 0 else "inf")
    if x != 0.0 and not 1e-2 <= abs(x) < 1e4:
        return f"{x:.{digits - 1}e}"
    return f"{x:.{digits}g}" if abs(x) < 1.0 else f"{x:.{max(digits - 1, 0)}f}"


class _Overlay:
    """Text lines (time, tilt, V) drawn in a dark translucent box under the tilt bar,
    in the 5 × 7 font scaled by an integer factor to the frame size."""

    def __init__(self, width: int, height: int, top: int) -> None:
        self.scale = max(1, round(min(width, height) / 240))
        k = self.scale
        block = np.ones((k, k), dtype=np.float32)
        self.glyphs = {c: np.kron(g, block) for c, g in _GLYPH_BITS.items()}
        self.advance = 6 * k  # 5 columns and a space
        self.line = 9 * k  # 7 rows and 2 of leading
        self.x0 = max(round(12 * min(width, height) / 480), 2)
        self.y0 = top
        self.width, self.height = width, height

    def lines(self, tilt_deg: float, time_s: float | None, lyapunov: float | None) -> list[str]:
        out = []
        if time_s is not None:
            out.append(f"t = {time_s:.2f} s")
        out.append(f"tilt = {tilt_deg:.1f}°")
        if lyapunov is not None:
            out.append(f"V = {_format_value(lyapunov)}")
        return out

    def draw(self, canvas: FloatArray, lines: list[str]) -> None:
        k, adv = self.scale, self.advance
        n_chars = max(len(s) for s in lines)
        pad = 2 * k
        box_w = n_chars * adv - k + 2 * pad
        box_h = len(lines) * self.line - 2 * k + 2 * pad
        x0, y0 = self.x0, self.y0
        x1, y1 = min(x0 + box_w, self.width), min(y0 + box_h, self.height)
        if x1 <= x0 or y1 <= y0:
            return
        ink = np.zeros((box_h, box_w), dtype=np.float32)
        blank = self.glyphs[" "]
        for j, text in enumerate(lines):
            top = pad + j * self.line
            for i, ch in enumerate(text):
                g = self.glyphs.get(ch, blank)
                left = pad + i * adv
                ink[top : top + 7 * k, left : left + 5 * k] = g
        ink = ink[: y1 - y0, : x1 - x0]
        region = canvas[y0:y1, x0:x1]
        region *= np.float32(0.45)  # the translucent dark box
        region += ink[..., None] * (np.float32(255.0) - region)


class RMPRenderer:
    """Software renderer of RMP states as RGB frames.

    Parameters
    ----------
    width, height:
        Frame size in pixels.
    track_half_length:
        Half-length of each drawn PMA track (m).
    fit_radius:
        Radius (m) of the hemisphere above the ankle that the camera keeps in view.
    azimuth_deg, elevation_deg, distance:
        Camera direction (azimuth about the up axis from the inertial ``e1`` axis,
        elevation above the ground) and distance (m) from its target, a point 0.25 m
        above the ankle.
    show_tilt_bar:
        Draw the tilt indicator bar in the top-left corner.
    camera:
        A named view of :data:`CAMERAS` (overrides the three angles above).
    overlay:
        Write the tilt (degrees) and, when :meth:`render` is given them, the time (s)
        and Theorem 1's ``V`` on the frame, in white on a dark box under the tilt bar.
        The envs pass both (``render_options={"overlay": True}``).
    """

    def __init__(
        self,
        width: int = 480,
        height: int = 480,
        *,
        track_half_length: float = 0.15,
        fit_radius: float = 0.66,
        azimuth_deg: float = -58.0,
        elevation_deg: float = 22.0,
        distance: float = 3.5,
        show_tilt_bar: bool = True,
        camera: str | None = None,
        overlay: bool = False,
    ) -> None:
        if not isinstance(overlay, bool | np.bool_):
            raise TypeError(f"overlay: expected a bool, got {type(overlay).__name__}")
        if not isinstance(show_tilt_bar, bool | np.bool_):
            raise TypeError(f"show_tilt_bar: expected a bool, got {type(show_tilt_bar).__name__}")
        for name, v in (("width", width), ("height", height)):
            if isinstance(v, bool) or not isinstance(v, int | np.integer):
                raise TypeError(f"{name}: expected an int, got {type(v).__name__}")
        if width < 16 or height < 16:
            raise ValueError("width and height must be at least 16 pixels")
        if camera is not None:
            if camera not in CAMERAS:
                raise ValueError(f"camera: {camera!r} is not one of {list(CAMERAS)}")
            azimuth_deg, elevation_deg, distance = CAMERAS[camera]
        if not (np.isfinite(distance) and distance > fit_radius):
            raise ValueError(f"distance: must exceed fit_radius = {fit_radius} m, got {distance}")
        self.camera = camera
        self.width = int(width)
        self.height = int(height)
        self.track_half_length = float(track_half_length)
        self.show_tilt_bar = bool(show_tilt_bar)
        self._setup_camera(fit_radius, azimuth_deg, elevation_deg, distance)
        self._setup_ground_rays()
        self._setup_tilt_bar()
        self.overlay = bool(overlay)
        below_bar = self._bar_outer[3] + max(round(6 * min(self.width, self.height) / 480), 2)
        self._overlay = _Overlay(self.width, self.height, below_bar if show_tilt_bar else 4)
        self._xs = np.arange(self.width, dtype=np.float32)
        self._ys = np.arange(self.height, dtype=np.float32)
        self._background = self._make_background()
        self._canvas = np.empty((self.height, self.width, 3), dtype=np.float32)
        self._zbuf = np.empty((self.height, self.width), dtype=np.float32)

    # ------------------------------------------------------------------ camera
    def _setup_camera(
        self, fit_radius: float, azimuth_deg: float, elevation_deg: float, distance: float
    ) -> None:
        az = np.radians(azimuth_deg)
        el = np.radians(elevation_deg)
        target = np.array([0.0, 0.0, 0.25])
        view_dir = np.array([np.cos(el) * np.cos(az), np.cos(el) * np.sin(az), np.sin(el)])
        # Azimuth is measured from inertial e1 about "up"; world y is -e2.
        view_dir[1] = -view_dir[1]
        eye = target + distance * view_dir
        fwd = target - eye
        fwd /= np.linalg.norm(fwd)
        right = np.cross(fwd, np.array([0.0, 0.0, 1.0]))
        right /= np.linalg.norm(right)
        up = np.cross(right, fwd)
        self._eye = eye
        # Rows: camera x (right), y (up), z (forward, depth) in world coordinates.
        self._cam = np.stack([right, up, fwd])

        # Fit the hemisphere of radius fit_radius above the ankle into the frame.
        theta = np.linspace(0.0, 2.0 * np.pi, 97)
        pts = [np.zeros((1, 3))]
        for elev in np.linspace(0.0, np.pi / 2, 13):
            ring = np.stack(
                [
                    np.cos(elev) * np.cos(theta),
                    np.cos(elev) * np.sin(theta),
                    np.full_like(theta, np.sin(elev)),
                ],
                axis=1,
            )
            pts.append(fit_radius * ring)
        cam = (np.concatenate(pts) - eye) @ self._cam.T
        xr = cam[:, 0] / cam[:, 2]
        yr = cam[:, 1] / cam[:, 2]
        margin = 0.035 * min(self.width, self.height)
        f = min(
            (self.width - 2 * margin) / (xr.max() - xr.min()),
            (self.height - 2 * margin) / (yr.max() - yr.min()),
        )
        self._f = float(f)
        self._cx = (self.width - 1) / 2 - f * (xr.max() + xr.min()) / 2
        self._cy = (self.height - 1) / 2 + f * (yr.max() + yr.min()) / 2

    def _project(
        self, world: NDArray[np.float64]
    ) -> tuple[NDArray[np.float64], NDArray[np.float64], NDArray[np.float64]]:
        """Screen coordinates (u, v) and depth z of world points of shape (n, 3)."""
        cam = (world - self._eye) @ self._cam.T
        z = cam[:, 2]
        u = self._cx + self._f * cam[:, 0] / z
        v = self._cy - self._f * cam[:, 1] / z
        return u, v, z

    def _setup_ground_rays(self) -> None:
        """Per-pixel intersection of the viewing ray with the ground (world z = 0)."""
        u = np.arange(self.width, dtype=np.float64)[None, :]
        v = np.arange(self.height, dtype=np.float64)[:, None]
        xr = (u - self._cx) / self._f
        yr = -(v - self._cy) / self._f
        right, up, fwd = self._cam
        dirs = xr[..., None] * right + yr[..., None] * up + fwd
        dz = dirs[..., 2]
        with np.errstate(divide="ignore", invalid="ignore"):
            t = np.where(dz < -1e-9, -self._eye[2] / dz, np.inf)
        gx = self._eye[0] + t * dirs[..., 0]
        gy = self._eye[1] + t * dirs[..., 1]
        sky = ~np.isfinite(t)
        gx[sky] = 1e6
        gy[sky] = 1e6
        self._sky = sky
        self._ray_up = dirs[..., 2] / np.linalg.norm(dirs, axis=-1)
        self._ground_t = np.where(sky, 1e6, t)
        self._gx = gx.astype(np.float32)
        self._gy = gy.astype(np.float32)

    # -------------------------------------------------------------- background
    def _make_background(self) -> FloatArray:
        h, w = self.height, self.width
        img = np.empty((h, w, 3), dtype=np.float64)

        # Sky: gradient from the horizon up.
        s = np.clip(self._ray_up / 0.35, 0.0, 1.0)[..., None] ** 0.8
        sky_col = _SKY_HORIZON + (_SKY_TOP - _SKY_HORIZON) * s
        img[:] = sky_col

        # Ground with an anti-aliased grid that fades with distance from the ankle.
        gx = self._gx.astype(np.float64)
        gy = self._gy.astype(np.float64)
        ground = ~self._sky
        dgx = np.abs(np.gradient(gx, axis=1)) + np.abs(np.gradient(gx, axis=0))
        dgy = np.abs(np.gradient(gy, axis=1)) + np.abs(np.gradient(gy, axis=0))
        dgx = np.clip(dgx, 1e-6, 1.0)
        dgy = np.clip(dgy, 1e-6, 1.0)

        def line_cover(
            c: NDArray[np.float64], dc: NDArray[np.float64], spacing: float, half: float
        ) -> NDArray[np.float64]:
            dist = np.abs(c / spacing - np.round(c / spacing)) * spacing
            cover = np.clip((half + 0.5 * dc - dist) / dc, 0.0, 1.0)
            return np.minimum(cover, 2 * half / dc)

        minor = np.maximum(line_cover(gx, dgx, 0.1, 0.0012), line_cover(gy, dgy, 0.1, 0.0012))
        major = np.maximum(line_cover(gx, dgx, 0.5, 0.0025), line_cover(gy, dgy, 0.5, 0.0025))
        r = np.hypot(gx, gy)
        fade = np.clip((1.5 - r) / 0.7, 0.0, 1.0)
        # Grid lines thinner than a pixel fade out rather than alias.
        fine = np.clip(0.03 / np.maximum(dgx, dgy), 0.0, 1.0)
        minor = minor * fade * fine
        major = major * fade
        col = np.broadcast_to(_GROUND, img.shape).copy()
        # Gentle darkening towards the edge of the lit area.
        col *= (1.0 - 0.10 * np.clip(r / 2.0, 0.0, 1.0))[..., None]
        col += (_GRID_MINOR - col) * (0.55 * minor)[..., None]
        col += (_GRID_MAJOR - col) * (0.65 * major)[..., None]
        # Base plate under the ankle.
        plate = np.clip((0.055 - r) / np.maximum(dgx, dgy), 0.0, 1.0)
        col += (np.array([0.55, 0.56, 0.60]) - col) * (0.85 * plate)[..., None]
        ring = np.clip(1.0 - np.abs(r - 0.055) / np.maximum(dgx, dgy), 0.0, 1.0)
        col += (np.array([0.30, 0.31, 0.35]) - col) * (0.7 * ring)[..., None]
        # Haze towards the horizon.
        haze = 1.0 - np.exp(-((self._ground_t / 6.0) ** 2))
        col += (_SKY_HORIZON - col) * haze[..., None]
        img[ground] = col[ground]

        canvas = (img * 255.0).astype(np.float32)

        # Dashed upright reference line above the ankle.
        top = 0.62
        dash, gap = 0.030, 0.018
        z0 = 0.03
        while z0 < top:
            z1 = min(z0 + dash, top)
            pts = np.array([[0.0, 0.0, z0], [0.0, 0.0, z1]])
            u, v, z = self._project(pts)
            self._draw_capsule(
                canvas,
                None,
                (u[0], v[0], z[0]),
                (u[1], v[1], z[1]),
                (0.9, 0.9),
                0.0,
                _REFERENCE,
                shaded=False,
                opacity=0.6,
            )
            z0 = z1 + gap

        if self.show_tilt_bar:
            x0, y0, x1, y1 = self._bar_outer
            canvas[y0:y1, x0:x1] = 255.0 * np.array([0.25, 0.27, 0.30])
            bx0, by0, bx1, by1 = self._bar_inner
            canvas[by0:by1, bx0:bx1] = 255.0 * np.array([0.93, 0.93, 0.93])
        return canvas

    def _setup_tilt_bar(self) -> None:
        s = min(self.width, self.height) / 480.0
        x0, y0 = round(12 * s), round(12 * s)
        bw, bh = max(round(120 * s), 24), max(round(10 * s), 4)
        pad = max(round(2 * s), 1)
        self._bar_outer = (x0 - pad, y0 - pad, x0 + bw + pad, y0 + bh + pad)
        self._bar_inner = (x0, y0, x0 + bw, y0 + bh)

    def _draw_tilt_bar(self, canvas: FloatArray, tilt_deg: float) -> None:
        bx0, by0, bx1, by1 = self._bar_inner
        width = bx1 - bx0
        frac = tilt_deg / 90.0
        n = round(float(np.clip(frac, 0.0, 1.0)) * width)
        colour = 255.0 * _tilt_colour(frac)
        if n > 0:
            canvas[by0:by1, bx0 : bx0 + n] = colour
        # Ticks every 15 degrees.
        tick_h = max((by1 - by0) // 3, 1)
        for k in range(1, 6):
            x = bx0 + round(k * width / 6)
            canvas[by1 - tick_h : by1, x] = 255.0 * np.array([0.35, 0.35, 0.38])
        if frac > 1.0:
            x0, y0, x1, y1 = self._bar_outer
            red = 255.0 * np.array([0.80, 0.10, 0.10])
            canvas[y0:by0, x0:x1] = red
            canvas[by1:y1, x0:x1] = red
            canvas[y0:y1, x0:bx0] = red
            canvas[y0:y1, bx1:x1] = red

    # -------------------------------------------------------------- primitives
    def _bbox(
        self, us: tuple[float, ...], vs: tuple[float, ...], pad: float
    ) -> tuple[int, int, int, int] | None:
        x0 = max(int(np.floor(min(us) - pad)), 0)
        x1 = min(int(np.ceil(max(us) + pad)) + 1, self.width)
        y0 = max(int(np.floor(min(vs) - pad)), 0)
        y1 = min(int(np.ceil(max(vs) + pad)) + 1, self.height)
        if x0 >= x1 or y0 >= y1:
            return None
        return x0, y0, x1, y1

    def _draw_capsule(
        self,
        canvas: FloatArray,
        zbuf: FloatArray | None,
        a: tuple[float, float, float],
        b: tuple[float, float, float],
        radii_px: tuple[float, float],
        radius_world: float,
        colour: NDArray[np.float64],
        *,
        shaded: bool = True,
        opacity: float = 1.0,
    ) -> None:
        """Rasterise a shaded capsule (a sphere when ``a == b``) given in screen space.

        ``a`` and ``b`` are (u, v, depth) of the end centres, ``radii_px`` the screen
        radii there, ``radius_world`` the radius in metres (for the depth of the surface).
        """
        ua, va, za = a
        ub, vb, zb = b
        ra, rb = radii_px
        box = self._bbox((ua, ub), (va, vb), max(ra, rb) + 1.5)
        if box is None:
            return
        x0, y0, x1, y1 = box
        px = self._xs[x0:x1][None, :] - np.float32(ua)
        py = self._ys[y0:y1][:, None] - np.float32(va)
        abx = np.float32(ub - ua)
        aby = np.float32(vb - va)
        len2 = float(abx * abx + aby * aby)
        if len2 > 1e-6:
            t = (px * (abx / len2) + py * (aby / len2)).clip(0.0, 1.0)
            qx = px - t * abx
            qy = py - t * aby
            rs = np.float32(ra) + t * np.float32(rb - ra)
        else:
            t = None
            qx = np.broadcast_to(px, (y1 - y0, x1 - x0))
            qy = np.broadcast_to(py, (y1 - y0, x1 - x0))
            rs = np.full((y1 - y0, x1 - x0), ra, dtype=np.float32)
        d2 = qx * qx + qy * qy
        d = np.sqrt(d2)
        alpha = (rs + 0.5 - d).clip(0.0, 1.0)
        if opacity != 1.0:
            alpha *= np.float32(opacity)
        if not alpha.any():
            return
        region = canvas[y0:y1, x0:x1]
        col = (255.0 * np.asarray(colour, dtype=np.float32)).astype(np.float32)
        if shaded:
            inv = 1.0 / rs
            nx = qx * inv
            ny = -qy * inv
            nz = np.sqrt((1.0 - nx * nx - ny * ny).clip(0.0, 1.0))
            lx, ly, lz = (np.float32(c) for c in _LIGHT)
            hx, hy, hz = (np.float32(c) for c in _HALF)
            diff = (nx * lx + ny * ly + nz * lz).clip(0.0, None)
            spec = (nx * hx + ny * hy + nz * hz).clip(0.0, None)
            spec *= spec
            spec *= spec
            spec *= spec
            spec *= spec
            spec *= spec  # ** 32
            shade = np.float32(_AMBIENT) + np.float32(_DIFFUSE) * diff
            target = shade[..., None] * col + (np.float32(255.0 * _SPECULAR) * spec)[..., None]
            # A thin darker rim keeps overlapping parts apart.
            rim = (d - (rs - 1.3)).clip(0.0, 1.0)
            target *= (1.0 - 0.45 * rim)[..., None]
            np.minimum(target, 255.0, out=target)
        else:
            nz = None
            target = col
        if zbuf is not None:
            if t is None:
                depth = np.float32(za) - np.float32(radius_world) * nz
            else:
                zinv = np.float32(1.0 / za) + t * np.float32(1.0 / zb - 1.0 / za)
                depth = 1.0 / zinv
                if nz is not None:
                    depth = depth - np.float32(radius_world) * nz
            zreg = zbuf[y0:y1, x0:x1]
            visible = depth < zreg
            alpha = np.where(visible, alpha, np.float32(0.0))
            np.copyto(zreg, depth, where=visible & (alpha > 0.5))
        region += alpha[..., None] * (target - region)

    def _draw_shadows(
        self,
        canvas: FloatArray,
        segments: list[tuple[NDArray[np.float64], NDArray[np.float64], float]],
    ) -> None:
        """Soft shadows from a light straight above: ground-plane capsules.

        ``segments`` holds (A, B, radius) in world coordinates; each casts the capsule
        between the ground projections of A and B, blurred more the higher it is.
        """
        specs = []
        corners = []
        for a, b, radius in segments:
            height = 0.5 * (max(a[2], 0.0) + max(b[2], 0.0))
            soft = 0.006 + 0.04 * height
            reach = radius + soft
            specs.append((a[0], a[1], b[0], b[1], radius, soft))
            lo = np.minimum(a[:2], b[:2]) - reach
            hi = np.maximum(a[:2], b[:2]) + reach
            corners += [[lo[0], lo[1], 0], [lo[0], hi[1], 0], [hi[0], lo[1], 0], [hi[0], hi[1], 0]]
        u, v, _ = self._project(np.array(corners, dtype=np.float64))
        box = self._bbox(tuple(u), tuple(v), 1.0)
        if box is None:
            return
        x0, y0, x1, y1 = box
        gx = self._gx[y0:y1, x0:x1]
        gy = self._gy[y0:y1, x0:x1]
        shadow = np.zeros(gx.shape, dtype=np.float32)
        for ax, ay, bx, by, radius, soft in specs:
            px = gx - np.float32(ax)
            py = gy - np.float32(ay)
            abx, aby = np.float32(bx - ax), np.float32(by - ay)
            len2 = float(abx * abx + aby * aby)
            if len2 > 1e-10:
                t = (px * (abx / len2) + py * (aby / len2)).clip(0.0, 1.0)
                px = px - t * abx
                py = py - t * aby
            d = np.sqrt(px * px + py * py)
            s = ((np.float32(radius + soft) - d) * np.float32(0.5 / soft)).clip(0.0, 1.0)
            np.maximum(shadow, s, out=shadow)
        region = canvas[y0:y1, x0:x1]
        region *= (1.0 - 0.32 * shadow)[..., None]

    def _draw_tilt_arc(
        self, canvas: FloatArray, axis_w: NDArray[np.float64], tilt_deg: float
    ) -> None:
        """Arc at the ankle from the upright direction to the leg axis."""
        cos_t = float(np.clip(axis_w[2], -1.0, 1.0))
        theta = float(np.arccos(cos_t))
        if theta < np.radians(1.0):
            return
        w = axis_w - cos_t * np.array([0.0, 0.0, 1.0])
        w /= np.linalg.norm(w)
        n = max(2, int(np.ceil(theta / np.radians(6.0))) + 1)
        phi = np.linspace(0.0, theta, n)
        pts = _TILT_ARC_RADIUS * (
            np.cos(phi)[:, None] * np.array([0.0, 0.0, 1.0]) + np.sin(phi)[:, None] * w
        )
        u, v, z = self._project(pts)
        colour = 0.8 * _tilt_colour(tilt_deg / 90.0)
        for k in range(n - 1):
            self._draw_capsule(
                canvas,
                None,
                (u[k], v[k], z[k]),
                (u[k + 1], v[k + 1], z[k + 1]),
                (1.4, 1.4),
                0.0,
                colour,
                shaded=False,
                opacity=0.9,
            )

    # ------------------------------------------------------------------ render
    def render(
        self,
        rho: Any,
        r_l: NDArray[np.floating] | None = None,
        r_pl: NDArray[np.floating] | None = None,
        s: NDArray[np.floating] | None = None,
        tilt_deg: float | None = None,
        *,
        time_s: float | None = None,
        lyapunov: float | None = None,
    ) -> NDArray[np.uint8]:
        """Draw one state and return an ``uint8`` frame of shape ``(height, width, 3)``.

        ``render(state)`` takes a whole state: a :class:`rmp_gym.physics.State` or its
        flat 32 values (``env.unwrapped.state``); ``render(rho, r_l, r_pl, s)`` the parts
        that are drawn.

        Parameters
        ----------
        rho:
            Leg length (m), ankle to hip; or a whole state (then nothing else).
        r_l:
            ``R_L``, the rotation from the leg frame {L} to the inertial frame {I}.
        r_pl:
            ``R_PL``, the rotation from the PMA frame {P} to the leg frame {L}.
        s:
            Proof-mass positions ``(s1, s2, s3)`` (m) along the tracks, in {P}.
        tilt_deg:
            Tilt shown by the indicator bar (degrees); ``None`` computes the tilt from
            upright, ``arccos(-e3^T R_L e3)``, from ``r_l``.
        time_s, lyapunov:
            The time (s) and Theorem 1's ``V`` that the overlay writes (with
            ``overlay=True``; each line only when given).

        A state with a non-finite entry (a diverged simulation) gives the empty scene
        with a full, red-bordered tilt bar. The returned array is a new array each call.
        """
        if r_l is None:
            rho, r_l, r_pl, s = _parts(rho)
        elif r_pl is None or s is None:
            raise TypeError("render: pass a whole state, or rho, r_l, r_pl and s")
        r_l = np.asarray(r_l, dtype=np.float64).reshape(3, 3)
        r_pl = np.asarray(r_pl, dtype=np.float64).reshape(3, 3)
        s = np.asarray(s, dtype=np.float64).reshape(3)
        rho = float(rho)
        finite = bool(np.isfinite(rho) and np.isfinite(r_l).all() and np.isfinite(s).all())
        finite = finite and bool(np.isfinite(r_pl).all())
        if not finite:
            # A diverged state: show the empty scene (and a full, red-bordered bar).
            np.copyto(self._canvas, self._background)
            if self.show_tilt_bar:
                self._draw_tilt_bar(self._canvas, 180.0)
            if self.overlay:
                lines = self._overlay.lines(float("nan"), time_s, lyapunov)
                self._overlay.draw(self._canvas, lines)
            return self._canvas.astype(np.uint8)
        if tilt_deg is None or not np.isfinite(tilt_deg):
            tilt_deg = tilt_from_upright_deg(r_l)

        # World (z up) positions of everything.
        axis_w = _I_TO_WORLD @ r_l[:, 2]
        hip = rho * axis_w
        r_p_w = _I_TO_WORLD @ (r_l @ r_pl)  # columns: track directions in world
        half = self.track_half_length
        sleeve_len = min(_LEG_SLEEVE_LENGTH, 0.6 * max(rho, 0.0))
        points = [np.zeros(3), hip, sleeve_len * axis_w]
        for i in range(3):
            points.append(hip + half * r_p_w[:, i])
            points.append(hip - half * r_p_w[:, i])
        for i in range(3):
            points.append(hip + s[i] * r_p_w[:, i])
            points.append(hip - s[i] * r_p_w[:, i])
        pts = np.array(points)
        u, v, z = self._project(pts)
        f = self._f
        ok = z > 1e-3

        canvas = self._canvas
        np.copyto(canvas, self._background)
        zbuf = self._zbuf
        zbuf.fill(np.inf)

        # Shadows on the ground (drawn before the bodies, onto the background).
        shadow_segments: list[tuple[NDArray[np.float64], NDArray[np.float64], float]] = [
            (pts[0], pts[1], _LEG_ROD_RADIUS),
            (pts[0], pts[2], _LEG_SLEEVE_RADIUS),
            (pts[1], pts[1], _HIP_RADIUS),
        ]
        for i in range(3):
            shadow_segments.append((pts[3 + 2 * i], pts[4 + 2 * i], _TRACK_RADIUS))
        for k in range(9, 15):
            shadow_segments.append((pts[k], pts[k], _MASS_RADIUS))
        self._draw_shadows(canvas, shadow_segments)
        self._draw_tilt_arc(canvas, axis_w, float(tilt_deg))

        # Primitives: (sort depth, index a, index b, world radius, colour).
        prims: list[tuple[float, int, int, float, NDArray[np.float64]]] = [
            (0.0, 0, 1, _LEG_ROD_RADIUS, _LEG_ROD),
            (0.0, 0, 2, _LEG_SLEEVE_RADIUS, _LEG_SLEEVE),
            (0.0, 0, 0, _ANKLE_RADIUS, _JOINT),
            (0.0, 1, 1, _HIP_RADIUS, _JOINT),
        ]
        for i in range(3):
            prims.append((0.0, 1, 3 + 2 * i, _TRACK_RADIUS, _AXIS_COLOURS[i]))
            prims.append((0.0, 1, 4 + 2 * i, _TRACK_RADIUS, _AXIS_COLOURS[i]))
        for i in range(3):
            lighter = 0.75 * _AXIS_COLOURS[i] + 0.25
            prims.append((0.0, 9 + 2 * i, 9 + 2 * i, _MASS_RADIUS, lighter))
            prims.append((0.0, 10 + 2 * i, 10 + 2 * i, _MASS_RADIUS, lighter))
        order = sorted(
            prims, key=lambda p: -0.5 * (z[p[1]] + z[p[2]]) + (1e-3 if p[1] == p[2] else 0.0)
        )
        for _, ia, ib, radius, colour in order:
            if not (ok[ia] and ok[ib]):
                continue
            self._draw_capsule(
                canvas,
                zbuf,
                (u[ia], v[ia], z[ia]),
                (u[ib], v[ib], z[ib]),
                (f * radius / z[ia], f * radius / z[ib]),
                radius,
                colour,
            )

        if self.show_tilt_bar:
            self._draw_tilt_bar(canvas, float(tilt_deg))
        if self.overlay:
            self._overlay.draw(canvas, self._overlay.lines(float(tilt_deg), time_s, lyapunov))
        return canvas.astype(np.uint8)


def _parts(
    state: Any,
) -> tuple[float, NDArray[np.float64], NDArray[np.float64], NDArray[np.float64]]:
    """``(rho, R_L, R_PL, s)`` of a ``physics.State`` or a flat 32-value state."""
    if hasattr(state, "to_array"):
        state = state.to_array()
    x = np.asarray(state, dtype=np.float64)
    if x.shape != (32,):
        raise ValueError(f"state: expected a physics.State or 32 values, got shape {x.shape}")
    # The core's layout, imported here: the module itself loads without the package.
    from rmp_gym._rmp_gym import STATE_SLICES as sl

    rho, r_l, r_pl = float(x[sl["rho"]][0]), x[sl["r_l"]].reshape(3, 3), x[sl["r_pl"]].reshape(3, 3)
    return rho, r_l, r_pl, x[sl["s"]]


class RMPMultiViewRenderer:
    """Several named views of one state side by side, in one ``(height, width, 3)``
    frame (each view ``width // len(views)`` wide; the last takes the remainder), so
    that no tilt hides: the default ``("front", "side")`` shows the tilt about each
    horizontal axis at full size. ``render`` takes what :meth:`RMPRenderer.render`
    takes; ``overlay=True`` writes time, tilt and V on the first view."""

    def __init__(
        self,
        width: int = 960,
        height: int = 480,
        views: tuple[str, ...] = ("front", "side"),
        *,
        overlay: bool = False,
    ) -> None:
        if isinstance(views, str) or not isinstance(views, tuple | list):
            raise TypeError(f"views: expected a tuple of view names, got {views!r}")
        if not views:
            raise ValueError("views: expected at least one named view")
        n = len(views)
        widths = [width // n] * (n - 1) + [width - (width // n) * (n - 1)]
        self.width, self.height, self.views = width, height, tuple(views)
        self.overlay = bool(overlay)
        self._renderers = [
            RMPRenderer(w, height, camera=v, show_tilt_bar=(i == 0), overlay=overlay and i == 0)
            for i, (w, v) in enumerate(zip(widths, views, strict=True))
        ]

    def render(self, *args: Any, **kwargs: Any) -> NDArray[np.uint8]:
        frames = [r.render(*args, **kwargs) for r in self._renderers]
        return np.concatenate(frames, axis=1)
