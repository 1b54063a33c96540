//! The figures the paper publishes (Table 1, Eqs. 4.8 and 5.1, section 4), for side-by-side
//! comparison.

/// Table 1, mean relative error [%] of each of [`super::PAPER_AMPLITUDES`].
pub const TABLE1_ERROR_PCT: [f64; 13] = [
    96.688, 96.688, 92.303, 69.422, 54.543, 39.854, 25.229, 10.648, 4.568, 4.605, 6.718, 18.556, 32.827,
];
/// The best amplitude T_em'Amp [N m] (Eq. 4.8).
pub const BEST_AMPLITUDE: f64 = 3.2769;
/// Its mean relative error [%].
pub const BEST_ERROR_PCT: f64 = 4.568;
/// tau_HWA [s].
pub const TAU_HWA: f64 = 0.983;
/// s_EPS2HWA (Eq. 5.1).
pub const SCALING_COEFFICIENT: f64 = 0.7282;
/// Mean momentary error inside the excitation window [0, 125 ms] [%].
pub const EXCITATION_WINDOW_ERROR_PCT: f64 = 21.8;

/// The paper's Table 1 error for an amplitude of its grid, if it is one.
pub fn table1_error(amplitude: f64) -> Option<f64> {
    super::PAPER_AMPLITUDES
        .iter()
        .position(|&a| a == amplitude)
        .map(|i| TABLE1_ERROR_PCT[i])
}
