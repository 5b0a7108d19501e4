"""The irregular-wave FMU of a floating body: a sea of many components from a spectrum (JONSWAP,
Pierson-Moskowitz, or one measured by an NDBC buoy), its elevation and the excitation on the body."""
import math

from regular_wave import WaveBlock
from wecphys import seastate
from wecphys.excitation import WaveTrain

SPECTRA = ("jonswap", "pierson-moskowitz", "measured")
#: the components span this band around the peak frequency fp (inside the BEM band): little energy lies outside
PEAK_BAND = (0.5, 5.0)
#: warn when the components carry less than this fraction of the spectrum's energy
ENERGY_WARNING = 0.99


class IrregularWave(WaveBlock):
    """eta = ramp(t) sum a_i cos(w_i t + p_i), a_i = sqrt(2 S(f_i) df), random phases and in-bin frequencies."""

    def __init__(self, **kwargs):
        super().__init__(**kwargs)
        self.description = ("Irregular sea at floating body %s: components of a JONSWAP, Pierson-Moskowitz or measured "
                            "spectrum, and the wave excitation from the body's BEM excitation coefficients"
                            % self.data.BODY)
        self.parameter("Hs", 2.0, "m", "Significant wave height of the spectrum (jonswap, pierson-moskowitz)", 0.0,
                       exclusive_min=True)
        self.parameter("Tp", 8.0, "s", "Peak period of the spectrum (jonswap, pierson-moskowitz)", 0.0,
                       exclusive_min=True)
        self.parameter("gamma", 3.3, "1", "JONSWAP peak enhancement factor (1: Pierson-Moskowitz)", 1.0)
        self.string_parameter("spectrum", "jonswap", "Spectrum: jonswap, pierson-moskowitz, or measured (from "
                              "spectrum_file at spectrum_time)")
        self.string_parameter("spectrum_file", "", "NDBC spectral wave density file (swden) of a measured sea",
                              file=True)
        self.string_parameter("spectrum_time", "", "Record of spectrum_file to take, 'YYYY-MM-DD HH:MM' (UTC)")
        self.integer_parameter("seed", 1, "Seed of the random phases and frequencies (the same seed, the same sea)", 0)
        self.integer_parameter("n_components", 200, "Number of wave components", 1, 5000)
        self.parameter("t_ramp", 0.0, "s", "Cosine start-up ramp duration (0: none)", 0.0)
        self._declare_outputs()
        self.output("Hm0", "m", "Significant height 4 sqrt(m0) of the components")
        self.output("Te", "s", "Energy period m_-1 / m0 of the components")

    def _density(self):
        """(S(f) [m^2/Hz], the frequencies [Hz] where the spectrum lives)."""
        if self.spectrum not in SPECTRA:
            self.refuse("%s: unknown spectrum %r; use one of %s" % (self.instance_name, self.spectrum, ", ".join(SPECTRA)))
        if self.spectrum == "measured":
            try:
                freqs, values = seastate.read_ndbc_spectrum(self.spectrum_file, self.spectrum_time)
            except ValueError as exc:
                self.refuse("%s: spectrum_file: %s" % (self.instance_name, exc))
            return (lambda f: seastate.interpolate(f, freqs, values)), (freqs[0], freqs[-1]), freqs, values
        if self.spectrum == "jonswap":
            density = lambda f: seastate.jonswap(f, self.Hs, self.Tp, self.gamma)   # noqa: E731
        else:
            density = lambda f: seastate.pierson_moskowitz(f, self.Hs, self.Tp)   # noqa: E731
        fp = 1.0 / self.Tp
        freqs = [fp * (0.2 + 0.02 * k) for k in range(500)]   # 0.2 fp to 10 fp, to measure the energy
        return density, (PEAK_BAND[0] * fp, PEAK_BAND[1] * fp), freqs, [density(f) for f in freqs]

    def initialize(self):
        density, (f_lo, f_hi), freqs, values = self._density()
        w_lo, w_hi = self.coefficients.band
        lo, hi = max(f_lo, w_lo / (2 * math.pi)), min(f_hi, w_hi / (2 * math.pi))
        if not lo < hi:
            self.refuse("%s: the sea (%.4g to %.4g Hz) lies outside the BEM band of body %s, %s"
                        % (self.instance_name, f_lo, f_hi, self.data.BODY, self.band_text()))
        comps = seastate.components(density, lo, hi, self.n_components, self.seed)
        self.train = WaveTrain(comps, self.coefficients, self.t_ramp)
        self.Hm0, self.Te = seastate.significant_height(comps), seastate.energy_period(comps)
        total = seastate.moment(freqs, values, 0)
        share = (self.Hm0 / 4.0) ** 2 / total if total > 0 else 1.0
        if share < ENERGY_WARNING:
            self.warn("%s: the components carry %.1f %% of the spectrum's energy (the BEM band of body %s is %s)"
                      % (self.instance_name, 100 * share, self.data.BODY, self.band_text()))
        self._update(self.start_time)
