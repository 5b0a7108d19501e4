"""The imported-wave FMU of a floating body: a measured or imported surface-elevation time series at the body
(WEC-Sim's elevationImport), its Fourier components inside the BEM band, and the excitation they make."""
from regular_wave import WaveBlock
from wecphys.elevation import elevation_components, read_elevation
from wecphys.excitation import WaveTrain
from wecphys.seastate import significant_height

#: warn when the components inside the band carry less than this fraction of the record's variance
ENERGY_WARNING = 0.99


class ElevationWave(WaveBlock):
    """eta = ramp(t) sum a_k cos(w_k t + p_k): the record's Fourier series inside the band; beyond the record's end
    it repeats."""

    def __init__(self, **kwargs):
        super().__init__(**kwargs)
        self.description = ("Imported wave at floating body %s: a surface-elevation time series (elevation_file: "
                            "a CSV time [s], eta [m], or WEC-Sim's .mat etaData), its Fourier components inside the "
                            "BEM band, and the wave excitation they make from the body's BEM excitation coefficients "
                            "(the convolution of the record with the excitation's impulse response over the band)"
                            % self.data.BODY)
        self.string_parameter("elevation_file", "", "Surface elevation at the body: a CSV of time [s], eta [m] "
                              "(evenly sampled), or a MATLAB file with an N x 2 array etaData (WEC-Sim's; needs "
                              "scipy); empty: no wave (said in a warning)", file=True)
        self.parameter("t_ramp", 0.0, "s", "Cosine start-up ramp duration (0: none)", 0.0)
        self._declare_outputs()
        self.output("Hm0", "m", "Significant height 4 sqrt(m0) of the components")

    def initialize(self):
        if not self.elevation_file:
            self.warn("%s: elevation_file is empty: no wave (a calm sea); give the surface-elevation record (a CSV "
                      "time [s], eta [m])" % self.instance_name)
            self.train = WaveTrain([], self.coefficients, self.t_ramp)
            self.Hm0 = 0.0
            self._update(self.start_time)
            return
        try:
            times, eta = read_elevation(self.elevation_file)
        except (OSError, ValueError) as exc:
            self.refuse("%s: elevation_file: %s" % (self.instance_name, exc))
        lo, hi = self.coefficients.band
        comps, share = elevation_components(times, eta, lo, hi)
        if not comps:
            self.refuse("%s: the record has no component inside the BEM band of body %s, %s"
                        % (self.instance_name, self.data.BODY, self.band_text()))
        if share < ENERGY_WARNING:
            self.warn("%s: the components inside the BEM band of body %s (%s) carry %.1f %% of the record's "
                      "variance" % (self.instance_name, self.data.BODY, self.band_text(), 100 * share))
        self.train = WaveTrain(comps, self.coefficients, self.t_ramp)
        self.Hm0 = significant_height(comps)
        self._update(self.start_time)
