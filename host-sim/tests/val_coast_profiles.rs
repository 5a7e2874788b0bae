//! The kernel coast predictor's standard profiles (`guidance_core::coast`) against the host's
//! US76 atmosphere (`host_sim::physics::atmosphere::us76`), which they were generated from, and
//! the interpolation error of the predictor's density between its 1-km nodes.

use guidance_core::coast::{
    std_ln_density, std_speed_of_sound_m_s, STD_LN_DENSITY, STD_PROFILE_BASE_M, STD_PROFILE_STEP_M,
    STD_SPEED_OF_SOUND_M_S,
};
use host_sim::physics::atmosphere::us76;

#[test]
fn val_coast_profiles_match_us76_at_the_nodes() {
    for (k, (ln_rho, a)) in STD_LN_DENSITY
        .iter()
        .zip(STD_SPEED_OF_SOUND_M_S.iter())
        .enumerate()
    {
        let h = STD_PROFILE_BASE_M + STD_PROFILE_STEP_M * k as f64;
        let air = us76(h);
        assert!(
            (air.density_kg_m3.ln() - ln_rho).abs() < 1e-6,
            "ln rho at {h} m"
        );
        assert!((air.speed_of_sound_m_s - a).abs() < 0.006, "a at {h} m");
    }
}

#[test]
fn val_coast_density_interpolation_error_is_below_three_tenths_of_a_percent() {
    // Every 100 m from 20 to 120 km: the density ratio the predictor flies against US76's.
    let ln0 = us76(54_000.0).density_kg_m3.ln();
    let mut worst: f64 = 0.0;
    for i in 0..=1000 {
        let h = 20_000.0 + 100.0 * f64::from(i);
        let exact = us76(h).density_kg_m3.ln() - ln0;
        let onboard = std_ln_density(h) - std_ln_density(54_000.0);
        worst = worst.max((exact - onboard).abs());
        let da = (us76(h).speed_of_sound_m_s - std_speed_of_sound_m_s(h)).abs();
        assert!(da < 1.0, "a at {h} m off by {da}");
    }
    assert!(worst < 3e-3, "worst ln rho error {worst}");
}
