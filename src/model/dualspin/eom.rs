//! Equations of motion of the dual-spin spacecraft with a flexible bearing bushing, f64 reference.
//!
//! Role: the right-hand side `x' = f(x)` of `docs/dualspin.md` §3 (Kane's method evaluated
//! numerically: a 5×5 mass matrix and a forcing vector, solved without pivoting), the paper's
//! bending-linearized variant of §3a as a second, independent implementation, and the invariants
//! of §4 (|H|, K + V and its power balance) for tests.
//!
//! Units: nondimensional, `J = 1`, `Omega = 1`, time `tau = Omega t`; rates in units of Omega,
//! inertias in units of J, angles in radians. The state is
//! `x = (th2, th3, u1, u2, u3, u4, u5)` with `u1..u3 = omega^A . c_i` and `u4, u5 = th2', th3'`.
//!
//! This is the f64 oracle that the f32 twin mirrors operation by operation, so the right-hand side
//! is plain scalar arithmetic in a fixed order. It must not do I/O, allocate, branch on the state or
//! validate inputs: the groups are checked by the study (`0 <= gamma < beta2 (1 - beta2)`).

/// A 3-vector in c-coordinates (c1 = axis of symmetry of the platform).
type V3 = [f64; 3];

/// The state `(th2, th3, u1, u2, u3, u4, u5)`; see the module docs.
pub type State = [f64; 7];

/// The nondimensional groups of the paper (Eqs. 2-4) plus `gamma = M a b / J` (§2): `f64` in
/// the models, `f32` in the coning kernel's input (`kernels::coning::Groups32`).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Groups<F = f64> {
    /// `I / J = (A1 + B1) / J`, axial over transverse inertia.
    pub alpha: F,
    /// `B1 / J`, rotor axial inertia.
    pub beta1: F,
    /// `[B2 + M b (a + b)] / J`.
    pub beta2: F,
    /// `M a b / J`, the one extra group the full model needs (§2); 0 puts the hinge at a mass centre.
    pub gamma: F,
    /// `s / Omega`, the platform spin rate.
    pub rho: F,
    /// Apportioning factor: the bushing spins at `r Omega` relative to the platform.
    pub r: F,
    /// `k / (J Omega^2)`, bending stiffness.
    pub sigma: F,
    /// `c / (J Omega)`, bending damping.
    pub eta: F,
}

impl<F: Copy> Groups<F> {
    /// Each group through `f`, in the field order.
    pub fn map<G: Copy>(self, f: impl Fn(F) -> G) -> Groups<G> {
        Groups::from_array(self.to_array().map(f))
    }

    /// The groups in the field order.
    pub fn to_array(self) -> [F; 8] {
        [
            self.alpha, self.beta1, self.beta2, self.gamma, self.rho, self.r, self.sigma, self.eta,
        ]
    }

    /// The groups from an array in the field order.
    pub fn from_array(a: [F; 8]) -> Self {
        let [alpha, beta1, beta2, gamma, rho, r, sigma, eta] = a;
        Self {
            alpha,
            beta1,
            beta2,
            gamma,
            rho,
            r,
            sigma,
            eta,
        }
    }
}

/// Anything that gives `x' = f(x)` for the integrator (exact or bending-linearized model).
pub trait Dynamics {
    /// The time derivative of the state, in units of Omega.
    fn rhs(&self, x: &State) -> State;
}

/// The exact model of §3 for one realization of the groups (§2).
///
/// Only the hinge-point quantities A1, A2 + M a², B1, B2 + M b² and M a b matter, so the
/// canonical realization of §2 is as good as any physical one.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ExactModel {
    a1: f64,
    a2: f64,
    b1: f64,
    b2: f64,
    m: f64,
    a: f64,
    b: f64,
    r: f64,
    sigma: f64,
    eta: f64,
}

/// Angular velocities and bushing axes at one state (§3 step 1).
struct Kinematics {
    d1: V3,
    d3: V3,
    w_a: V3,
    w_c: V3,
    w_d: V3,
    w_b: V3,
}

/// Partial angular velocities of A and B and partial velocities of the reduced mass (§3 steps 2-3).
struct Partials {
    w_a: [V3; 5],
    w_b: [V3; 5],
    v: [V3; 5],
}

impl ExactModel {
    /// Builds the canonical realization of §2: `a = b = 1/2` and `M = 4 gamma` when gamma > 0,
    /// else `a = 1`, `b = 0`, `M = 0.1`. A2 or B2 may come out negative; they are effective numbers.
    pub fn new(g: &Groups) -> Self {
        let (m, a, b) = if g.gamma > 0.0 {
            (g.gamma / 0.25, 0.5, 0.5)
        } else {
            (0.1, 1.0, 0.0)
        };
        Self {
            a1: g.alpha - g.beta1,
            a2: 1.0 - g.beta2 - m * a,
            b1: g.beta1,
            b2: g.beta2 - m * b,
            m,
            a,
            b,
            r: g.r,
            sigma: g.sigma,
            eta: g.eta,
        }
    }

    /// §3 step 1, with the direction cosines of D in C from §1.
    fn kinematics(&self, x: &State) -> Kinematics {
        let (s2, c2) = x[0].sin_cos();
        let (s3, c3) = x[1].sin_cos();
        let d1 = [c2 * c3, s3, -s2 * c3];
        let d3 = [s2, 0.0, c2];
        let w_a = [x[2], x[3], x[4]];
        let w_c = [w_a[0] + self.r, w_a[1], w_a[2]];
        let w_d = add(add(w_c, [0.0, x[5], 0.0]), scale(x[6], d3));
        let w_b = add(w_d, scale(1.0 - self.r, d1));
        Kinematics {
            d1,
            d3,
            w_a,
            w_c,
            w_d,
            w_b,
        }
    }

    /// §3 steps 2-3. The rotor partials are those of D, since B spins about d1 at a fixed rate.
    fn partials(&self, k: &Kinematics) -> Partials {
        let e1 = [1.0, 0.0, 0.0];
        let e2 = [0.0, 1.0, 0.0];
        let e3 = [0.0, 0.0, 1.0];
        let zero = [0.0; 3];
        let c2xd1 = cross(e2, k.d1);
        let v = [
            scale(self.b, cross(e1, k.d1)),
            add(scale(-self.a, e3), scale(self.b, c2xd1)),
            add(scale(self.a, e2), scale(self.b, cross(e3, k.d1))),
            scale(self.b, c2xd1),
            scale(self.b, cross(k.d3, k.d1)),
        ];
        Partials {
            w_a: [e1, e2, e3, zero, zero],
            w_b: [e1, e2, e3, e2, k.d3],
            v,
        }
    }

    /// `IA . v` with the platform's central inertia (Eq. 17).
    fn inertia_a(&self, v: V3) -> V3 {
        [self.a1 * v[0], self.a2 * v[1], self.a2 * v[2]]
    }

    /// `IB . v = B2 v + (B1 - B2)(v . d1) d1`, the rotor's central inertia (§3 step 5).
    fn inertia_b(&self, v: V3, d1: V3) -> V3 {
        add(
            scale(self.b2, v),
            scale((self.b1 - self.b2) * dot(v, d1), d1),
        )
    }

    /// The accelerations with every u' set to zero (§3 step 4): (alA, alB, acc).
    fn remainders(&self, k: &Kinematics, x: &State) -> (V3, V3, V3) {
        let al_a = scale(self.r, cross([1.0, 0.0, 0.0], k.w_a));
        let al_d = add(
            scale(x[5], cross(k.w_c, [0.0, 1.0, 0.0])),
            scale(x[6], cross(k.w_d, k.d3)),
        );
        let al_b = add(al_d, scale(1.0 - self.r, cross(k.w_d, k.d1)));
        let acc_a = add(
            cross(al_a, [1.0, 0.0, 0.0]),
            cross(k.w_a, cross(k.w_a, [1.0, 0.0, 0.0])),
        );
        let acc_b = add(cross(al_d, k.d1), cross(k.w_d, cross(k.w_d, k.d1)));
        let acc = add(scale(self.a, acc_a), scale(self.b, acc_b));
        (al_a, al_b, acc)
    }

    /// Solves `Mm u' = f` (§3 steps 5-7) and returns `u'` together with the remainders it used.
    #[expect(
        clippy::needless_range_loop,
        reason = "index loops keep the assembly comparable with the f32/WGSL twin"
    )]
    fn accelerations(&self, k: &Kinematics, x: &State) -> ([f64; 5], V3, V3) {
        let p = self.partials(k);
        let (al_a, al_b, acc) = self.remainders(k, x);
        let t_a = add(self.inertia_a(al_a), cross(k.w_a, self.inertia_a(k.w_a)));
        let t_b = add(
            self.inertia_b(al_b, k.d1),
            cross(k.w_b, self.inertia_b(k.w_b, k.d1)),
        );
        let ia_wa = p.w_a.map(|w| self.inertia_a(w));
        let ib_wb = p.w_b.map(|w| self.inertia_b(w, k.d1));
        let mut mm = [[0.0; 5]; 5];
        for r in 0..5 {
            for s in r..5 {
                let e = dot(p.w_a[r], ia_wa[s])
                    + dot(p.w_b[r], ib_wb[s])
                    + self.m * dot(p.v[r], p.v[s]);
                mm[r][s] = e;
                mm[s][r] = e;
            }
        }
        // Eq. 21: the bushing's restoring and damping moment, `-(sigma th + eta th')`.
        let q = [
            0.0,
            0.0,
            0.0,
            -self.sigma * x[0] - self.eta * x[5],
            -self.sigma * x[1] - self.eta * x[6],
        ];
        let f = std::array::from_fn(|r| {
            q[r] - (dot(p.w_a[r], t_a) + dot(p.w_b[r], t_b) + self.m * dot(p.v[r], acc))
        });
        (solve5(mm, f), al_a, al_b)
    }

    /// Angular momentum about the system mass centre S* in c-coordinates (§4); |H| is invariant.
    pub fn angular_momentum(&self, x: &State) -> [f64; 3] {
        let k = self.kinematics(x);
        let p = add(scale(self.a, [1.0, 0.0, 0.0]), scale(self.b, k.d1));
        let h_a = self.inertia_a(k.w_a);
        let h_b = self.inertia_b(k.w_b, k.d1);
        add(add(h_a, h_b), scale(self.m, cross(p, self.p_rate(&k))))
    }

    /// `p' = a wA × c1 + b wD × d1`, the rate of the vector from A* to B* (§4).
    fn p_rate(&self, k: &Kinematics) -> V3 {
        add(
            scale(self.a, cross(k.w_a, [1.0, 0.0, 0.0])),
            scale(self.b, cross(k.w_d, k.d1)),
        )
    }

    /// Kinetic plus elastic energy `K + V` (§4).
    pub fn energy(&self, x: &State) -> f64 {
        let k = self.kinematics(x);
        let pr = self.p_rate(&k);
        let kin = 0.5 * dot(k.w_a, self.inertia_a(k.w_a))
            + 0.5 * dot(k.w_b, self.inertia_b(k.w_b, k.d1))
            + 0.5 * self.m * dot(pr, pr);
        kin + 0.5 * self.sigma * (x[0] * x[0] + x[1] * x[1])
    }

    /// `d(K + V)/dtau = -r T_A + (1 - r) T_B - eta (u4² + u5²)`: the two motors that hold the
    /// relative spins (Eq. 34) and the damper (§4). Integrating it gives the work W in `K + V - W`.
    pub fn power(&self, x: &State) -> f64 {
        let k = self.kinematics(x);
        let (du, al_a, al_b) = self.accelerations(&k, x);
        let p = self.partials(&k);
        let alpha_a = add([du[0], du[1], du[2]], al_a);
        let alpha_b = (0..5).fold(al_b, |acc, r| add(acc, scale(du[r], p.w_b[r])));
        let t_a = self.inertia_a(alpha_a)[0] + cross(k.w_a, self.inertia_a(k.w_a))[0];
        let ib_wb = self.inertia_b(k.w_b, k.d1);
        let t_b = dot(
            k.d1,
            add(self.inertia_b(alpha_b, k.d1), cross(k.w_b, ib_wb)),
        );
        -self.r * t_a + (1.0 - self.r) * t_b - self.eta * (x[5] * x[5] + x[6] * x[6])
    }
}

impl Dynamics for ExactModel {
    fn rhs(&self, x: &State) -> State {
        let k = self.kinematics(x);
        let (du, _, _) = self.accelerations(&k, x);
        [x[5], x[6], du[0], du[1], du[2], du[3], du[4]]
    }
}

/// The paper's model (§3a): first order in the bending `(th2, th3, u4, u5)`, nonlinear in the
/// rates. Written directly from the groups, with no realization, so it checks [`ExactModel`].
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct BendingLinearModel {
    /// The groups the coefficients are built from.
    pub groups: Groups,
}

impl BendingLinearModel {
    /// The symmetric mass matrix of §3a.
    fn mass_matrix(&self, x: &State) -> [[f64; 5]; 5] {
        let g = &self.groups;
        let (th2, th3) = (x[0], x[1]);
        let db = g.beta1 - g.beta2;
        let b2g = g.beta2 - g.gamma;
        let m12 = db * th3;
        let m13 = -db * th2;
        let m14 = (db + g.gamma) * th3;
        let m15 = b2g * th2;
        [
            [g.alpha, m12, m13, m14, m15],
            [m12, 1.0, 0.0, g.beta2, 0.0],
            [m13, 0.0, 1.0, 0.0, g.beta2],
            [m14, g.beta2, 0.0, b2g, 0.0],
            [m15, 0.0, g.beta2, 0.0, b2g],
        ]
    }

    /// The forcing vector of §3a, with `q = r + u1` and `p = 1 + u1`.
    fn forcing(&self, x: &State) -> [f64; 5] {
        let g = &self.groups;
        let [th2, th3, u1, u2, u3, u4, u5] = *x;
        let q = g.r + u1;
        let p = 1.0 + u1;
        let db = g.beta1 - g.beta2;
        let b2g = g.beta2 - g.gamma;
        let bpq = g.beta1 * p * q;
        let f1 =
            g.beta1 * (u3 * u4 - u2 * u5) + (th2 * u2 + th3 * u3) * (g.beta1 * p - g.beta2 * q);
        let f2 = th2 * (g.beta2 * q * q - bpq + db * u3 * u3) - db * th3 * u2 * u3
            + (1.0 - g.alpha) * u1 * u3
            + (g.r - g.beta1) * u3
            + (2.0 * g.beta2 * q - g.beta1 * p) * u5;
        let f3 = th3 * (g.beta2 * q * q - bpq + db * u2 * u2) - db * th2 * u2 * u3
            + (g.alpha - 1.0) * u1 * u2
            + (g.beta1 - g.r) * u2
            + (g.beta1 * p - 2.0 * g.beta2 * q) * u4;
        // Eq. 21: the bending moment enters the th2, th3 rows.
        let f4 = -g.sigma * th2 - g.eta * u4
            + th2 * (b2g * q * q - bpq + db * u3 * u3 - g.gamma * u2 * u2)
            - (db + g.gamma) * th3 * u2 * u3
            + (g.beta2 * q - g.beta1 * p) * u3
            + (2.0 * b2g * q - g.beta1 * p) * u5;
        let f5 = -g.sigma * th3 - g.eta * u5
            + th3 * (b2g * q * q - bpq + db * u2 * u2 - g.gamma * u3 * u3)
            - (db + g.gamma) * th2 * u2 * u3
            + (g.beta1 * p - g.beta2 * q) * u2
            + (g.beta1 * p - 2.0 * b2g * q) * u4;
        [f1, f2, f3, f4, f5]
    }
}

impl Dynamics for BendingLinearModel {
    fn rhs(&self, x: &State) -> State {
        let du = solve5(self.mass_matrix(x), self.forcing(x));
        [x[5], x[6], du[0], du[1], du[2], du[3], du[4]]
    }
}

/// Gaussian elimination without pivoting: the mass matrix is symmetric positive definite (§3 step
/// 7), so every pivot is positive. One reciprocal per pivot, reused in the back substitution, as
/// the f32 twin (which has no hardware division) does it.
#[expect(
    clippy::needless_range_loop,
    reason = "index loops keep the elimination comparable with the f32/WGSL twin"
)]
fn solve5(mut m: [[f64; 5]; 5], mut f: [f64; 5]) -> [f64; 5] {
    let mut inv = [0.0; 5];
    for k in 0..5 {
        inv[k] = 1.0 / m[k][k];
        for i in k + 1..5 {
            let l = m[i][k] * inv[k];
            for j in k + 1..5 {
                m[i][j] -= l * m[k][j];
            }
            f[i] -= l * f[k];
        }
    }
    let mut u = [0.0; 5];
    for k in (0..5).rev() {
        let s = (k + 1..5).fold(f[k], |s, j| s - m[k][j] * u[j]);
        u[k] = s * inv[k];
    }
    u
}

fn add(a: V3, b: V3) -> V3 {
    [a[0] + b[0], a[1] + b[1], a[2] + b[2]]
}

fn scale(s: f64, a: V3) -> V3 {
    [s * a[0], s * a[1], s * a[2]]
}

fn dot(a: V3, b: V3) -> f64 {
    a[0] * b[0] + a[1] * b[1] + a[2] * b[2]
}

fn cross(a: V3, b: V3) -> V3 {
    [
        a[1] * b[2] - a[2] * b[1],
        a[2] * b[0] - a[0] * b[2],
        a[0] * b[1] - a[1] * b[0],
    ]
}

#[cfg(test)]
pub(crate) mod tests {
    use super::*;

    /// A case with every coupling switched on: hinge off the mass centres, half-rate bushing,
    /// counter-rotating platform (golden case G09); the other test modules use it too.
    pub(crate) const G: Groups = Groups {
        alpha: 1.5,
        beta1: 1.0,
        beta2: 0.5,
        gamma: 0.02,
        rho: -0.3,
        r: 0.5,
        sigma: 2.0,
        eta: 5.0,
    };

    /// Step of the invariant runs: RK4's own drift (fourth order, checked by halving) is then
    /// 5e-13 of K + V and 5e-14 of |H| over 60 tau with a bending of 0.2 rad.
    const H_INV: f64 = 1.0 / 4096.0;

    /// A state with bending angles and rates of size `eps` and a coning rate of 0.05.
    fn bent_state(eps: f64) -> State {
        [
            eps,
            -0.7 * eps,
            G.rho + 0.01,
            0.05,
            -0.03,
            0.8 * eps,
            -0.5 * eps,
        ]
    }

    fn max_diff(a: &State, b: &State) -> f64 {
        a.iter()
            .zip(b)
            .map(|(x, y)| (x - y).abs())
            .fold(0.0, f64::max)
    }

    fn rk4<const N: usize>(y: &mut [f64; N], h: f64, f: impl Fn(&[f64; N]) -> [f64; N]) {
        let stage = |k: &[f64; N], c: f64| -> [f64; N] { std::array::from_fn(|i| y[i] + c * k[i]) };
        let k1 = f(y);
        let k2 = f(&stage(&k1, 0.5 * h));
        let k3 = f(&stage(&k2, 0.5 * h));
        let k4 = f(&stage(&k3, h));
        for i in 0..N {
            y[i] += h / 6.0 * (k1[i] + 2.0 * k2[i] + 2.0 * k3[i] + k4[i]);
        }
    }

    fn norm(v: [f64; 3]) -> f64 {
        dot(v, v).sqrt()
    }

    #[test]
    fn variants_agree_to_second_order_in_bending() {
        let exact = ExactModel::new(&G);
        let lin = BendingLinearModel { groups: G };
        let d1 = max_diff(&exact.rhs(&bent_state(1e-3)), &lin.rhs(&bent_state(1e-3)));
        let d2 = max_diff(&exact.rhs(&bent_state(2e-3)), &lin.rhs(&bent_state(2e-3)));
        assert!(d1 < 1e-5, "difference {d1:e} at bending 1e-3");
        let order = (d2 / d1).log2();
        assert!(
            (order - 2.0).abs() < 0.1,
            "difference scales as bending^{order}"
        );
    }

    #[test]
    fn variants_agree_exactly_without_bending() {
        let x = bent_state(0.0);
        let d = max_diff(
            &ExactModel::new(&G).rhs(&x),
            &BendingLinearModel { groups: G }.rhs(&x),
        );
        assert!(d < 1e-15, "difference {d:e} with no bending");
    }

    #[test]
    fn any_realization_with_equal_gamma_gives_the_same_rhs() {
        let canonical = ExactModel::new(&G);
        let (a, b) = (1.1, 0.6);
        let m = G.gamma / (a * b);
        let other = ExactModel {
            a2: 1.0 - G.beta2 - G.gamma - m * a * a,
            b2: G.beta2 - G.gamma - m * b * b,
            m,
            a,
            b,
            ..canonical
        };
        let x = bent_state(0.2);
        let d = max_diff(&canonical.rhs(&x), &other.rhs(&x));
        assert!(d < 1e-14, "realizations differ by {d:e}");
    }

    #[test]
    fn unbent_angular_momentum_is_eq_10() {
        let x = bent_state(0.0);
        let h = ExactModel::new(&G).angular_momentum(&x);
        let eq10 = [G.alpha * x[2] + G.beta1, x[3], x[4]];
        for i in 0..3 {
            assert!(
                (h[i] - eq10[i]).abs() < 1e-15,
                "H = {h:?}, Eq. 10 gives {eq10:?}"
            );
        }
    }

    #[test]
    fn angular_momentum_is_conserved() {
        let model = ExactModel::new(&G);
        let mut x = bent_state(0.2);
        let h0 = norm(model.angular_momentum(&x));
        let mut worst = 0.0_f64;
        for _ in 0..(60.0 / H_INV) as usize {
            rk4(&mut x, H_INV, |x| model.rhs(x));
            worst = worst.max((norm(model.angular_momentum(&x)) / h0 - 1.0).abs());
        }
        assert!(worst < 1e-12, "|H| drifts by {worst:e} relative");
    }

    #[test]
    fn energy_balance_closes() {
        let model = ExactModel::new(&G);
        let x0 = bent_state(0.2);
        let mut y = [x0[0], x0[1], x0[2], x0[3], x0[4], x0[5], x0[6], 0.0];
        let state = |y: &[f64; 8]| -> State { std::array::from_fn(|i| y[i]) };
        let e0 = model.energy(&x0);
        let mut worst = 0.0_f64;
        let mut dissipated = 0.0_f64;
        for _ in 0..(60.0 / H_INV) as usize {
            rk4(&mut y, H_INV, |y| {
                let x = state(y);
                let f = model.rhs(&x);
                [f[0], f[1], f[2], f[3], f[4], f[5], f[6], model.power(&x)]
            });
            let x = state(&y);
            worst = worst.max((model.energy(&x) - y[7] - e0).abs() / e0);
            dissipated += H_INV * G.eta * (x[5] * x[5] + x[6] * x[6]);
        }
        assert!(
            dissipated / e0 > 1e-3,
            "the run must dissipate: {dissipated:e}"
        );
        assert!(worst < 2e-12, "K + V - W drifts by {worst:e} of K + V");
    }
}
