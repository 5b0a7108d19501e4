"""Regular (sinusoidal) wave excitation, eq. (16) of the paper, and wave facts."""
import math

G_STANDARD = 9.81  # m/s2, the gravity used by the paper's E_w
BREAKING_STEEPNESS = 1.0 / 7.0  # deep-water breaking limit of H/lambda (Michell)


def wave_energy_density(H, rho, g=G_STANDARD):
    """Energy per unit sea-surface area of a regular wave, E_w = rho g H^2 / 8 [J/m2]."""
    return rho * g * H * H / 8.0


def ramp(t, t_ramp):
    """Cosine start-up ramp from 0 to 1 over t_ramp [s]; 1 everywhere when t_ramp <= 0."""
    if t_ramp <= 0.0 or t >= t_ramp:
        return 1.0
    if t <= 0.0:
        return 0.0
    return 0.5 * (1.0 - math.cos(math.pi * t / t_ramp))


def wave_force(t, amplitude, T, phase=0.0, t_ramp=0.0):
    """Wave force F(t) = amplitude * ramp(t) * sin(2 pi t / T + phase) [N]."""
    return amplitude * ramp(t, t_ramp) * math.sin(2.0 * math.pi * t / T + phase)


def surface_elevation(t, H, T, phase=0.0, t_ramp=0.0):
    """Free-surface elevation at the buoy, eta = H/2 * ramp * sin(...) [m]."""
    return 0.5 * H * ramp(t, t_ramp) * math.sin(2.0 * math.pi * t / T + phase)


def deep_water_wavelength(T, g=G_STANDARD):
    """Deep-water wavelength lambda = g T^2 / (2 pi) [m]."""
    return g * T * T / (2.0 * math.pi)


def steepness(H, T, g=G_STANDARD):
    """Wave steepness H / lambda [-] (deep water)."""
    return H / deep_water_wavelength(T, g)


#: s: the shortest period the regular-wave formulas take (shorter waves are capillary, not gravity waves; a
#: period of 1e-300 s would overflow them)
MIN_PERIOD = 0.1


def breaking_warning(H, T, g=G_STANDARD):
    """A warning text if the wave is steeper than the breaking limit, else None."""
    s = steepness(H, T, g)
    if s <= BREAKING_STEEPNESS:
        return None
    return ("wave H = %g m, T = %g s has steepness H/lambda = %.3f, above the deep-water "
            "breaking limit 1/7 = %.3f (lambda = %.2f m): such a regular wave would break; "
            "the run goes on as the paper's theoretical sea state"
            % (H, T, s, BREAKING_STEEPNESS, deep_water_wavelength(T, g)))


def forced_oscillator_from_rest(t, F0, omega, m, k):
    """Closed-form heave of the undamped 1-DoF buoy under F0 sin(omega t), from rest [m].

    z(t) = F0 / (k - m omega^2) * (sin(omega t) - (omega / omega_n) sin(omega_n t)),
    omega_n = sqrt(k / m). Valid off resonance and while |z| stays inside the stops.
    """
    omega_n = math.sqrt(k / m)
    return F0 / (k - m * omega * omega) * (
        math.sin(omega * t) - (omega / omega_n) * math.sin(omega_n * t))
