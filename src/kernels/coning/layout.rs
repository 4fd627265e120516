//! The record layouts of the coning kernel: the input and working record of one trajectory and
//! their flag bits, shared word for word with `shaders/coning.wgsl` (as the generated
//! [`wgsl_layout`]), and the record of a simulated sample that the host assembles.

/// The record of a simulated (`dualspin-sim`) sample, which the host assembles from the
/// energy-sink record and the trajectory's result ([`result_of`]): the energy-sink words,
/// [`COLUMNS`], then one flag word holding the energy-sink flags and [`flags`].
///
/// [`result_of`]: super::result_of
/// [`COLUMNS`]: sim_record::COLUMNS
/// [`flags`]: sim_record::flags
pub mod sim_record {
    use crate::model::dualspin::sim::Status;

    /// Columns after the energy-sink record, in the unit of T where time-like.
    pub const COLUMNS: [&str; 8] = [
        "T_lin",
        "P_lin",
        "T_fit",
        "T_37",
        "P_star",
        "T_over_Tfit",
        "rhs",
        "status",
    ];

    /// Flag bits added to the energy-sink flags (bits 0-3, 8-21, 24-26 are taken).
    pub mod flags {
        /// The simulated coning grows (T*_fit < 0, or the run diverged): the limit state.
        pub const SIM_GROWS: u32 = 1 << 4;
        /// The linear cubic has a root with a positive real part.
        pub const LIN_UNSTABLE: u32 = 1 << 5;
        /// Eq. 6 and the cubic disagree on stability.
        pub const EQ6_VS_LIN: u32 = 1 << 6;
        /// Eq. 6 and the simulation disagree (determined runs only).
        pub const EQ6_VS_SIM: u32 = 1 << 7;
        /// The cubic and the simulation disagree (determined runs only).
        pub const LIN_VS_SIM: u32 = 1 << 27;
        /// Limit state 2: not (0 < T*_fit < t_max).
        pub const FAIL_T_STAR: u32 = 1 << 28;
        /// The run could not measure T* (status undetermined).
        pub const UNDETERMINED: u32 = 1 << 29;
        /// The run hit the step cap (T*_fit from a partial window).
        pub const CAPPED: u32 = 1 << 30;
    }

    /// Status codes of the `status` column (0 ok, 1 capped, 2 undetermined, 3 diverged).
    pub fn status_code(s: Status) -> u32 {
        match s {
            Status::Ok => 0,
            Status::Capped => 1,
            Status::Undetermined => 2,
            Status::Diverged => 3,
        }
    }
}

/// Word offsets of the read-only input record of one trajectory.
pub mod input {
    /// The groups (f32): alpha, beta1, beta2, gamma, rho, r, sigma, eta.
    pub const GROUPS: usize = 0;
    /// `h/2`, `h`, `h/6` (f32).
    pub const H2: usize = 8;
    pub const H: usize = 9;
    pub const H6: usize = 10;
    /// RK4 steps per sample (u32, >= 1).
    pub const SUBSTEPS: usize = 11;
    /// Last sample of the planned run: the horizon or the step cap, whichever comes first (u32).
    pub const K_LAST: usize = 12;
    /// First sample of the planned fit window, `ceil(2 k_last / 5)` (u32).
    pub const K1_PRE: usize = 13;
    /// Centre of the sums' abscissa `j = k - centre` (u32).
    pub const CENTRE: usize = 14;
    /// `ln xi0` (f32).
    pub const Y0: usize = 15;
    /// Initial state `(th2, th3, du1, u2, u3, u4, u5)` (7 f32).
    pub const Y_INIT: usize = 16;
    /// The integrator, [`super::integrator`] (u32).
    pub const INTEGRATOR: usize = 23;
    /// Lawson's matrices, row-major 7x7 (f32; zero for RK4): the steady-spin Jacobian `L`, and
    /// the increments `A = phi1(hL) L`, `B = phi1(hL/2) L` of `e^{hL} = I + h A`,
    /// `e^{hL/2} = I + h/2 B`.
    pub const LIN: usize = 24;
    pub const INC: usize = 73;
    pub const HALF: usize = 122;
    /// Words per input record.
    pub const WORDS: usize = 171;
}

/// The codes of the input's `INTEGRATOR` word.
pub mod integrator {
    pub const RK4: u32 = 0;
    pub const LAWSON: u32 = 1;
}

/// Word offsets of the record (working state and result) of one trajectory.
pub mod rec {
    /// Flag bits, see [`super::flags`] (u32).
    pub const FLAGS: usize = 0;
    /// Sample index the integrator has reached in the current pass (u32).
    pub const K: usize = 1;
    /// RK4 steps taken since sample `K` (u32).
    pub const SUB: usize = 2;
    /// Integrator state (7 f32).
    pub const Y: usize = 3;
    /// Kahan compensation of the state (7 f32).
    pub const C: usize = 10;
    /// Raw phase `atan2(u3, u2)` of sample `K` (f32).
    pub const PREV_RAW: usize = 17;
    /// Unwrapping turns of sample `K` (i32).
    pub const TURNS: usize = 18;
    /// `ln(|w|/xi0)` of sample `K`, pass A (f32).
    pub const LW_PREV: usize = 19;
    /// Largest `th2² + th3²` over the samples of pass A (f32).
    pub const MAXB2: usize = 20;
    /// Last sample of the run, valid once stopped (u32).
    pub const K_STOP: usize = 21;
    /// First sample of the fit window: `k1_pre`, or `ceil(2 k_stop / 5)` after a growth stop (u32).
    pub const K1: usize = 22;
    /// Last sample pass B integrates to (u32).
    pub const KB_END: usize = 23;
    /// First sample `k >= 1` with `|lw| >= 1` (u32).
    pub const K_CROSS: usize = 24;
    /// `lw` at `K_CROSS - 1` and at `K_CROSS` (f32).
    pub const LW_C0: usize = 25;
    pub const LW_C1: usize = 26;
    /// `lw` and `phi` of sample `K1` as summed, so that the host can drop that sample when its
    /// f64 window rule (`sim.rs`) puts the boundary one sample later (f32).
    pub const LW_FIRST: usize = 27;
    pub const PHI_FIRST: usize = 28;
    /// The window sums as (hi, lo) pairs: `Σ lw`, `Σ j lw`, `Σ phi`, `Σ j phi` (8 f32).
    pub const SUMS: usize = 29;
    /// State at `K_STOP` (7 f32).
    pub const Y_STOP: usize = 37;
    /// RK4 steps taken, both passes (u32).
    pub const STEPS: usize = 44;
    /// Words per record.
    pub const WORDS: usize = 45;
}

const _: () = assert!(
    input::Y_INIT + 7 <= input::INTEGRATOR && input::HALF + 49 == input::WORDS,
    "input layout overflows"
);
const _: () = assert!(
    rec::Y_STOP + 7 <= rec::STEPS && rec::STEPS < rec::WORDS,
    "record layout overflows"
);

/// Bits of the `FLAGS` word.
pub mod flags {
    /// The record has been initialized from its input.
    pub const INIT: u32 = 1 << 0;
    /// Nothing left to do.
    pub const DONE: u32 = 1 << 1;
    /// Pass A has ended (`K_STOP` valid); pass B runs if `DONE` is not set.
    pub const STOPPED: u32 = 1 << 2;
    /// Stopped on growth: `|w| >= e² xi0`.
    pub const GREW: u32 = 1 << 3;
    /// The state became non-finite.
    pub const DIVERGED: u32 = 1 << 4;
    /// `K_CROSS`, `LW_C0`, `LW_C1` are valid.
    pub const CROSSED: u32 = 1 << 5;
    /// Pass B was needed.
    pub const RESTARTED: u32 = 1 << 6;
    /// `|w|` fell below 2^-100 at some sample: f32 underflow is near, treat the fit with care.
    pub const TINY: u32 = 1 << 7;
}

/// WGSL `const` declarations of the record layouts and flags, prepended to `coning.wgsl`.
pub fn wgsl_layout() -> String {
    let mut s =
        String::from("// Generated from src/kernels/coning/layout.rs: record layouts and flags.\n");
    let words = [
        ("IN_GROUPS", input::GROUPS),
        ("IN_H2", input::H2),
        ("IN_H", input::H),
        ("IN_H6", input::H6),
        ("IN_SUBSTEPS", input::SUBSTEPS),
        ("IN_K_LAST", input::K_LAST),
        ("IN_K1_PRE", input::K1_PRE),
        ("IN_CENTRE", input::CENTRE),
        ("IN_Y0", input::Y0),
        ("IN_Y_INIT", input::Y_INIT),
        ("IN_INTEGRATOR", input::INTEGRATOR),
        ("IN_LIN", input::LIN),
        ("IN_INC", input::INC),
        ("IN_HALF", input::HALF),
        ("LAWSON", integrator::LAWSON as usize),
        ("IN_WORDS", input::WORDS),
        ("R_FLAGS", rec::FLAGS),
        ("R_K", rec::K),
        ("R_SUB", rec::SUB),
        ("R_Y", rec::Y),
        ("R_C", rec::C),
        ("R_PREV_RAW", rec::PREV_RAW),
        ("R_TURNS", rec::TURNS),
        ("R_LW_PREV", rec::LW_PREV),
        ("R_MAXB2", rec::MAXB2),
        ("R_K_STOP", rec::K_STOP),
        ("R_K1", rec::K1),
        ("R_KB_END", rec::KB_END),
        ("R_K_CROSS", rec::K_CROSS),
        ("R_LW_C0", rec::LW_C0),
        ("R_LW_C1", rec::LW_C1),
        ("R_LW_FIRST", rec::LW_FIRST),
        ("R_PHI_FIRST", rec::PHI_FIRST),
        ("R_SUMS", rec::SUMS),
        ("R_Y_STOP", rec::Y_STOP),
        ("R_STEPS", rec::STEPS),
        ("R_WORDS", rec::WORDS),
    ];
    for (name, v) in words {
        s.push_str(&format!("const {name}: u32 = {v}u;\n"));
    }
    let bits = [
        ("F_INIT", flags::INIT),
        ("F_DONE", flags::DONE),
        ("F_STOPPED", flags::STOPPED),
        ("F_GREW", flags::GREW),
        ("F_DIVERGED", flags::DIVERGED),
        ("F_CROSSED", flags::CROSSED),
        ("F_RESTARTED", flags::RESTARTED),
        ("F_TINY", flags::TINY),
    ];
    for (name, v) in bits {
        s.push_str(&format!("const {name}: u32 = {v}u;\n"));
    }
    s
}
