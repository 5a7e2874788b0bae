//! Truth-model dispersions of the plant: how the real vehicle and air differ from the nominal
//! models the guidance kernel carries (project issue 13, docs/montecarlo.md).
//!
//! The plant ([`crate::physics::plant::Plant`]) owns these; the kernel's configuration and
//! onboard tables are never touched. [`TruthDispersion::IDENTITY`] changes nothing: every factor
//! is exactly 1 and every perturbation exactly 0, so a plant flown with it gives the same bits
//! as the nominal plant (`x·1 = x`, `x + 0 = x`, `sqrt(1) = 1`).
//!
//! # Equations
//!
//! ```text
//! aero:     CL(M, α) = k_CL·(1 + δ_CL(M))·CL_table(M, α)     (cla0 and cla scaled)
//!           CD(M, CL) = k_CD·(1 + δ_CD(M))·CD_table(M, CL)   (cd0 and ckk scaled)
//!           δ(M) = Σ_j a_j·cos(2π·M/Λ_j + ψ_j)                (Mach-correlated modes)
//! thrust:   T_i = k_T,i·T_i,nominal,  Isp_i = k_Isp,i·Isp_i,nominal  (turboramjet, ram/scramjet)
//! rocket:   F = k_F·F(p),  ṁ = ṁ_nominal·k_F/k_Isp          (so Isp = k_Isp·Isp_nominal)
//! air:      ρ = ρ_US76·(1 + δ_ρ(h)),  T = T_US76·(1 + δ_T(h)),  p = ρ·R·T = p_US76·(1 + δ_ρ)(1 + δ_T)
//!           a = a_US76·sqrt(1 + δ_T),  1/H = 1/H_US76 − δ_ρ'(h)/(1 + δ_ρ)
//!           δ(h) = σ(h)·(b + Σ_j c_j·cos(2π·h/λ_j + ψ_j)),
//!           σ(h) = σ_0 + (σ_top − σ_0)·min(h/h_top, 1)         (scale growing with altitude)
//! wind:     W(h) = w·exp(−((h − h_j)/Δ)²)   along track, positive tailwind, m/s
//!           V̇ −= W'(h)·ḣ·cosγ,  γ̇ += W'(h)·ḣ·sinγ/V,  ẋ += W·R_E/r
//! ```
//!
//! # Evaluation
//!
//! The plant flies a [`TruthModel`], built once per flight from the [`TruthDispersion`]. The
//! active profile functions (in altitude: the density and temperature mode sums Σ_j(h) and the
//! wind jet W(h); in Mach: the lift and drag mode sums) are evaluated exactly at the nodes of
//! one uniform grid per variable, with their exact slopes, and read back by cubic Hermite
//! interpolation ([`Grid`]; C¹; one bracket and one set of weights for all channels of a
//! grid). The spacing is the smallest of 100 m (1/64 Mach), the shortest active wavelength over
//! [`NODES_PER_WAVELENGTH`] = 64, and the wind jet's width over [`NODES_PER_WIND_WIDTH`] = 16. So
//! a mode sum's value is within `(2π/64)⁴/384 ≈ 2.4·10⁻⁷` of its amplitudes and its slope within
//! about 10⁻⁵ of `a·2π/λ`; the wind within about 10⁻⁶ of its peak (the unit tests bound all
//! three; the dispersed density scale height, which takes the slope, moved by up to 1.1·10⁻⁶ of
//! itself in the unit test, bounded there at 10⁻⁵). Outside the grids (below −2 km, above about
//! 150 km — the last node is the first at or above it —, above Mach 40) and for a grid that
//! would need more than [`MAX_NODES`] nodes the functions are evaluated exactly. σ(h) and the
//! rest of the equations are algebraically the same closed forms (σ's constants are divided out
//! once per flight, so its last bits may differ). The tables replaced about twelve libm
//! `cos`/`sin_cos` calls and one `exp` per plant evaluation (four RK4 stages per step), the cosines
//! at arguments up to ≈ 125 rad (issue 13: about a third of a dispersed flight's instructions).
//! A profile with wavelengths far shorter than the defaults' (say 150 m) makes the altitude grid
//! large (up to [`MAX_NODES`] = 65,536 nodes, 3 MB, built once per flight).
//!
//! The altitude profile is in the style of Earth-GRAM's perturbation model (a height-constant
//! bias plus a few random-phase cosine modes, so that perturbations at neighbouring altitudes are
//! correlated over a fraction of each wavelength, and whose standard deviation grows with height):
//! C. G. Justus and F. W. Leslie, *The NASA MSFC Earth Global Reference Atmospheric Model — 2007
//! Version*, NASA/TM-2008-215581. The wind-gradient terms are those of the air-relative
//! point-mass equations in a horizontally moving air mass (Miele, *Flight Mechanics*, 1962,
//! ch. 4): the wind's time derivative seen along the trajectory is `W'(h)·ḣ`.

use crate::math;
use crate::physics::atmosphere::{us76, AirState};
pub use crate::physics::hermite::{Grid, MAX_NODES};

/// Number of cosine modes of one profile.
pub const MODES: usize = 4;

/// One cosine mode `a·cos(2π·x/λ + ψ)` (x in the profile's unit).
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct Mode {
    /// Amplitude a (relative, or in the profile's unit).
    pub amplitude: f64,
    /// Wavelength λ, in the unit of x (m of altitude, or Mach); 0 disables the mode.
    pub wavelength: f64,
    /// Phase ψ, rad.
    pub phase_rad: f64,
}

impl Mode {
    const ZERO: Mode = Mode {
        amplitude: 0.0,
        wavelength: 0.0,
        phase_rad: 0.0,
    };

    /// The mode's value and its derivative with respect to x.
    fn value_slope(&self, x: f64) -> (f64, f64) {
        if self.amplitude == 0.0 || self.wavelength.is_nan() || self.wavelength <= 0.0 {
            return (0.0, 0.0);
        }
        let k = 2.0 * core::f64::consts::PI / self.wavelength;
        let arg = k * x + self.phase_rad;
        // One argument reduction for both (the bits of cos and sin called apart).
        let (sin, cos) = math::sin_cos(arg);
        (self.amplitude * cos, -self.amplitude * k * sin)
    }
}

/// A sum of cosine modes `δ(x) = Σ_j a_j·cos(2π·x/λ_j + ψ_j)`.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct Modes {
    /// The modes (an all-zero mode contributes exactly 0).
    pub modes: [Mode; MODES],
}

impl Modes {
    /// No perturbation.
    pub const ZERO: Modes = Modes {
        modes: [Mode::ZERO; MODES],
    };

    /// δ(x) alone (the same bits as the first part of [`Modes::value_slope`]).
    pub fn value(&self, x: f64) -> f64 {
        let mut v = 0.0;
        for m in &self.modes {
            if m.amplitude == 0.0 || m.wavelength.is_nan() || m.wavelength <= 0.0 {
                v += 0.0;
                continue;
            }
            let k = 2.0 * core::f64::consts::PI / m.wavelength;
            v += m.amplitude * math::cos(k * x + m.phase_rad);
        }
        v
    }

    /// δ(x) and dδ/dx.
    pub fn value_slope(&self, x: f64) -> (f64, f64) {
        let mut v = 0.0;
        let mut s = 0.0;
        for m in &self.modes {
            let (a, b) = m.value_slope(x);
            v += a;
            s += b;
        }
        (v, s)
    }
}

/// A relative perturbation profile in altitude (module docs): `δ(h) = σ(h)·(b + Σ modes)`.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct AltitudeProfile {
    /// 1σ at sea level [-].
    pub sigma_sea_level: f64,
    /// 1σ at and above `top_altitude_m` [-].
    pub sigma_top: f64,
    /// Altitude where σ reaches `sigma_top`, m.
    pub top_altitude_m: f64,
    /// Height-constant part b, in units of σ [-].
    pub bias: f64,
    /// Altitude modes (wavelengths in m), amplitudes in units of σ.
    pub modes: Modes,
}

impl AltitudeProfile {
    /// No perturbation.
    pub const ZERO: AltitudeProfile = AltitudeProfile {
        sigma_sea_level: 0.0,
        sigma_top: 0.0,
        top_altitude_m: 1.0,
        bias: 0.0,
        modes: Modes::ZERO,
    };

    /// σ(h) [-] and the altitude where it reaches σ_top (m; a non-positive one taken as 1 m).
    fn sigma(&self, h_m: f64) -> (f64, f64) {
        let top = if self.top_altitude_m > 0.0 {
            self.top_altitude_m
        } else {
            1.0
        };
        let f = (h_m / top).clamp(0.0, 1.0);
        (
            self.sigma_sea_level + (self.sigma_top - self.sigma_sea_level) * f,
            top,
        )
    }

    /// δ(h) [-] alone: the same bits as the first part of [`AltitudeProfile::value_slope`],
    /// without the slope's sines.
    pub fn value(&self, h_m: f64) -> f64 {
        if self.sigma_sea_level == 0.0 && self.sigma_top == 0.0 {
            return 0.0;
        }
        let d = self.sigma(h_m).0 * (self.bias + self.modes.value(h_m));
        if d < -0.9 {
            -0.9
        } else {
            d
        }
    }

    /// δ(h) [-] and dδ/dh [1/m], δ clamped to ≥ −0.9 (its slope then 0).
    pub fn value_slope(&self, h_m: f64) -> (f64, f64) {
        if self.sigma_sea_level == 0.0 && self.sigma_top == 0.0 {
            return (0.0, 0.0);
        }
        let (sigma, top) = self.sigma(h_m);
        let dsigma = if h_m > 0.0 && h_m < top {
            (self.sigma_top - self.sigma_sea_level) / top
        } else {
            0.0
        };
        let (m, dm) = self.modes.value_slope(h_m);
        let shape = self.bias + m;
        let d = sigma * shape;
        if d < -0.9 {
            return (-0.9, 0.0);
        }
        (d, dsigma * shape + sigma * dm)
    }
}

/// Along-track horizontal wind profile (module docs): a jet `w·exp(−((h − h_j)/Δ)²)`.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct WindProfile {
    /// Peak wind w, m/s (positive: tailwind, eastward).
    pub peak_m_s: f64,
    /// Altitude of the peak h_j, m.
    pub peak_altitude_m: f64,
    /// Half-width Δ, m.
    pub width_m: f64,
}

impl WindProfile {
    /// No wind.
    pub const ZERO: WindProfile = WindProfile {
        peak_m_s: 0.0,
        peak_altitude_m: 0.0,
        width_m: 1.0,
    };

    /// W(h) in m/s and dW/dh in 1/s.
    pub fn value_slope(&self, h_m: f64) -> (f64, f64) {
        if self.peak_m_s == 0.0 || self.width_m.is_nan() || self.width_m <= 0.0 {
            return (0.0, 0.0);
        }
        let u = (h_m - self.peak_altitude_m) / self.width_m;
        let w = self.peak_m_s * math::exp(-(u * u));
        (w, -2.0 * u / self.width_m * w)
    }
}

/// Every truth-model dispersion of the plant (module docs). Multipliers are `k` (1 = nominal).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct TruthDispersion {
    /// Lift multiplier k_CL [-].
    pub cl_factor: f64,
    /// Drag multiplier k_CD [-].
    pub cd_factor: f64,
    /// Mach-correlated relative lift perturbation δ_CL(M) (wavelengths in Mach).
    pub cl_mach: Modes,
    /// Mach-correlated relative drag perturbation δ_CD(M) (wavelengths in Mach).
    pub cd_mach: Modes,
    /// Turboramjet thrust multiplier [-].
    pub turboramjet_thrust_factor: f64,
    /// Turboramjet Isp multiplier [-].
    pub turboramjet_isp_factor: f64,
    /// Ram/scramjet thrust multiplier [-].
    pub ramscramjet_thrust_factor: f64,
    /// Ram/scramjet Isp multiplier [-].
    pub ramscramjet_isp_factor: f64,
    /// Rocket thrust multiplier [-].
    pub rocket_thrust_factor: f64,
    /// Rocket Isp multiplier [-].
    pub rocket_isp_factor: f64,
    /// Relative density perturbation δ_ρ(h).
    pub density: AltitudeProfile,
    /// Relative temperature perturbation δ_T(h).
    pub temperature: AltitudeProfile,
    /// Along-track wind.
    pub wind: WindProfile,
}

impl TruthDispersion {
    /// The nominal truth: no dispersion at all.
    pub const IDENTITY: TruthDispersion = TruthDispersion {
        cl_factor: 1.0,
        cd_factor: 1.0,
        cl_mach: Modes::ZERO,
        cd_mach: Modes::ZERO,
        turboramjet_thrust_factor: 1.0,
        turboramjet_isp_factor: 1.0,
        ramscramjet_thrust_factor: 1.0,
        ramscramjet_isp_factor: 1.0,
        rocket_thrust_factor: 1.0,
        rocket_isp_factor: 1.0,
        density: AltitudeProfile::ZERO,
        temperature: AltitudeProfile::ZERO,
        wind: WindProfile::ZERO,
    };

    /// The truth air at altitude `h_m` (module docs): US76 with the density and temperature
    /// perturbations applied.
    pub fn air(&self, h_m: f64) -> AirState {
        self.air_with(
            h_m,
            self.density.value_slope(h_m),
            self.temperature.value(h_m),
        )
    }

    /// The truth air at `h_m` from δ_ρ, dδ_ρ/dh and δ_T.
    #[inline(always)]
    fn air_with(&self, h_m: f64, (dr, dr_dh): (f64, f64), dt: f64) -> AirState {
        let air = us76(h_m);
        let kr = 1.0 + dr;
        let kt = 1.0 + dt;
        // 1/H = 1/H_US76 − δ_ρ'/(1 + δ_ρ), as H = H_US76·k_ρ/(k_ρ − H_US76·δ_ρ') (one division;
        // k_ρ ≥ 0.1 and H_US76 > 0, so 1/H > 0 exactly where the denominator is).
        let h_us = air.density_scale_height_m;
        let den = kr - h_us * dr_dh;
        AirState {
            temperature_k: air.temperature_k * kt,
            pressure_pa: air.pressure_pa * kr * kt,
            density_kg_m3: air.density_kg_m3 * kr,
            speed_of_sound_m_s: air.speed_of_sound_m_s * math::sqrt(kt),
            density_scale_height_m: if dr_dh == 0.0 {
                h_us
            } else if den > 0.0 {
                h_us * kr / den
            } else {
                // A locally inverted density profile: keep the nominal scale height (the kernel
                // needs H > 0; docs/montecarlo.md).
                air.density_scale_height_m
            },
        }
    }

    /// The lift and drag multipliers at Mach `mach`.
    pub fn aero_factors(&self, mach: f64) -> (f64, f64) {
        let dl = self.cl_mach.value(mach);
        let dd = self.cd_mach.value(mach);
        (self.cl_factor * (1.0 + dl), self.cd_factor * (1.0 + dd))
    }
}

impl Default for TruthDispersion {
    fn default() -> Self {
        Self::IDENTITY
    }
}

/// Nodes per shortest wavelength of a mode sum in a [`Grid`] (its interpolation error: module docs).
pub const NODES_PER_WAVELENGTH: f64 = 64.0;

/// Altitude range of the tabulated altitude mode sums, m (outside: exact evaluation).
pub const TABLE_ALTITUDE_M: (f64, f64) = (-2_000.0, 150_000.0);

/// Mach range of the tabulated Mach mode sums [-] (outside: exact evaluation).
pub const TABLE_MACH: (f64, f64) = (0.0, 40.0);

/// Nodes per width of the wind jet in the altitude grid (its interpolation error: module docs).
pub const NODES_PER_WIND_WIDTH: f64 = 16.0;

/// Whether a mode contributes to its sum: the exact predicate of [`Mode`]'s evaluation.
fn mode_active(m: &Mode) -> bool {
    !(m.amplitude == 0.0 || m.wavelength.is_nan() || m.wavelength <= 0.0)
}

/// Whether any mode of `modes` contributes.
fn any_active(modes: &Modes) -> bool {
    modes.modes.iter().any(mode_active)
}

/// The shortest finite wavelength of the active modes (∞ when there is none: a mode of infinite
/// wavelength is the constant a·cos ψ, which any grid interpolates exactly).
fn shortest_wavelength(modes: &Modes) -> f64 {
    let mut shortest = f64::INFINITY;
    for m in &modes.modes {
        if mode_active(m) && m.wavelength.is_finite() {
            shortest = shortest.min(m.wavelength);
        }
    }
    shortest
}

/// An [`AltitudeProfile`]'s scale σ(h) with its constants divided out once (no division per
/// call): `σ(h) = σ_0 + k·min(max(h, 0), h_top)`, `k = (σ_top − σ_0)/h_top`.
#[derive(Debug, Clone, Copy, PartialEq)]
struct Scale {
    active: bool,
    sigma_sea_level: f64,
    slope_per_m: f64,
    top_m: f64,
    bias: f64,
}

impl Scale {
    fn of(p: &AltitudeProfile) -> Self {
        let top = if p.top_altitude_m > 0.0 {
            p.top_altitude_m
        } else {
            1.0
        };
        Self {
            active: !(p.sigma_sea_level == 0.0 && p.sigma_top == 0.0),
            sigma_sea_level: p.sigma_sea_level,
            slope_per_m: (p.sigma_top - p.sigma_sea_level) / top,
            top_m: top,
            bias: p.bias,
        }
    }

    /// δ(h) from the mode sum `m` (clamped to ≥ −0.9).
    #[inline(always)]
    fn value(&self, h_m: f64, m: f64) -> f64 {
        let sigma = self.sigma_sea_level + self.slope_per_m * h_m.clamp(0.0, self.top_m);
        let d = sigma * (self.bias + m);
        if d < -0.9 {
            -0.9
        } else {
            d
        }
    }

    /// δ(h) and dδ/dh from the mode sum and its slope (δ clamped to ≥ −0.9, its slope then 0).
    #[inline(always)]
    fn value_slope(&self, h_m: f64, (m, dm): (f64, f64)) -> (f64, f64) {
        let sigma = self.sigma_sea_level + self.slope_per_m * h_m.clamp(0.0, self.top_m);
        let dsigma = if h_m > 0.0 && h_m < self.top_m {
            self.slope_per_m
        } else {
            0.0
        };
        let shape = self.bias + m;
        let d = sigma * shape;
        if d < -0.9 {
            return (-0.9, 0.0);
        }
        (d, dsigma * shape + sigma * dm)
    }
}

/// A [`TruthDispersion`] as the plant flies it: the description, with its profiles tabulated
/// once per flight ([`Grid`], module docs "Evaluation"): in altitude the density and
/// temperature mode sums and the wind jet, in Mach the lift and drag mode sums. Built from
/// [`TruthDispersion::IDENTITY`] it has no table and is the nominal plant bit for bit.
#[derive(Debug, Clone, PartialEq)]
pub struct TruthModel {
    /// The dispersion flown (private: the tables are built from it).
    dispersion: TruthDispersion,
    /// Channels: density Σ, temperature Σ, wind W (m/s).
    altitude: Option<Grid<3>>,
    /// Channels: lift Σ, drag Σ.
    mach: Option<Grid<2>>,
    density_scale: Scale,
    temperature_scale: Scale,
    wind_active: bool,
}

impl TruthModel {
    /// Largest node spacing of the altitude table, m.
    pub const MAX_DX_ALTITUDE_M: f64 = 100.0;
    /// Largest node spacing of the Mach table [-].
    pub const MAX_DX_MACH: f64 = 1.0 / 64.0;

    /// The model of `d` (tables built here: a few thousand sin/cos pairs and exps).
    pub fn new(d: &TruthDispersion) -> Self {
        let (h_lo, h_hi) = TABLE_ALTITUDE_M;
        let (m_lo, m_hi) = TABLE_MACH;
        let density_scale = Scale::of(&d.density);
        let temperature_scale = Scale::of(&d.temperature);
        let w = &d.wind;
        let wind_active = w.peak_m_s != 0.0 && w.width_m > 0.0;
        let rho_modes = density_scale.active && any_active(&d.density.modes);
        let t_modes = temperature_scale.active && any_active(&d.temperature.modes);
        let mut dx = f64::INFINITY;
        if rho_modes {
            dx = dx.min(shortest_wavelength(&d.density.modes) / NODES_PER_WAVELENGTH);
        }
        if t_modes {
            dx = dx.min(shortest_wavelength(&d.temperature.modes) / NODES_PER_WAVELENGTH);
        }
        if wind_active {
            dx = dx.min(w.width_m / NODES_PER_WIND_WIDTH);
        }
        let dx = dx.min(Self::MAX_DX_ALTITUDE_M);
        let altitude = if rho_modes || t_modes || wind_active {
            Grid::new(h_lo, h_hi, dx, |h| {
                [
                    if rho_modes {
                        d.density.modes.value_slope(h)
                    } else {
                        (0.0, 0.0)
                    },
                    if t_modes {
                        d.temperature.modes.value_slope(h)
                    } else {
                        (0.0, 0.0)
                    },
                    if wind_active {
                        w.value_slope(h)
                    } else {
                        (0.0, 0.0)
                    },
                ]
            })
        } else {
            None
        };
        let shortest_mach = shortest_wavelength(&d.cl_mach).min(shortest_wavelength(&d.cd_mach));
        let mach = if any_active(&d.cl_mach) || any_active(&d.cd_mach) {
            Grid::new(
                m_lo,
                m_hi,
                (shortest_mach / NODES_PER_WAVELENGTH).min(Self::MAX_DX_MACH),
                |m| [d.cl_mach.value_slope(m), d.cd_mach.value_slope(m)],
            )
        } else {
            None
        };
        Self {
            dispersion: *d,
            altitude,
            mach,
            density_scale,
            temperature_scale,
            wind_active,
        }
    }

    /// The dispersion this model flies.
    pub fn dispersion(&self) -> &TruthDispersion {
        &self.dispersion
    }

    /// The truth air at altitude `h_m` ([`TruthDispersion::air`]'s equations, mode sums from
    /// the altitude table where it covers h, exact otherwise).
    pub fn air(&self, h_m: f64) -> AirState {
        let d = &self.dispersion;
        let table = self.altitude.as_ref().and_then(|g| {
            g.weights(h_m)
                .map(|w| (g.value_slope_at(&w, 0), g.value_at(&w, 1)))
        });
        let (rho_m, t_m) = match table {
            Some(r) => r,
            None => (
                d.density.modes.value_slope(h_m),
                d.temperature.modes.value(h_m),
            ),
        };
        let dr = if self.density_scale.active {
            self.density_scale.value_slope(h_m, rho_m)
        } else {
            (0.0, 0.0)
        };
        let dt = if self.temperature_scale.active {
            self.temperature_scale.value(h_m, t_m)
        } else {
            0.0
        };
        d.air_with(h_m, dr, dt)
    }

    /// W(h) in m/s and dW/dh in 1/s ([`WindProfile::value_slope`], from the altitude table
    /// where it covers h). Not inlined: the nominal plant's hot path stays as it was.
    #[inline(never)]
    pub fn wind(&self, h_m: f64) -> (f64, f64) {
        if !self.wind_active {
            return (0.0, 0.0);
        }
        match self.altitude.as_ref().and_then(|g| g.value_slope(h_m, 2)) {
            Some(r) => r,
            None => self.dispersion.wind.value_slope(h_m),
        }
    }

    /// The lift and drag multipliers at Mach `mach` ([`TruthDispersion::aero_factors`]'s
    /// equations, mode sums from the Mach table where it covers M).
    pub fn aero_factors(&self, mach: f64) -> (f64, f64) {
        let d = &self.dispersion;
        let [dl, dd] = match self.mach.as_ref().and_then(|g| g.values(mach)) {
            Some(v) => v,
            None => [d.cl_mach.value(mach), d.cd_mach.value(mach)],
        };
        (d.cl_factor * (1.0 + dl), d.cd_factor * (1.0 + dd))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn profile_value_is_the_value_of_value_slope() {
        let mut p = AltitudeProfile {
            sigma_sea_level: 0.05 / 3.0,
            sigma_top: 0.2 / 3.0,
            top_altitude_m: 50_000.0,
            bias: 0.7,
            modes: Modes {
                modes: [
                    Mode {
                        amplitude: 1.1,
                        wavelength: 12_000.0,
                        phase_rad: 0.3,
                    },
                    Mode {
                        amplitude: -0.6,
                        wavelength: 31_000.0,
                        phase_rad: 2.0,
                    },
                    Mode::default(),
                    Mode {
                        amplitude: 0.4,
                        wavelength: 5_500.0,
                        phase_rad: -1.0,
                    },
                ],
            },
        };
        for bias in [0.7, -40.0] {
            // -40σ: the clamp at -0.9 is hit.
            p.bias = bias;
            for i in 0..2_000 {
                let h = -1_000.0 + 67.3 * f64::from(i);
                assert_eq!(p.value(h).to_bits(), p.value_slope(h).0.to_bits(), "h {h}");
            }
        }
        assert_eq!(AltitudeProfile::ZERO.value(1e4), 0.0);
    }

    #[test]
    fn mode_value_is_the_value_of_value_slope() {
        let m = Modes {
            modes: [
                Mode {
                    amplitude: 0.01,
                    wavelength: 4.0,
                    phase_rad: 1.0,
                },
                Mode {
                    amplitude: -0.02,
                    wavelength: 9.0,
                    phase_rad: 2.0,
                },
                Mode::default(),
                Mode::default(),
            ],
        };
        for x in [0.0, 0.7, 3.3, 12.0, 25.0] {
            assert_eq!(m.value(x).to_bits(), m.value_slope(x).0.to_bits());
        }
    }

    #[test]
    fn mode_tables_match_the_exact_sums_and_fall_back_outside() {
        let modes = Modes {
            modes: [
                Mode {
                    amplitude: 1.1,
                    wavelength: 6_000.0,
                    phase_rad: 0.3,
                },
                Mode {
                    amplitude: -0.6,
                    wavelength: 15_000.0,
                    phase_rad: 2.0,
                },
                Mode::default(),
                Mode {
                    amplitude: 0.4,
                    wavelength: 40_000.0,
                    phase_rad: -1.0,
                },
            ],
        };
        let (lo, hi) = TABLE_ALTITUDE_M;
        let dx = (6_000.0 / NODES_PER_WAVELENGTH).min(TruthModel::MAX_DX_ALTITUDE_M);
        let wind = WindProfile {
            peak_m_s: 30.0,
            peak_altitude_m: 12_000.0,
            width_m: 5_000.0,
        };
        let t = Grid::new(lo, hi, dx, |h| [modes.value_slope(h), wind.value_slope(h)]).unwrap();
        let amplitude = 1.1 + 0.6 + 0.4;
        let slope_scale = 1.1 * 2.0 * core::f64::consts::PI / 6_000.0;
        let (mut worst_v, mut worst_s, mut worst_w): (f64, f64, f64) = (0.0, 0.0, 0.0);
        let mut h = lo;
        while h < hi {
            let (v, s) = t.value_slope(h, 0).unwrap();
            let (ev, es) = modes.value_slope(h);
            assert_eq!(t.values(h).unwrap()[0], v, "h {h}");
            worst_v = worst_v.max((v - ev).abs());
            worst_s = worst_s.max((s - es).abs());
            worst_w = worst_w.max((t.value_slope(h, 1).unwrap().0 - wind.value_slope(h).0).abs());
            h += 13.7;
        }
        assert!(worst_v < 2.5e-7 * amplitude, "value error {worst_v:e}");
        assert!(worst_s < 1e-5 * slope_scale, "slope error {worst_s:e}");
        assert!(worst_w < 1e-6 * 30.0, "wind error {worst_w:e}");
        // Outside the grid, NaN included: no table value (the model evaluates exactly).
        for x in [lo - 1.0, hi + 1_000.0, f64::NAN, f64::INFINITY] {
            assert!(
                t.values(x).is_none() && t.value_slope(x, 0).is_none(),
                "{x}"
            );
        }
        // An invalid range or spacing, or too many nodes: no table.
        let f = |_: f64| [(0.0, 0.0)];
        assert!(Grid::new(hi, lo, 100.0, f).is_none());
        assert!(Grid::new(lo, hi, 0.0, f).is_none());
        assert!(Grid::new(lo, hi, 1.0, f).is_none());
        assert!(Grid::new(lo, hi, f64::NAN, f).is_none());
        // A model of a dispersed profile: its air is the exact air within the table's error.
        let mut d = TruthDispersion::IDENTITY;
        d.density = AltitudeProfile {
            sigma_sea_level: 0.05 / 3.0,
            sigma_top: 0.2 / 3.0,
            top_altitude_m: 50_000.0,
            bias: 0.7,
            modes,
        };
        d.temperature = AltitudeProfile {
            bias: -0.4,
            ..d.density
        };
        d.cd_mach = Modes {
            modes: [
                Mode {
                    amplitude: 0.02,
                    wavelength: 4.0,
                    phase_rad: 1.0,
                },
                Mode::default(),
                Mode::default(),
                Mode::default(),
            ],
        };
        d.wind = wind;
        let model = TruthModel::new(&d);
        for h in [
            0.0, 7_345.0, 12_500.0, 33_333.3, 61_000.0, 120_000.0, 170_000.0,
        ] {
            let (w, dw) = (model.wind(h), d.wind.value_slope(h));
            assert!(
                (w.0 - dw.0).abs() < 3e-5 && (w.1 - dw.1).abs() < 1e-7,
                "h {h}"
            );
            let (a, b) = (model.air(h), d.air(h));
            let rel = |x: f64, y: f64| ((x - y) / y).abs();
            assert!(
                rel(a.density_kg_m3, b.density_kg_m3) < 1e-7,
                "h {h}: {a:?} {b:?}"
            );
            assert!(rel(a.temperature_k, b.temperature_k) < 1e-7, "h {h}");
            assert!(
                rel(a.density_scale_height_m, b.density_scale_height_m) < 1e-5,
                "h {h}: {}",
                rel(a.density_scale_height_m, b.density_scale_height_m)
            );
        }
        for m in [0.3, 3.7, 12.1, 25.0, 45.0] {
            let (a, b) = (model.aero_factors(m), d.aero_factors(m));
            assert!((a.1 - b.1).abs() < 1e-8 && a.0 == b.0, "M {m}");
        }
    }

    #[test]
    fn identity_model_is_the_nominal_air_bit_for_bit() {
        let m = TruthModel::new(&TruthDispersion::IDENTITY);
        for h in [0.0, 11_000.0, 50_000.0, 120_000.0] {
            assert_eq!(m.air(h), us76(h));
            assert_eq!(m.wind(h), (0.0, 0.0));
        }
        assert_eq!(m.aero_factors(7.3), (1.0, 1.0));
    }

    /// One mode of amplitude `a` and wavelength `l`.
    fn one_mode(a: f64, l: f64, phase_rad: f64) -> Modes {
        let mut m = Modes::ZERO;
        m.modes[0] = Mode {
            amplitude: a,
            wavelength: l,
            phase_rad,
        };
        m
    }

    #[test]
    fn model_at_its_grid_limits_clamp_and_inverted_profile() {
        // The grid's spacing set by a narrow jet (1 km: 16 nodes per width) and a Mach
        // wavelength below 1 (64 nodes per wavelength): the bounds of the module docs hold there.
        let mut d = TruthDispersion::IDENTITY;
        d.wind = WindProfile {
            peak_m_s: 30.0,
            peak_altitude_m: 12_000.0,
            width_m: 1_000.0,
        };
        d.cd_mach = one_mode(0.02, 0.5, 0.4);
        let model = TruthModel::new(&d);
        let (mut worst_w, mut worst_cd): (f64, f64) = (0.0, 0.0);
        for k in 0..20_000 {
            let h = 5_000.0 + 0.7 * f64::from(k);
            worst_w = worst_w.max((model.wind(h).0 - d.wind.value_slope(h).0).abs());
            let m = 0.001 * f64::from(k);
            worst_cd = worst_cd.max((model.aero_factors(m).1 - d.aero_factors(m).1).abs());
        }
        assert!(worst_w < 1e-6 * 30.0, "wind error {worst_w:e}");
        assert!(worst_cd < 2.5e-7 * 0.02, "drag factor error {worst_cd:e}");
        // The −0.9 clamp through the table: a −40σ bias.
        let mut c = TruthDispersion::IDENTITY;
        c.density = AltitudeProfile {
            sigma_sea_level: 0.05,
            sigma_top: 0.2,
            top_altitude_m: 50_000.0,
            bias: -40.0,
            modes: one_mode(1.0, 6_000.0, 0.3),
        };
        let cm = TruthModel::new(&c);
        for h in [1_000.0, 30_000.0] {
            let a = cm.air(h);
            assert_eq!(
                a.density_kg_m3,
                us76(h).density_kg_m3 * (1.0 + -0.9),
                "h {h}"
            );
            assert_eq!(
                a.density_scale_height_m,
                us76(h).density_scale_height_m,
                "h {h}"
            );
        }
        // A locally inverted density profile (a steep mode): the nominal scale height is kept,
        // as in the exact evaluation, and elsewhere the rewritten formula is the old one.
        let mut v = TruthDispersion::IDENTITY;
        v.density = AltitudeProfile {
            sigma_sea_level: 0.3,
            sigma_top: 0.3,
            top_altitude_m: 50_000.0,
            bias: 0.0,
            modes: one_mode(1.0, 200.0, 0.0),
        };
        let vm = TruthModel::new(&v);
        let (mut inverted, mut normal) = (0, 0);
        for k in 0..400 {
            let h = 20_000.0 + 1.3 * f64::from(k);
            let (a, e) = (vm.air(h), v.air(h));
            let (dr, dr_dh) = v.density.value_slope(h);
            let old = 1.0 / us76(h).density_scale_height_m - dr_dh / (1.0 + dr);
            if old > 0.0 {
                normal += 1;
                let rel = ((e.density_scale_height_m - 1.0 / old) * old).abs();
                assert!(rel < 1e-12, "h {h}: {rel:e}");
            } else {
                inverted += 1;
                assert_eq!(e.density_scale_height_m, us76(h).density_scale_height_m);
            }
            assert!(a.density_scale_height_m > 0.0 && a.density_scale_height_m.is_finite());
        }
        assert!(inverted > 0 && normal > 0, "{inverted} {normal}");
    }

    #[test]
    fn identity_air_is_us76_bit_for_bit() {
        for h in [
            0.0, 1000.0, 11_000.0, 50_000.0, 85_000.0, 120_000.0, 400_000.0,
        ] {
            assert_eq!(TruthDispersion::IDENTITY.air(h), us76(h), "h = {h}");
        }
        assert_eq!(TruthDispersion::IDENTITY.aero_factors(7.3), (1.0, 1.0));
    }

    #[test]
    fn profile_scale_grows_and_slope_matches_a_finite_difference() {
        let p = AltitudeProfile {
            sigma_sea_level: 0.05 / 3.0,
            sigma_top: 0.2 / 3.0,
            top_altitude_m: 50_000.0,
            bias: 1.0,
            modes: Modes::ZERO,
        };
        assert!((p.value_slope(0.0).0 - 0.05 / 3.0).abs() < 1e-15);
        assert!((p.value_slope(60_000.0).0 - 0.2 / 3.0).abs() < 1e-15);
        let q = AltitudeProfile {
            modes: Modes {
                modes: [
                    Mode {
                        amplitude: 0.7,
                        wavelength: 9000.0,
                        phase_rad: 0.3,
                    },
                    Mode::default(),
                    Mode::default(),
                    Mode::default(),
                ],
            },
            ..p
        };
        let h = 23_456.0;
        let fd = (q.value_slope(h + 0.5).0 - q.value_slope(h - 0.5).0) / 1.0;
        assert!((fd - q.value_slope(h).1).abs() < 1e-9, "{fd}");
    }

    #[test]
    fn perturbed_air_keeps_the_perfect_gas_identity() {
        let mut d = TruthDispersion::IDENTITY;
        d.density = AltitudeProfile {
            sigma_sea_level: 0.05,
            sigma_top: 0.1,
            top_altitude_m: 50_000.0,
            bias: 1.0,
            modes: Modes::ZERO,
        };
        d.temperature = AltitudeProfile {
            bias: -1.0,
            ..d.density
        };
        let (a0, a1) = (us76(20_000.0), d.air(20_000.0));
        // p/(ρ·a²) is a function of γ only.
        let r0 = a0.pressure_pa / (a0.density_kg_m3 * a0.speed_of_sound_m_s.powi(2));
        let r1 = a1.pressure_pa / (a1.density_kg_m3 * a1.speed_of_sound_m_s.powi(2));
        assert!((r0 - r1).abs() < 1e-12);
        assert!(a1.density_kg_m3 > a0.density_kg_m3);
    }

    fn plant_parts() -> (
        crate::physics::plant::TruthVehicle,
        guidance_core::model::OnboardTables,
    ) {
        use crate::physics::rocket::{RocketEngine, RocketPerformance};
        (
            crate::physics::plant::TruthVehicle {
                reference_area_m2: 420.0,
                turboramjet_inlet_area_m2: 6.5,
                ramscramjet_inlet_area_m2: 24.0,
                rocket: RocketPerformance::new(RocketEngine::reference(0.1, 60.0)),
            },
            guidance_core::reference::tables().unwrap(),
        )
    }

    fn command(phi_trj: f64, phi_sj: f64, rocket: bool) -> guidance_core::Command {
        guidance_core::Command {
            tick: 0,
            phase: guidance_core::Phase::Cruise,
            alpha_rad: 0.05,
            turboramjet_throttle: phi_trj,
            ramscramjet_throttle: phi_sj,
            rocket_on: rocket,
            time_tag_periods: 0.0,
            faults: guidance_core::Faults::empty(),
            telemetry: guidance_core::Telemetry::default(),
        }
    }

    #[test]
    fn identity_truth_gives_the_nominal_plant_bit_for_bit_and_a_dispersion_changes_it() {
        use crate::physics::plant::{Plant, PlantState};
        let (veh, tables) = plant_parts();
        let planet = guidance_core::Planet::EARTH;
        let id = TruthDispersion::IDENTITY;
        let mut hot = TruthDispersion::IDENTITY;
        hot.cd_factor = 1.1;
        hot.ramscramjet_thrust_factor = 0.95;
        hot.wind = WindProfile {
            peak_m_s: 30.0,
            peak_altitude_m: 20_000.0,
            width_m: 5000.0,
        };
        for (y, c) in [
            (
                PlantState::initial(600.0, 0.1, 8000.0, 4.0e5),
                command(1.0, 0.0, false),
            ),
            (
                PlantState::initial(3000.0, 0.02, 24_000.0, 3.0e5),
                command(0.0, 0.8, false),
            ),
            (
                PlantState::initial(6500.0, 0.05, 60_000.0, 1.5e5),
                command(0.0, 0.3, true),
            ),
        ] {
            let nominal = Plant::new(&veh, &tables, &planet).eval(&y, &c);
            let same = Plant::new(&veh, &tables, &planet)
                .with_truth(Some(&TruthModel::new(&id)))
                .eval(&y, &c);
            assert_eq!(nominal, same);
            let other = Plant::new(&veh, &tables, &planet)
                .with_truth(Some(&TruthModel::new(&hot)))
                .eval(&y, &c);
            assert!(
                other.rates.speed_m_s < nominal.rates.speed_m_s,
                "more drag, less thrust"
            );
        }
    }

    #[test]
    fn a_tailwind_growing_with_height_slows_a_climbing_vehicle_through_the_air() {
        use crate::physics::plant::{Plant, PlantState};
        let (veh, tables) = plant_parts();
        let planet = guidance_core::Planet::EARTH;
        let mut d = TruthDispersion::IDENTITY;
        // Below the jet's peak: W' > 0 (tailwind growing with height).
        d.wind = WindProfile {
            peak_m_s: 30.0,
            peak_altitude_m: 12_000.0,
            width_m: 4000.0,
        };
        let y = PlantState::initial(300.0, 0.2, 10_000.0, 4.0e5);
        let c = command(1.0, 0.0, false);
        let n = Plant::new(&veh, &tables, &planet).eval(&y, &c);
        let w = Plant::new(&veh, &tables, &planet)
            .with_truth(Some(&TruthModel::new(&d)))
            .eval(&y, &c);
        let (wind, slope) = d.wind.value_slope(10_000.0);
        assert!(slope > 0.0 && wind > 0.0);
        let h_dot = 300.0 * 0.2f64.sin();
        let expect = n.rates.speed_m_s - slope * h_dot * 0.2f64.cos();
        assert!((w.rates.speed_m_s - expect).abs() < 1e-9);
        assert!(w.rates.gamma_rad > n.rates.gamma_rad);
        assert!(w.rates.range_m > n.rates.range_m);
    }

    #[test]
    fn wind_slope_matches_a_finite_difference() {
        let w = WindProfile {
            peak_m_s: 30.0,
            peak_altitude_m: 12_000.0,
            width_m: 4000.0,
        };
        let h = 13_100.0;
        let fd = w.value_slope(h + 0.5).0 - w.value_slope(h - 0.5).0;
        assert!((fd - w.value_slope(h).1).abs() < 1e-9);
        assert_eq!(w.value_slope(12_000.0).0, 30.0);
    }
}
