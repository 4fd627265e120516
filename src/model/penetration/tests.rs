//! Model-level tests of [`super::evaluate`]: the golden rows G1-G9 and the curve tables of
//! `tests/data/penetration_cases.md` (§4, §1), an independent time integration of the sphere's equation of
//! motion, the validation messages, and a no-panic sweep over hostile inputs.

use super::depth::{charters_summers_p_over_d, cour_palais_p_over_d, j_integral};
use super::*;

/// Diameter of the showcase sphere, 1/8 in (m).
const D: f64 = 3.175e-3;

fn rel(a: f64, b: f64) -> f64 {
    ((a - b) / b).abs()
}

fn inputs(target: Target, velocity: f64) -> Inputs {
    Inputs {
        projectile: Projectile::steel_sphere(D),
        target,
        velocity,
    }
}

fn options(locking: LockingMode, force: ForceModel, added_mass: AddedMass) -> Options {
    Options {
        locking,
        force,
        added_mass,
    }
}

// ---------------------------------------------------------------------------------------------
// Golden rows (tests/data/penetration_cases.md §4)

/// One row of the golden table.
struct Golden {
    id: &'static str,
    target: Target,
    velocity: f64,
    options: Options,
    eps_l: f64,
    b1: f64,
    b2: f64,
    p_s: f64,
    mu: f64,
    v0: f64,
    q_t: f64,
    q_t_over_d: f64,
}

fn golden_rows() -> [Golden; 9] {
    use AddedMass::{Included as Am, Neglected as NoAm};
    use ForceModel::{Cosine, Projected};
    use LockingMode::{Given, Impedance, Incompressible, Rigid};
    let (al24, al61) = (Target::AL_2024_T3, Target::AL_6061_T6);
    [
        Golden {
            id: "G1",
            target: al24,
            velocity: 5000.0,
            options: options(Impedance, Projected, Am),
            eps_l: 0.341239907553,
            b1: 0.457221679261,
            b2: 1.03523282104,
            p_s: 698516217.629,
            mu: 0.121658825803,
            v0: 4220.94459672,
            q_t: 0.0155221964856,
            q_t_over_d: 4.88888078287,
        },
        Golden {
            id: "G2",
            target: al24,
            velocity: 5000.0,
            options: options(Incompressible, Projected, Am),
            eps_l: 0.0,
            b1: 1.0,
            b2: 1.5,
            p_s: 1951391747.36,
            mu: 0.266082802548,
            v0: 3992.23586055,
            q_t: 0.0105480884147,
            q_t_over_d: 3.32223257154,
        },
        Golden {
            id: "G3",
            target: al24,
            velocity: 2000.0,
            options: options(Impedance, Projected, Am),
            eps_l: 0.191203429586,
            b1: 0.524110892747,
            b2: 1.07421679284,
            p_s: 893838274.125,
            mu: 0.139456895188,
            v0: 1658.75200817,
            q_t: 0.00893899854644,
            q_t_over_d: 2.81543261305,
        },
        Golden {
            id: "G4",
            target: al24,
            velocity: 8000.0,
            options: options(Impedance, Projected, NoAm),
            eps_l: 0.426484032145,
            b1: 0.431162551918,
            b2: 1.02310452374,
            p_s: 608972545.265,
            mu: 0.0,
            v0: 6667.35566641,
            q_t: 0.0171642332372,
            q_t_over_d: 5.40605771251,
        },
        Golden {
            id: "G5",
            target: al61,
            velocity: 3000.0,
            options: options(Rigid, Projected, Am),
            eps_l: 0.320170757737,
            b1: 0.46465782898,
            b2: 1.03904275358,
            p_s: 376424863.177,
            mu: 0.119997144433,
            v0: 2540.64171861,
            q_t: 0.0144921545458,
            q_t_over_d: 4.56445812465,
        },
        Golden {
            id: "G6",
            target: al24,
            velocity: 5000.0,
            options: options(Impedance, Cosine, Am),
            eps_l: 0.341239907553,
            b1: 0.457221679261,
            b2: 1.03523282104,
            p_s: 698516217.629,
            mu: 0.0811058838689,
            v0: 4501.54231529,
            q_t: 0.0249956845748,
            q_t_over_d: 7.872656559,
        },
        Golden {
            id: "G7",
            target: al24,
            velocity: 300.0,
            options: options(Incompressible, Projected, Am),
            eps_l: 0.0,
            b1: 1.0,
            b2: 1.5,
            p_s: 1951391747.36,
            mu: 0.266082802548,
            v0: 0.0,
            q_t: 0.00088694775087,
            q_t_over_d: 0.279353622321,
        },
        Golden {
            id: "G8",
            target: al24,
            velocity: 1000.0,
            options: options(Given(0.003), Projected, Am),
            eps_l: 0.003,
            b1: 0.858350093249,
            b2: 1.35963761839,
            p_s: 1853851883.06,
            mu: 0.228392198379,
            v0: 707.374730787,
            q_t: 0.00348517861221,
            q_t_over_d: 1.09769405109,
        },
        Golden {
            id: "G9",
            target: al61,
            velocity: 10000.0,
            options: options(Impedance, Cosine, NoAm),
            eps_l: 0.465577389653,
            b1: 0.420918535345,
            b2: 1.01890361182,
            p_s: 283692592.478,
            mu: 0.0,
            v0: 8999.14761066,
            q_t: 0.0376451695861,
            q_t_over_d: 11.8567463263,
        },
    ]
}

/// `got` matches `want` to `tol` relative, or exactly when `want` is 0 (the table's exact zeros).
fn matches(got: f64, want: f64, tol: f64) -> bool {
    if want == 0.0 {
        got == 0.0
    } else {
        rel(got, want) <= tol
    }
}

#[test]
fn golden_rows_g1_to_g9() {
    let mut worst = 0.0_f64;
    for g in golden_rows() {
        let out = evaluate(&inputs(g.target, g.velocity), &g.options).expect("valid golden row");
        let pairs = [
            ("eps_l", out.eps_l, g.eps_l),
            ("B1", out.b1, g.b1),
            ("B2", out.b2, g.b2),
            ("p_s", out.p_s, g.p_s),
            ("mu", out.mu, g.mu),
            ("v0", out.v0, g.v0),
            ("q_t", out.q_t, g.q_t),
            ("q_t/D", out.q_t_over_d, g.q_t_over_d),
        ];
        for (name, got, want) in pairs {
            assert!(
                matches(got, want, 1e-9),
                "{} {name}: got {got:e}, want {want:e}",
                g.id
            );
            if want != 0.0 {
                worst = worst.max(rel(got, want));
            }
        }
        assert_eq!(out.shallow_stop, g.id == "G7", "{} shallow_stop", g.id);
        let rho_l = g.target.density / (1.0 - g.eps_l);
        assert!(rel(out.rho_l, rho_l) < 1e-9, "{} rho_l", g.id);
    }
    // The printed golden values carry 12 significant digits; the match is at that level.
    assert!(worst < 1e-10, "worst golden relative error {worst:e}");
}

#[test]
fn golden_g1_particle_velocity_and_sphere_mode() {
    let i = inputs(Target::AL_2024_T3, 5000.0);
    let g1 = evaluate(&i, &Options::default()).expect("G1");
    let u_p = g1.u_p.expect("impedance mode has a particle velocity");
    assert!(rel(u_p, 3345.7047392) < 1e-9, "G1 u_p = {u_p}");
    let sphere = Options {
        locking: LockingMode::Sphere,
        ..Options::default()
    };
    let u_p = evaluate(&i, &sphere).expect("sphere").u_p.expect("u_p");
    assert!(rel(u_p, 1970.5365204) < 1e-9, "sphere u_p = {u_p}");
}

#[test]
fn closed_form_identities_of_design_section_0() {
    // q_t = q0 + (M_e/(2 A K)) ln(1 + K v0^2/p_s) and the combined one-line q_t/D formula.
    for g in golden_rows() {
        if g.options.force != ForceModel::Projected || g.id == "G7" {
            continue;
        }
        let out = evaluate(&inputs(g.target, g.velocity), &g.options).expect("golden");
        let k = g.target.density * out.b2;
        let rho_p = Projectile::STEEL_DENSITY;
        let deep = rho_p * D * (1.0 + out.mu) / (3.0 * k) * (k * out.v0.powi(2) / out.p_s).ln_1p();
        assert!(rel(0.5 * D + deep, out.q_t) < 1e-12, "{} deep form", g.id);
        let one_line = 0.5 * (1.0 - (1.0 + out.mu) * j_integral(1.0, out.mu))
            + (1.0 + out.mu) * rho_p / (3.0 * k) * (k * g.velocity.powi(2) / out.p_s).ln_1p();
        assert!(
            rel(one_line, out.q_t_over_d) < 1e-12,
            "{} one-line form",
            g.id
        );
    }
}

// ---------------------------------------------------------------------------------------------
// Curve tables (tests/data/penetration_cases.md §1)

/// One printed row of a §1 table: V (km/s), u_p (km/s), eps_l, rho_l, B1, B2, p_s (GPa), then
/// q_t/D default, incompressible, their ratio, no AM, cosine, lock=rigid, Cour-Palais P/d,
/// Charters-Summers P/d.
type CurveRow = [f64; 15];

/// Decimals printed in each column of [`CurveRow`].
const CURVE_DECIMALS: [i32; 15] = [0, 3, 4, 0, 4, 4, 4, 3, 3, 3, 3, 3, 3, 3, 3];

#[rustfmt::skip]
const CURVE_2024: [CurveRow; 10] = [
    [0.5, 0.350, 0.0604, 2964.0, 0.6468, 1.1663, 1.2087, 0.641, 0.491, 1.306, 0.581, 0.667, 0.668, 0.529, 0.964],
    [1.0, 0.694, 0.1109, 3132.0, 0.5844, 1.1168, 1.0501, 1.495, 1.059, 1.412, 1.325, 1.810, 1.561, 0.839, 1.531],
    [2.0, 1.369, 0.1912, 3443.0, 0.5241, 1.0742, 0.8938, 2.815, 1.942, 1.450, 2.499, 4.005, 2.922, 1.332, 2.430],
    [3.0, 2.034, 0.2527, 3727.0, 0.4922, 1.0543, 0.8050, 3.707, 2.537, 1.461, 3.305, 5.636, 3.831, 1.746, 3.184],
    [4.0, 2.692, 0.3014, 3987.0, 0.4717, 1.0428, 0.7441, 4.368, 2.976, 1.467, 3.906, 6.879, 4.499, 2.115, 3.858],
    [5.0, 3.346, 0.3412, 4228.0, 0.4572, 1.0352, 0.6985, 4.889, 3.322, 1.472, 4.383, 7.873, 5.024, 2.454, 4.476],
    [6.0, 3.997, 0.3744, 4452.0, 0.4464, 1.0300, 0.6626, 5.319, 3.607, 1.475, 4.778, 8.697, 5.455, 2.771, 5.055],
    [7.0, 4.645, 0.4024, 4660.0, 0.4380, 1.0261, 0.6334, 5.683, 3.849, 1.477, 5.114, 9.400, 5.820, 3.071, 5.602],
    [8.0, 5.292, 0.4265, 4856.0, 0.4312, 1.0231, 0.6090, 6.000, 4.059, 1.478, 5.406, 10.012, 6.135, 3.357, 6.123],
    [10.0, 6.583, 0.4657, 5212.0, 0.4209, 1.0189, 0.5703, 6.529, 4.411, 1.480, 5.895, 11.037, 6.661, 3.895, 7.106],
];

#[rustfmt::skip]
const CURVE_6061: [CurveRow; 10] = [
    [0.5, 0.352, 0.0605, 2877.0, 0.6465, 1.1661, 0.7201, 0.873, 0.610, 1.431, 0.780, 0.945, 0.919, 0.574, 0.993],
    [1.0, 0.699, 0.1111, 3041.0, 0.5841, 1.1166, 0.6015, 1.948, 1.284, 1.517, 1.723, 2.510, 2.045, 0.912, 1.577],
    [2.0, 1.378, 0.1915, 3343.0, 0.5239, 1.0741, 0.4901, 3.439, 2.243, 1.534, 3.057, 5.118, 3.580, 1.448, 2.503],
    [3.0, 2.047, 0.2530, 3618.0, 0.4920, 1.0543, 0.4300, 4.407, 2.866, 1.538, 3.936, 6.927, 4.564, 1.897, 3.280],
    [4.0, 2.710, 0.3017, 3871.0, 0.4716, 1.0427, 0.3902, 5.115, 3.321, 1.540, 4.584, 8.275, 5.279, 2.298, 3.974],
    [5.0, 3.367, 0.3414, 4104.0, 0.4572, 1.0352, 0.3613, 5.670, 3.677, 1.542, 5.096, 9.342, 5.837, 2.666, 4.611],
    [6.0, 4.022, 0.3745, 4321.0, 0.4464, 1.0299, 0.3390, 6.127, 3.970, 1.543, 5.517, 10.223, 6.293, 3.011, 5.207],
    [7.0, 4.674, 0.4025, 4524.0, 0.4379, 1.0261, 0.3212, 6.513, 4.219, 1.544, 5.875, 10.971, 6.678, 3.337, 5.771],
    [8.0, 5.325, 0.4265, 4713.0, 0.4312, 1.0231, 0.3065, 6.848, 4.434, 1.544, 6.185, 11.620, 7.010, 3.648, 6.308],
    [10.0, 6.622, 0.4656, 5058.0, 0.4209, 1.0189, 0.2837, 7.406, 4.795, 1.545, 6.703, 12.704, 7.563, 4.233, 7.320],
];

/// Recompute every column of a §1 row for `target` (Brinell hardness `brinell`, Cour-Palais only).
fn curve_row(target: Target, brinell: f64, v_km_s: f64) -> CurveRow {
    use AddedMass::{Included, Neglected};
    use ForceModel::{Cosine, Projected};
    use LockingMode::{Impedance, Incompressible, Rigid};
    let i = inputs(target, 1000.0 * v_km_s);
    let q = |o: Options| evaluate(&i, &o).expect("valid curve point").q_t_over_d;
    let default = evaluate(&i, &Options::default()).expect("valid curve point");
    let incompressible = q(options(Incompressible, Projected, Included));
    let rho_p = Projectile::STEEL_DENSITY;
    let (rho, e, v) = (target.density, target.youngs_modulus, i.velocity);
    [
        v_km_s,
        default.u_p.expect("impedance u_p") / 1000.0,
        default.eps_l,
        default.rho_l,
        default.b1,
        default.b2,
        default.p_s / 1e9,
        default.q_t_over_d,
        incompressible,
        default.q_t_over_d / incompressible,
        q(options(Impedance, Projected, Neglected)),
        q(options(Impedance, Cosine, Included)),
        q(options(Rigid, Projected, Included)),
        cour_palais_p_over_d(D, brinell, rho_p, rho, e, v),
        charters_summers_p_over_d(rho_p, rho, e, v),
    ]
}

fn check_curve_table(name: &str, target: Target, brinell: f64, table: &[CurveRow]) {
    const COLUMNS: [&str; 15] = [
        "V",
        "u_p",
        "eps_l",
        "rho_l",
        "B1",
        "B2",
        "p_s",
        "default",
        "incompr.",
        "ratio",
        "no AM",
        "cosine",
        "rigid",
        "Cour-Palais",
        "Charters-Summers",
    ];
    for row in table {
        let got = curve_row(target, brinell, row[0]);
        for (col, (&want, &decimals)) in row.iter().zip(&CURVE_DECIMALS).enumerate() {
            // Half a unit in the last printed digit, plus a hair for binary rounding.
            let tol = 0.5 * 10f64.powi(-decimals) * (1.0 + 1e-6);
            assert!(
                (got[col] - want).abs() <= tol,
                "{name} V = {} km/s, {}: got {}, table {want}",
                row[0],
                COLUMNS[col],
                got[col]
            );
        }
    }
}

#[test]
fn curve_table_al_2024_t3() {
    check_curve_table("2024-T3", Target::AL_2024_T3, 120.0, &CURVE_2024);
}

#[test]
fn curve_table_al_6061_t6() {
    check_curve_table("6061-T6", Target::AL_6061_T6, 95.0, &CURVE_6061);
}

#[test]
fn steady_cavity_pressure_of_design_check_5() {
    // docs/penetration.md §8 check 5 (2024-T3): p_s + rho B2 V^2 in GPa for the locking modes
    // impedance, rigid, sphere and incompressible, printed to 4 significant digits.
    use LockingMode::{Impedance, Incompressible, Rigid, Sphere};
    #[rustfmt::skip]
    let table: [(f64, [f64; 4]); 6] = [
        (0.5, [2.021, 1.920, 2.905, 2.996]),
        (1.0, [4.160, 4.009, 5.423, 6.129]),
        (2.0, [12.86, 12.56, 14.56, 18.66]),
        (3.0, [27.23, 26.76, 29.05, 39.55]),
        (5.0, [72.78, 71.94, 74.32, 106.4]),
        (8.0, [183.0, 181.6, 184.0, 269.3]),
    ];
    for (v_km_s, row) in table {
        let v = 1000.0 * v_km_s;
        for (mode, want) in [Impedance, Rigid, Sphere, Incompressible]
            .into_iter()
            .zip(row)
        {
            let o = Options {
                locking: mode,
                ..Options::default()
            };
            let out = evaluate(&inputs(Target::AL_2024_T3, v), &o).expect("valid");
            let p = (out.p_s + Target::AL_2024_T3.density * out.b2 * v * v) / 1e9;
            let tol = 0.5 * 10f64.powf(want.log10().floor() - 3.0) * (1.0 + 1e-6);
            assert!(
                (p - want).abs() <= tol,
                "{mode:?} at {v_km_s} km/s: {p} GPa vs {want}"
            );
        }
    }
}

// ---------------------------------------------------------------------------------------------
// Independent time integration of the equation of motion (design §5, §8 check 2)

/// Integrate `M q_ddot = -F(q, q_dot, q_ddot)` in time with classical RK4 from `q = 0`,
/// `q_dot = V` until `q_dot = 0`, and return `q_t`.
///
/// The force is written directly from design §5.1 (projected: `F = s(q) p(t)` with the cap area
/// `s = pi (2Rq - q^2)`) and §5.3 (cosine: the `theta`-integrated resultant with
/// `c = max(0, 1 - q/R)`), solved for `q_ddot` because the B1 term contains it. It shares no
/// code with `depth`: different variable (time, not depth), different force expressions.
fn time_integrated_depth(i: &Inputs, o: &Options, out: &Outputs) -> f64 {
    let d = i.projectile.diameter;
    let r = 0.5 * d;
    let area = PI * r * r;
    let mass = i.projectile.density() * PI * d.powi(3) / 6.0;
    let rho = i.target.density;
    let b1_rho_r = if o.added_mass == AddedMass::Included {
        rho * out.b1 * r
    } else {
        0.0
    };
    let k = rho * out.b2;
    let accel = |q: f64, qd: f64| -> f64 {
        match o.force {
            ForceModel::Projected => {
                let s = if q < r {
                    PI * (2.0 * r * q - q * q)
                } else {
                    area
                };
                -s * (out.p_s + k * qd * qd) / (mass + b1_rho_r * s)
            }
            ForceModel::Cosine => {
                let c = (1.0 - q / r).max(0.0);
                let push = out.p_s * (1.0 - c * c) + 0.5 * k * qd * qd * (1.0 - c.powi(4));
                -area * push / (mass + 2.0 / 3.0 * b1_rho_r * area * (1.0 - c.powi(3)))
            }
        }
    };
    let step = |(q, qd): (f64, f64), h: f64| {
        let (k1q, k1v) = (qd, accel(q, qd));
        let (k2q, k2v) = (
            qd + 0.5 * h * k1v,
            accel(q + 0.5 * h * k1q, qd + 0.5 * h * k1v),
        );
        let (k3q, k3v) = (
            qd + 0.5 * h * k2v,
            accel(q + 0.5 * h * k2q, qd + 0.5 * h * k2v),
        );
        let (k4q, k4v) = (qd + h * k3v, accel(q + h * k3q, qd + h * k3v));
        (
            q + h / 6.0 * (k1q + 2.0 * k2q + 2.0 * k3q + k4q),
            qd + h / 6.0 * (k1v + 2.0 * k2v + 2.0 * k3v + k4v),
        )
    };
    // 1000 steps per transit time of the radius at the impact speed.
    let dt = r / i.velocity / 1000.0;
    let mut state = (0.0, i.velocity);
    loop {
        let next = step(state, dt);
        if next.1 > 0.0 {
            state = next;
            continue;
        }
        // The speed crosses 0 within this step (the deceleration is >= A p_s/M' > 0 there):
        // bisect the partial step length for q_dot = 0.
        let (mut lo, mut hi) = (0.0, dt);
        for _ in 0..100 {
            let mid = 0.5 * (lo + hi);
            if step(state, mid).1 > 0.0 {
                lo = mid;
            } else {
                hi = mid;
            }
        }
        return step(state, 0.5 * (lo + hi)).0;
    }
}

/// Agreement required between `evaluate` and [`time_integrated_depth`]; the measured worst case
/// over the sweep below and the golden rows is 1.5e-12 (RK4 with 1000 steps per `R/V`).
const ODE_TOLERANCE: f64 = 1e-10;

#[test]
fn closed_form_agrees_with_time_integration() {
    use AddedMass::{Included, Neglected};
    use ForceModel::{Cosine, Projected};
    use LockingMode::{Impedance, Incompressible};
    let mut stops = 0;
    for target in [Target::AL_2024_T3, Target::AL_6061_T6] {
        for v in [100.0, 300.0, 700.0, 1500.0, 3000.0, 5000.0, 10_000.0] {
            for o in [
                options(Impedance, Projected, Included),
                options(Impedance, Projected, Neglected),
                options(Incompressible, Projected, Included),
                options(Impedance, Cosine, Included),
                options(Incompressible, Cosine, Neglected),
            ] {
                let i = inputs(target, v);
                let out = evaluate(&i, &o).expect("valid");
                let q_t = time_integrated_depth(&i, &o, &out);
                let err = rel(out.q_t, q_t);
                assert!(
                    err < ODE_TOLERANCE,
                    "V = {v}, {o:?}: closed {} vs ODE {q_t}",
                    out.q_t
                );
                stops += usize::from(out.shallow_stop);
            }
        }
    }
    assert!(
        stops >= 4,
        "the sweep must include shallow-phase stops ({stops})"
    );
}

#[test]
fn golden_rows_agree_with_time_integration() {
    for g in golden_rows() {
        let i = inputs(g.target, g.velocity);
        let out = evaluate(&i, &g.options).expect("golden");
        let q_t = time_integrated_depth(&i, &g.options, &out);
        assert!(
            rel(q_t, g.q_t) < ODE_TOLERANCE,
            "{}: ODE {q_t} vs golden {}",
            g.id,
            g.q_t
        );
    }
}

// ---------------------------------------------------------------------------------------------
// Model properties

#[test]
fn no_size_effect_and_mass_input() {
    let base = evaluate(&inputs(Target::AL_2024_T3, 5000.0), &Options::default()).expect("G1");
    for d in [1e-4_f64, 0.01, 1.0] {
        let mass = Projectile::STEEL_DENSITY * PI * d.powi(3) / 6.0;
        let i = Inputs {
            projectile: Projectile {
                diameter: d,
                mass: ProjectileMass::Mass(mass),
                ..Projectile::steel_sphere(d)
            },
            ..inputs(Target::AL_2024_T3, 5000.0)
        };
        let out = evaluate(&i, &Options::default()).expect("valid");
        assert!(
            rel(out.q_t_over_d, base.q_t_over_d) < 1e-12,
            "q_t/D at D = {d}"
        );
        assert!(rel(out.q_t, base.q_t_over_d * d) < 1e-12, "q_t at D = {d}");
    }
}

#[test]
fn shear_modulus_default_and_irrelevance_when_fully_plastic() {
    let g = Target::AL_2024_T3.youngs_modulus / 3.0;
    let explicit = Target {
        shear_modulus: Some(g),
        ..Target::AL_2024_T3
    };
    let o = Options::default();
    let a = evaluate(&inputs(Target::AL_2024_T3, 5000.0), &o).expect("default G");
    let b = evaluate(&inputs(explicit, 5000.0), &o).expect("explicit G");
    assert_eq!(a, b, "G = E/3 by default");
    // eps_l > x_b: p_s and q_t contain neither E nor G (the abstract's parameter list).
    let stiff = Target {
        youngs_modulus: 2.0 * Target::AL_2024_T3.youngs_modulus,
        ..Target::AL_2024_T3
    };
    let c = evaluate(&inputs(stiff, 5000.0), &o).expect("stiff");
    assert_eq!(a.q_t, c.q_t, "E does not enter the plastic-shell branch");
    // In the elastic-zone branch (G8) it does.
    let given = Options {
        locking: LockingMode::Given(0.003),
        ..o
    };
    let g8 = evaluate(&inputs(Target::AL_2024_T3, 1000.0), &given).expect("G8");
    let g8_stiff = evaluate(&inputs(stiff, 1000.0), &given).expect("G8 stiff");
    assert!(g8_stiff.p_s > g8.p_s, "elastic zone stiffens with G");
}

#[test]
fn compressible_deeper_than_incompressible() {
    // tests/data/penetration_cases.md §1: 1.3-1.55x deeper over 0.5-10 km/s.
    for target in [Target::AL_2024_T3, Target::AL_6061_T6] {
        for v in [500.0, 2000.0, 10_000.0] {
            let i = inputs(target, v);
            let c = evaluate(&i, &Options::default()).expect("compressible");
            let incompressible = Options {
                locking: LockingMode::Incompressible,
                ..Options::default()
            };
            let n = evaluate(&i, &incompressible).expect("incompressible");
            let ratio = c.q_t / n.q_t;
            assert!((1.3..1.55).contains(&ratio), "ratio {ratio} at {v}");
        }
    }
}

// ---------------------------------------------------------------------------------------------
// Validation (every error by its message)

fn error_of(i: &Inputs, o: &Options) -> String {
    match evaluate(i, o) {
        Ok(out) => panic!("expected an error, got {out:?}"),
        Err(e) => e.to_string(),
    }
}

#[test]
fn input_field_errors() {
    type Edit = fn(&mut Inputs);
    let cases: [(Edit, &str); 22] = [
        (
            |i| i.projectile.diameter = 0.0,
            "projectile.diameter: 0: must be > 0",
        ),
        (
            |i| i.projectile.diameter = f64::NAN,
            "projectile.diameter: NaN: must be a finite number",
        ),
        (
            |i| i.projectile.mass = ProjectileMass::Density(-1.0),
            "projectile.density: -1: must be > 0",
        ),
        (
            |i| i.projectile.mass = ProjectileMass::Density(f64::INFINITY),
            "projectile.density: inf: must be a finite number",
        ),
        (
            |i| i.projectile.mass = ProjectileMass::Mass(0.0),
            "projectile.mass: 0: must be > 0",
        ),
        (
            |i| i.projectile.mass = ProjectileMass::Mass(f64::NAN),
            "projectile.mass: NaN: must be a finite number",
        ),
        (
            |i| i.projectile.c0 = -4570.0,
            "projectile.c0: -4570: must be > 0",
        ),
        (|i| i.projectile.s = 0.0, "projectile.s: 0: must be > 0"),
        (|i| i.target.density = 0.0, "target.density: 0: must be > 0"),
        (
            |i| i.target.density = f64::NEG_INFINITY,
            "target.density: -inf: must be a finite number",
        ),
        (
            |i| i.target.yield_stress = -345e6,
            "target.yield_stress: -345000000: must be > 0",
        ),
        (
            |i| i.target.youngs_modulus = 0.0,
            "target.youngs_modulus: 0: must be > 0",
        ),
        (
            |i| i.target.tangent_modulus = -1.0,
            "target.tangent_modulus: -1: must be >= 0",
        ),
        (
            |i| i.target.tangent_modulus = f64::NAN,
            "target.tangent_modulus: NaN: must be a finite number",
        ),
        (
            |i| i.target.shear_modulus = Some(0.0),
            "target.shear_modulus: 0: must be > 0",
        ),
        (
            |i| i.target.shear_modulus = Some(f64::INFINITY),
            "target.shear_modulus: inf: must be a finite number",
        ),
        (|i| i.target.c0 = 0.0, "target.c0: 0: must be > 0"),
        (|i| i.target.s = -1.338, "target.s: -1.338: must be > 0"),
        (
            |i| i.target.s = f64::NAN,
            "target.s: NaN: must be a finite number",
        ),
        (|i| i.velocity = 0.0, "velocity: 0: must be > 0"),
        (|i| i.velocity = -5000.0, "velocity: -5000: must be > 0"),
        (
            |i| i.velocity = f64::INFINITY,
            "velocity: inf: must be a finite number",
        ),
    ];
    for (edit, message) in cases {
        let mut i = inputs(Target::AL_2024_T3, 5000.0);
        edit(&mut i);
        assert_eq!(error_of(&i, &Options::default()), message, "message");
    }
    // Et = 0 (perfectly plastic) is allowed.
    let mut i = inputs(Target::AL_2024_T3, 5000.0);
    i.target.tangent_modulus = 0.0;
    assert!(evaluate(&i, &Options::default()).is_ok(), "Et = 0 is valid");
}

#[test]
fn locking_strain_errors() {
    let i = inputs(Target::AL_2024_T3, 5000.0);
    for (eps, shown) in [
        (1.0, "1"),
        (-0.1, "-0.1"),
        (f64::NAN, "NaN"),
        (f64::INFINITY, "inf"),
    ] {
        let o = Options {
            locking: LockingMode::Given(eps),
            ..Options::default()
        };
        let want =
            format!("options.locking: Given({shown}): eps_l must be a finite number in [0, 1)");
        assert_eq!(error_of(&i, &o), want, "Given({eps})");
    }
    let o = Options {
        locking: LockingMode::Given(0.0),
        ..Options::default()
    };
    assert!(
        evaluate(&i, &o).is_ok(),
        "Given(0) is the incompressible state"
    );

    // A Hugoniot slope below 1 lets u_p/(C0 + S u_p) reach 1 at high speed.
    let soft = Target {
        s: 0.5,
        ..Target::AL_2024_T3
    };
    let rigid = Options {
        locking: LockingMode::Rigid,
        ..Options::default()
    };
    let v = 20_000.0;
    let eps = v / (soft.c0 + soft.s * v);
    let want = format!(
        "target.s: the Rigid locking state gives eps_l = {eps}: must be < 1 \
         (a Hugoniot slope S < 1 cannot lock at this speed)"
    );
    assert_eq!(error_of(&inputs(soft, v), &rigid), want, "eps_l >= 1");
}

#[test]
fn overflow_errors() {
    let suffix = "not representable; the inputs' magnitudes overflow or underflow f64 \
                  arithmetic (check their units)";
    // Impedance match: rho_p Sp V^2 overflows.
    let huge = inputs(Target::AL_2024_T3, 1e200);
    assert_eq!(
        error_of(&huge, &Options::default()),
        format!("u_p: inf: {suffix}"),
        "u_p"
    );
    // Rigid locking survives, but K V^2 overflows in the deep phase.
    let rigid = Options {
        locking: LockingMode::Rigid,
        ..Options::default()
    };
    assert_eq!(error_of(&huge, &rigid), format!("v0: inf: {suffix}"), "v0");
    // A mass on a vanishing diameter: D^3 underflows to 0.
    let mut tiny = inputs(Target::AL_2024_T3, 5000.0);
    tiny.projectile.diameter = 1e-200;
    tiny.projectile.mass = ProjectileMass::Mass(1.0);
    let want = format!("projectile density 6M/(pi D^3): inf: {suffix}");
    assert_eq!(error_of(&tiny, &Options::default()), want, "rho_p");
}

#[test]
fn no_panic_on_hostile_inputs() {
    type Edit = fn(&mut Inputs, f64);
    let fields: [Edit; 12] = [
        |i, x| i.projectile.diameter = x,
        |i, x| i.projectile.mass = ProjectileMass::Density(x),
        |i, x| i.projectile.mass = ProjectileMass::Mass(x),
        |i, x| i.projectile.c0 = x,
        |i, x| i.projectile.s = x,
        |i, x| i.target.density = x,
        |i, x| i.target.yield_stress = x,
        |i, x| i.target.youngs_modulus = x,
        |i, x| i.target.tangent_modulus = x,
        |i, x| i.target.shear_modulus = Some(x),
        |i, x| i.target.c0 = x,
        |i, x| i.target.s = x,
    ];
    let values = [
        -1.0,
        0.0,
        1e-300,
        1e-9,
        0.3,
        1.0,
        1e9,
        1e300,
        f64::INFINITY,
        f64::NAN,
    ];
    let lockings = [
        LockingMode::Impedance,
        LockingMode::Rigid,
        LockingMode::Sphere,
        LockingMode::Incompressible,
        LockingMode::Given(0.5),
    ];
    let mut accepted = 0;
    for edit in fields {
        for x in values {
            for v in [1e-6, 5000.0, 1e6] {
                let mut i = inputs(Target::AL_2024_T3, v);
                edit(&mut i, x);
                for locking in lockings {
                    for force in [ForceModel::Projected, ForceModel::Cosine] {
                        let o = options(locking, force, AddedMass::Included);
                        if let Ok(out) = evaluate(&i, &o) {
                            accepted += 1;
                            let all = [out.eps_l, out.rho_l, out.b1, out.b2, out.p_s, out.mu];
                            assert!(all.iter().all(|x| x.is_finite()), "finite {out:?}");
                            assert!(out.q_t.is_finite() && out.q_t >= 0.0, "q_t {out:?}");
                            assert!((0.0..1.0).contains(&out.eps_l), "eps_l {out:?}");
                        }
                    }
                }
            }
        }
    }
    assert!(
        accepted > 1000,
        "the sweep should mostly exercise valid inputs ({accepted})"
    );
}
