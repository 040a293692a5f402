//! The synthetic site (module documentation of [`super`]): its two profiles and every parameter
//! of the formulas, with what each value is and why.

use super::{M2_PERIOD_H, SynthError};

/// Barotropic tides (period h, along-stream amplitude m/s) of both profiles: the periods are
/// M2, K1, O1 (§10); the amplitudes, with the red noise, give hour-scale swings like the
/// 0.35–1.64 m/s of the 25 Sep 2017 low event. The along-channel tidal current of the Florida
/// Straits is of this size.
const TIDES: [(f64, f64); 3] = [(M2_PERIOD_H, 0.10), (23.93, 0.06), (25.82, 0.05)];
/// Weights of the vertical noise modes cos(m π (z - top) / span), m = 0, 1, ... (both
/// profiles): a few smooth modes keep the noise correlated and smooth in depth.
const NOISE_MODE_WEIGHTS: [f64; 4] = [1.0, 0.7, 0.5, 0.35];
/// Latitude of the site (degrees north, docs/model.md §10), which sets the inertial period.
const LATITUDE_DEG: f64 = 26.09;
/// Longitude of the site (degrees east, docs/model.md §10: 79.80°W). No formula uses it; it
/// places the record in a NetCDF file (`octcd synth --out FILE.nc`).
pub const LONGITUDE_DEG: f64 = -79.80;
/// Soft floor (m/s): §10 sees 0.2 m/s as the low end over 50–350 m.
const FLOOR_M_S: f64 = 0.2;
/// Soft cap (m/s): above the 2.09 m/s of hurricane Irma at 75 m (§10).
const CAP_M_S: f64 = 2.4;
/// Width of the floor's and cap's smooth knee (m/s).
const KNEE_M_S: f64 = 0.05;

/// The default site: a jet core that meanders in depth through the turbine's band and
/// laterally past the mooring. Each value is a choice (docs/model.md §10 gives statistics, not a
/// model); those marked *calibrated* were tuned together, with the default seed and 30 hourly
/// days, for the outcomes in the module documentation, and checked on other seeds and a year.
mod subsurface_core {
    /// Speed of the core on the jet's axis (m/s): §10's "core speed about 1.7 m/s"; calibrated
    /// to 1.66 so Case I comes within 2% of the paper's 212 kW and the speed the turbine meets
    /// stays near the paper's 1.83 m/s (so Case III's generator falls towards 495 kW).
    pub const CORE_SPEED_M_S: f64 = 1.66;
    /// Standard deviation of the core-speed meander (m/s): the transport of the Florida
    /// Current varies by a few percent over days; the large swings at a mooring come from the
    /// axis moving (the lateral meander), not from the core itself.
    pub const CORE_SPEED_SWING_M_S: f64 = 0.04;
    /// Standard deviation of the axis's lateral offset over the jet's e-folding half-width:
    /// calibrated to 0.38, so the speed at the site falls below 0.9 m/s (low events like
    /// 25 Sep 2017) in 2–6% of hours, which then lie out of the baseline envelope, and stays
    /// above 90% of the core speed 60% of the time.
    pub const LATERAL_SWING: f64 = 0.38;
    /// Median depth of the core (m): calibrated to 52 m so the fastest planning depth lies below
    /// the turbine's 50 m top in about half the hours, which gives depth planning its 17%
    /// (TCST).
    pub const CORE_DEPTH_M: f64 = 52.0;
    /// Log-standard deviation of the core depth: 0.4 puts one standard deviation at 35–78 m
    /// and two at 23–116 m, so the core is sometimes above the band (holding 50 m is then
    /// best) and sometimes deep in it (then diving pays most).
    pub const CORE_DEPTH_LOG_SWING: f64 = 0.4;
    /// Gaussian half-width of the profile above the core (m): calibrated to 80 m, the shear
    /// that makes a core 15–25 m below 50 m worth 11–34% more power than 50 m.
    pub const HALF_WIDTH_ABOVE_M: f64 = 80.0;
    /// Rounds the profile's peak so it has no kink at the core (m).
    pub const CORE_ROUNDING_M: f64 = 25.0;
    /// E-folding depth of the jet below the core (m), with the deep part below: calibrated to
    /// the means of about 0.9 m/s at 150 m and 0.35 m/s at 300 m.
    pub const DECAY_BELOW_M: f64 = 110.0;
    /// Share of the profile below the core that decays on the deep scale: a slow deep flow
    /// outlasts the jet's fast decay, so 300 m keeps its 0.3–0.5 m/s.
    pub const DEEP_FRACTION: f64 = 0.3;
    /// E-folding depth of the deep part (m).
    pub const DEEP_DECAY_M: f64 = 300.0;
    /// Amplitude of the M2 internal tide's heave (m): semidiurnal internal tides lift the
    /// thermocline by metres to tens of metres on the Straits' slopes; 6 m (with the waves
    /// below) keeps the largest hourly speed change at a depth of the band under 0.2 m/s.
    pub const INTERNAL_TIDE_HEAVE_M: f64 = 6.0;
    /// Standard deviation of the heave by higher-frequency internal waves (m).
    pub const INTERNAL_WAVE_HEAVE_M: f64 = 3.0;
    /// Correlation time of that heave (h): between the buoyancy period (minutes, averaged out
    /// by hourly ensembles) and the tides.
    pub const INTERNAL_WAVE_CORRELATION_H: f64 = 3.0;
    /// RMS near-inertial current at the top bin (m/s): wind-forced inertial oscillations are
    /// weak in the strong, sheared Florida Current, a few cm/s.
    pub const INERTIAL_M_S: f64 = 0.06;
    /// E-folding depth of the near-inertial amplitude (m): forced at the surface, it fades
    /// with depth.
    pub const INERTIAL_DECAY_M: f64 = 150.0;
    /// Vertical wavelength of the near-inertial phase (m): a low mode, turning through about
    /// one cycle over the water column.
    pub const INERTIAL_WAVELENGTH_M: f64 = 400.0;
    /// Coherence time of the near-inertial amplitude (h): a wind event's oscillations ring for
    /// a few days.
    pub const INERTIAL_COHERENCE_H: f64 = 96.0;
    /// Standard deviation of the red noise (m/s): what the components above leave of hourly
    /// ADCP variability.
    pub const NOISE_STD_M_S: f64 = 0.05;
    /// Correlation time of the red noise (h): longer than a step, shorter than a tide. The
    /// noise is smooth (an AR(1) passed through a second AR(1) filter), so it has no kink at
    /// every step.
    pub const NOISE_CORRELATION_H: f64 = 4.0;
}

/// The original surface-intensified jet (before issue 10), kept so its records regenerate byte
/// for byte. Tuned for about 1.4 / 0.9 / 0.4 m/s mean at 50 / 150 / 300 m and a few percent of
/// hours out of the baseline envelope; the speed at 80 m exceeds that at 50 m in 6% of hours.
mod surface_jet {
    /// Mean core speed (m/s): §10 puts the core near 1.7 m/s, reached in the meanders' highs.
    pub const CORE_SPEED_M_S: f64 = 1.45;
    /// Standard deviation of the meandering core speed (m/s), sized so that low events like
    /// 25 Sep 2017 (0.87 m/s at 75 m) leave a few percent of hours out of the baseline envelope.
    pub const CORE_SPEED_SWING_M_S: f64 = 0.27;
    /// Median core depth (m): the jet is surface-intensified (§10).
    pub const CORE_DEPTH_M: f64 = 30.0;
    /// Log-standard deviation of the core depth, so the core sometimes sinks below 50 m.
    pub const CORE_DEPTH_LOG_SWING: f64 = 0.55;
    /// Gaussian half-width of the profile above the core (m): wide, so a deep core still leaves
    /// a strong surface flow.
    pub const HALF_WIDTH_ABOVE_M: f64 = 120.0;
    /// Rounds the profile's peak so it has no kink at the core (m).
    pub const CORE_ROUNDING_M: f64 = 30.0;
    /// E-folding depth below the core (m), fitted to the 50 / 150 / 300 m means above.
    pub const DECAY_BELOW_M: f64 = 185.0;
    /// Standard deviation of the red noise (m/s).
    pub const NOISE_STD_M_S: f64 = 0.08;
    /// Correlation time of the red noise (h), AR(1).
    pub const NOISE_CORRELATION_H: f64 = 6.0;
}

/// Which synthetic site [`generate`] builds.
///
/// [`generate`]: super::generate
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum SiteProfile {
    /// The default since issue 10: the core meanders in depth through 50–150 m and laterally
    /// past the mooring, with tides, internal waves and inertial oscillations; calibrated to the
    /// published outcomes at the site (module documentation).
    #[default]
    SubsurfaceCore,
    /// The original surface-intensified jet (core median 30 m), on which depth planning gains
    /// about 2%; kept to regenerate the records and results made before issue 10.
    SurfaceJet,
}

impl crate::names::Named for SiteProfile {
    const WHAT: &'static str = "profiles";
    const ALL: &'static [SiteProfile] = &[SiteProfile::SubsurfaceCore, SiteProfile::SurfaceJet];

    fn name(self) -> &'static str {
        SiteProfile::name(self)
    }

    fn help(self) -> &'static str {
        match self {
            SiteProfile::SubsurfaceCore => {
                "The calibrated site: a meandering subsurface core (the default)"
            }
            SiteProfile::SurfaceJet => "The original surface-intensified jet",
        }
    }
}

crate::named_words!(SiteProfile);

impl SiteProfile {
    /// The profile's name as `octcd synth --profile` spells it.
    pub fn name(self) -> &'static str {
        match self {
            SiteProfile::SubsurfaceCore => "subsurface-core",
            SiteProfile::SurfaceJet => "surface-jet",
        }
    }

    /// The parameters of this profile.
    pub fn parameters(self) -> SiteParameters {
        // What both profiles share; each overrides the jet's zeros below, and a component left
        // at zero amplitude here is switched off (its scales then have no effect).
        let common = SiteParameters {
            core_speed_m_s: 0.0,
            core_speed_swing_m_s: 0.0,
            lateral_swing: 0.0,
            core_depth_m: 0.0,
            core_depth_log_swing: 0.0,
            half_width_above_m: 0.0,
            core_rounding_m: 0.0,
            decay_below_m: 0.0,
            deep_fraction: 0.0,
            deep_decay_m: 1.0,
            tides: TIDES,
            internal_tide_heave_m: 0.0,
            internal_wave_heave_m: 0.0,
            internal_wave_correlation_h: 1.0,
            inertial_m_s: 0.0,
            inertial_decay_m: 1.0,
            inertial_wavelength_m: 1.0,
            inertial_coherence_h: 1.0,
            latitude_deg: LATITUDE_DEG,
            noise_std_m_s: 0.0,
            noise_correlation_h: 1.0,
            smooth_noise: false,
            noise_mode_weights: NOISE_MODE_WEIGHTS,
            floor_m_s: FLOOR_M_S,
            cap_m_s: CAP_M_S,
            knee_m_s: KNEE_M_S,
        };
        match self {
            SiteProfile::SubsurfaceCore => {
                use subsurface_core::*;
                SiteParameters {
                    core_speed_m_s: CORE_SPEED_M_S,
                    core_speed_swing_m_s: CORE_SPEED_SWING_M_S,
                    lateral_swing: LATERAL_SWING,
                    core_depth_m: CORE_DEPTH_M,
                    core_depth_log_swing: CORE_DEPTH_LOG_SWING,
                    half_width_above_m: HALF_WIDTH_ABOVE_M,
                    core_rounding_m: CORE_ROUNDING_M,
                    decay_below_m: DECAY_BELOW_M,
                    deep_fraction: DEEP_FRACTION,
                    deep_decay_m: DEEP_DECAY_M,
                    internal_tide_heave_m: INTERNAL_TIDE_HEAVE_M,
                    internal_wave_heave_m: INTERNAL_WAVE_HEAVE_M,
                    internal_wave_correlation_h: INTERNAL_WAVE_CORRELATION_H,
                    inertial_m_s: INERTIAL_M_S,
                    inertial_decay_m: INERTIAL_DECAY_M,
                    inertial_wavelength_m: INERTIAL_WAVELENGTH_M,
                    inertial_coherence_h: INERTIAL_COHERENCE_H,
                    noise_std_m_s: NOISE_STD_M_S,
                    noise_correlation_h: NOISE_CORRELATION_H,
                    smooth_noise: true,
                    ..common
                }
            }
            SiteProfile::SurfaceJet => {
                use surface_jet::*;
                SiteParameters {
                    core_speed_m_s: CORE_SPEED_M_S,
                    core_speed_swing_m_s: CORE_SPEED_SWING_M_S,
                    core_depth_m: CORE_DEPTH_M,
                    core_depth_log_swing: CORE_DEPTH_LOG_SWING,
                    half_width_above_m: HALF_WIDTH_ABOVE_M,
                    core_rounding_m: CORE_ROUNDING_M,
                    decay_below_m: DECAY_BELOW_M,
                    noise_std_m_s: NOISE_STD_M_S,
                    noise_correlation_h: NOISE_CORRELATION_H,
                    ..common
                }
            }
        }
    }
}

/// Every parameter of the synthetic site, in the symbols of the module documentation. The two
/// [`SiteProfile`]s give the documented sets; [`generate_with`] takes any valid set, for
/// studies of how the outcomes depend on the site.
///
/// [`generate_with`]: super::generate_with
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SiteParameters {
    /// U: speed of the core on the jet's axis (m/s).
    pub core_speed_m_s: f64,
    /// sigma_U: standard deviation of the core-speed meander (m/s).
    pub core_speed_swing_m_s: f64,
    /// lambda: standard deviation of the axis's lateral offset over the jet's half-width
    /// (0: the axis stays overhead).
    pub lateral_swing: f64,
    /// Z: median core depth (m).
    pub core_depth_m: f64,
    /// sigma_z: log-standard deviation of the core depth.
    pub core_depth_log_swing: f64,
    /// H: Gaussian half-width of the profile above the core (m).
    pub half_width_above_m: f64,
    /// R: rounding of the profile's peak (m).
    pub core_rounding_m: f64,
    /// D: e-folding depth below the core (m).
    pub decay_below_m: f64,
    /// w: share of the profile below the core that decays on the deep scale, in [0, 1].
    pub deep_fraction: f64,
    /// D_deep: e-folding depth of that share (m).
    pub deep_decay_m: f64,
    /// (T_i, a_i): barotropic tidal constituents, period (h) and along-stream amplitude (m/s).
    pub tides: [(f64, f64); 3],
    /// A_IT: amplitude of the M2 internal tide's heave (m).
    pub internal_tide_heave_m: f64,
    /// sigma_IW: standard deviation of the internal waves' heave (m).
    pub internal_wave_heave_m: f64,
    /// Correlation time of the internal waves' heave (h).
    pub internal_wave_correlation_h: f64,
    /// A_I: RMS near-inertial current at the top bin (m/s); 0 leaves the flow along-stream.
    pub inertial_m_s: f64,
    /// D_I: e-folding depth of the near-inertial amplitude (m).
    pub inertial_decay_m: f64,
    /// L_I: vertical wavelength of the near-inertial phase (m).
    pub inertial_wavelength_m: f64,
    /// Coherence time of the near-inertial amplitude `a + i b` (h).
    pub inertial_coherence_h: f64,
    /// Latitude (degrees north), for the inertial period 12 h / sin(latitude).
    pub latitude_deg: f64,
    /// Standard deviation of the red noise (m/s), at most at any depth.
    pub noise_std_m_s: f64,
    /// Correlation time of the red noise (h).
    pub noise_correlation_h: f64,
    /// Smooth red noise (AR(1) filtered by a second AR(1)) rather than plain AR(1).
    pub smooth_noise: bool,
    /// Weights of the vertical noise modes cos(m π (z - top) / span), m = 0, 1, 2, 3.
    pub noise_mode_weights: [f64; 4],
    /// Soft floor of the speed (m/s).
    pub floor_m_s: f64,
    /// Soft cap of the speed (m/s).
    pub cap_m_s: f64,
    /// Width of the floor's and cap's smooth knee (m/s).
    pub knee_m_s: f64,
}

impl SiteParameters {
    /// Checks every parameter is finite, every scale and time positive, the latitude in
    /// (0, 90], the deep share in [0, 1], some noise mode weighted and the floor below the cap.
    pub fn validate(&self) -> Result<(), SynthError> {
        let p = self;
        let positive = [
            ("half_width_above_m", p.half_width_above_m),
            ("decay_below_m", p.decay_below_m),
            ("deep_decay_m", p.deep_decay_m),
            ("internal_wave_correlation_h", p.internal_wave_correlation_h),
            ("inertial_decay_m", p.inertial_decay_m),
            ("inertial_wavelength_m", p.inertial_wavelength_m),
            ("inertial_coherence_h", p.inertial_coherence_h),
            ("noise_correlation_h", p.noise_correlation_h),
            ("knee_m_s", p.knee_m_s),
            ("core_depth_m", p.core_depth_m),
        ];
        let non_negative = [
            ("core_speed_m_s", p.core_speed_m_s),
            ("core_speed_swing_m_s", p.core_speed_swing_m_s),
            ("lateral_swing", p.lateral_swing),
            ("core_depth_log_swing", p.core_depth_log_swing),
            ("core_rounding_m", p.core_rounding_m),
            ("internal_tide_heave_m", p.internal_tide_heave_m),
            ("internal_wave_heave_m", p.internal_wave_heave_m),
            ("inertial_m_s", p.inertial_m_s),
            ("noise_std_m_s", p.noise_std_m_s),
            ("floor_m_s", p.floor_m_s),
        ];
        let bad = |name, value| Err(SynthError::SiteParameter { name, value });
        for (name, value) in positive {
            if !(value.is_finite() && value > 0.0) {
                return bad(name, value);
            }
        }
        for (name, value) in non_negative {
            if !(value.is_finite() && value >= 0.0) {
                return bad(name, value);
            }
        }
        for (period_h, amp) in p.tides {
            if !(period_h.is_finite() && period_h > 0.0) {
                return bad("tides (period)", period_h);
            }
            if !amp.is_finite() {
                return bad("tides (amplitude)", amp);
            }
        }
        let weights = p.noise_mode_weights;
        if let Some(&w) = weights.iter().find(|w| !w.is_finite()) {
            return bad("noise_mode_weights", w);
        }
        if weights.iter().all(|&w| w == 0.0) {
            return bad("noise_mode_weights", 0.0);
        }
        if !(p.latitude_deg > 0.0 && p.latitude_deg <= 90.0) {
            return bad("latitude_deg", p.latitude_deg);
        }
        if !(0.0..=1.0).contains(&p.deep_fraction) {
            return bad("deep_fraction", p.deep_fraction);
        }
        if !(p.cap_m_s.is_finite() && p.cap_m_s > p.floor_m_s) {
            return bad("cap_m_s", p.cap_m_s);
        }
        Ok(())
    }
}
