"""U.S. Standard Atmosphere 1976, lower three layers (0 to 32 km geometric altitude).

Density and speed of sound against geometric altitude, for projectile drag (Eq. 6),
the Mach number of the lead's C_D table and tether drag (Eqs. 8-9). The compiled
kernel reads a fine table of these values (:func:`atmosphere_table`) by linear
interpolation; the closed form here is the reference it is tested against.
"""

from __future__ import annotations

import math

import numba
import numpy as np

EARTH_RADIUS_M = 6_356_766.0  #: effective Earth radius of the 1976 standard [m]
GAS_CONSTANT_J_KG_K = 287.05287  #: specific gas constant of dry air [J/(kg K)]
HEAT_CAPACITY_RATIO = 1.4  #: ratio of specific heats of air [-]
SEA_LEVEL_TEMPERATURE_K = 288.15  #: [K]
SEA_LEVEL_PRESSURE_PA = 101_325.0  #: [Pa]
G0_M_S2 = 9.80665  #: standard gravity [m/s^2]
MAX_ALTITUDE_M = 32_000.0  #: top of the layers implemented here (geometric) [m]
MIN_ALTITUDE_M = -1_000.0  #: lowest altitude tabulated [m]

# (base geopotential altitude [m], lapse rate [K/m]) of the layers.
_LAYERS = ((0.0, -0.0065), (11_000.0, 0.0), (20_000.0, 0.001))


def _layer_bases() -> list[tuple[float, float, float, float]]:
    """Base altitude, base temperature, base pressure and lapse rate of each layer."""
    bases = []
    t_base, p_base = SEA_LEVEL_TEMPERATURE_K, SEA_LEVEL_PRESSURE_PA
    for i, (h_base, lapse) in enumerate(_LAYERS):
        bases.append((h_base, t_base, p_base, lapse))
        if i + 1 < len(_LAYERS):
            dh = _LAYERS[i + 1][0] - h_base
            t_top = t_base + lapse * dh
            if lapse == 0.0:
                p_base = p_base * math.exp(-G0_M_S2 * dh / (GAS_CONSTANT_J_KG_K * t_base))
            else:
                p_base = p_base * (t_top / t_base) ** (-G0_M_S2 / (GAS_CONSTANT_J_KG_K * lapse))
            t_base = t_top
    return bases


_BASES = _layer_bases()


def standard_atmosphere(altitude_m: float | np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Air density and speed of sound at a geometric altitude.

    Parameters
    ----------
    altitude_m : float or array
        Geometric altitude above sea level [m], in [MIN_ALTITUDE_M, MAX_ALTITUDE_M].

    Returns
    -------
    density_kg_m3, speed_of_sound_m_s : arrays shaped like ``altitude_m``
        Density [kg/m^3] and speed of sound [m/s].
    """
    z = np.asarray(altitude_m, dtype=float)
    if np.any(~np.isfinite(z)) or np.any(z < MIN_ALTITUDE_M) or np.any(z > MAX_ALTITUDE_M):
        raise ValueError(
            f"altitude_m must lie in [{MIN_ALTITUDE_M}, {MAX_ALTITUDE_M}] m, got {altitude_m!r}"
        )
    h = EARTH_RADIUS_M * z / (EARTH_RADIUS_M + z)  # geopotential altitude [m]
    temperature = np.empty_like(h)
    pressure = np.empty_like(h)
    for i, (h_base, t_base, p_base, lapse) in enumerate(_BASES):
        upper = _BASES[i + 1][0] if i + 1 < len(_BASES) else np.inf
        mask = (h < upper) & ((h >= h_base) | (i == 0))
        dh = h[mask] - h_base
        t = t_base + lapse * dh
        temperature[mask] = t
        # Element by element with the C library's exp and pow: NumPy's vector kernels for
        # these differ by CPU (AVX-512 against AVX2) in the last bit, and a flight grows
        # that bit into its metrics, so a table built with them would not be CPU-independent.
        if lapse == 0.0:
            pressure[mask] = [p_base * math.exp(-G0_M_S2 * d / (GAS_CONSTANT_J_KG_K * t_base)) for d in dh.tolist()]
        else:
            exponent = -G0_M_S2 / (GAS_CONSTANT_J_KG_K * lapse)
            pressure[mask] = [p_base * math.pow(ratio, exponent) for ratio in (t / t_base).tolist()]
    density = pressure / (GAS_CONSTANT_J_KG_K * temperature)
    speed_of_sound = np.sqrt(HEAT_CAPACITY_RATIO * GAS_CONSTANT_J_KG_K * temperature)
    return density, speed_of_sound


def atmosphere_table(
    spacing_m: float = 5.0,
) -> tuple[float, float, np.ndarray, np.ndarray]:
    """Tabulate the standard atmosphere for the compiled kernel.

    Parameters
    ----------
    spacing_m : float
        Altitude spacing of the table [m]. Linear interpolation at 5 m spacing
        reproduces the closed form to better than 1e-7 relative.

    Returns
    -------
    altitude0_m, spacing_m, density_kg_m3, speed_of_sound_m_s
        First altitude [m], spacing [m] and the two tables on the uniform grid.
    """
    altitudes = np.arange(MIN_ALTITUDE_M, MAX_ALTITUDE_M + 0.5 * spacing_m, spacing_m)
    density, speed = standard_atmosphere(altitudes)
    return MIN_ALTITUDE_M, float(spacing_m), density, speed


@numba.njit(cache=True, inline="always")
def lookup(altitude_m: float, altitude0_m: float, spacing_m: float, table: np.ndarray) -> float:
    """Linear interpolation in a uniform altitude table, clamped at its ends."""
    u = (altitude_m - altitude0_m) / spacing_m
    n = table.shape[0]
    if u <= 0.0:
        return table[0]
    if u >= n - 1:
        return table[n - 1]
    i = int(u)
    f = u - i
    return table[i] + f * (table[i + 1] - table[i])
