//! Dormand–Prince 8(5,3) ("DOP853") with step-size control, Hairer's stiffness test and the
//! seventh-order dense output: the explicit integrator for tight tolerances.
//!
//! The method is Hairer, Nørsett & Wanner, *Solving Ordinary Differential Equations I*
//! (2nd ed.), Section II.10 and the code `dop853.f` (E. Hairer, G. Wanner, version of
//! 2004-10-11, distributed with the book): twelve stages of an eighth-order formula, an error
//! estimate that blends the fifth- and third-order embedded differences
//! (`err = h·‖e₅‖² / √(n (‖e₅‖² + 0.01 ‖e₃‖²))`, which behaves like an eighth-order estimate),
//! step-size factors in `[1/3, 6]` with safety 0.9 and exponent 1/8, and the dense output of
//! order 7 from three further stages per accepted step. The coefficients below are the
//! published ones of `dop853.f` rounded to the nearest `f64` (they agree digit for digit with
//! SciPy's `scipy/integrate/_ivp/dop853_coefficients.py`, which also transcribes `dop853.f`);
//! only the coefficients are taken, the code is written here over this crate's buffers.
//!
//! # Why not the `differential-equations` crate
//! Its `DOP853` bounds the state by `State<T>: Copy` (`f64`, `SVector`, derived structs), so a
//! run-time-sized state (the generic solver reads a spec at run time) does not fit, and its
//! `ODE::diff` has no place for [`OdeSystem::checkpoint`] / [`OdeSystem::restore_checkpoint`]
//! after accepted and rejected steps, which a loop closure's warm start needs, nor for
//! [`OdeSystem::project`] or this crate's step hook (every accepted step's dense output for the
//! comfort figures). The integrator here owns all its buffers, so a step allocates nothing.
//!
//! # Work per step
//! Twelve right-hand sides per trial (the first is the last step's final slope), one at the
//! accepted state (the next step's first slope) and three for the dense output: 15 per accepted
//! step, against 6 for Dormand–Prince 5(4); it pays off when the eighth order lets the step
//! grow by more than that ratio's eighth/fifth-order balance, i.e. at tight tolerances.

use super::dopri5::{first_step, first_step_probe, recoverable_in_a_trial, weight};
use super::{DormandPrinceOptions, Observer, Statistics, check_state};
use crate::error::RuntimeError;
use crate::system::OdeSystem;

/// Settings of [`Dop853`]: the same fields as Dormand–Prince 5(4)'s. The stiffness test
/// ([`DormandPrinceOptions::stop_when_stiff`]) uses DOP853's thresholds, `h |λ| > 6.1`
/// (Hairer's, at the edge of its larger stability region along the negative real axis) and
/// `h ρ > 2` (the 5(4) bound `h ρ > 1` scaled by the ratio of the two regions, 6.1 / 3.25).
pub type Dop853Options = DormandPrinceOptions;

/// Nodes `c_i` of stages 2–12 and 14–16 (stage 13 is the accepted state, `c = 1`).
const C: [f64; 16] = [
    0.0,
    0.05260015195876773,
    0.0789002279381516,
    0.1183503419072274,
    0.2816496580927726,
    0.3333333333333333,
    0.25,
    0.3076923076923077,
    0.6512820512820513,
    0.6,
    0.8571428571428571,
    1.0,
    1.0,
    0.1,
    0.2,
    0.7777777777777778,
];

/// The nonzero `a_ij` of each stage `i` (0-based; row 12, the weights `b`, is [`B`]) as
/// `(j, a_ij)`: stages 1–11 of the step, then the dense-output stages 13–15, which also use
/// slope 12, `f` at the accepted state.
const A: [&[(usize, f64)]; 16] = [
    &[],
    &[(0, 0.05260015195876773)],
    &[(0, 0.0197250569845379), (1, 0.0591751709536137)],
    &[(0, 0.02958758547680685), (2, 0.08876275643042054)],
    &[
        (0, 0.2413651341592667),
        (2, -0.8845494793282861),
        (3, 0.924834003261792),
    ],
    &[
        (0, 0.037037037037037035),
        (3, 0.17082860872947386),
        (4, 0.12546768756682242),
    ],
    &[
        (0, 0.037109375),
        (3, 0.17025221101954405),
        (4, 0.06021653898045596),
        (5, -0.017578125),
    ],
    &[
        (0, 0.03709200011850479),
        (3, 0.17038392571223998),
        (4, 0.10726203044637328),
        (5, -0.015319437748624402),
        (6, 0.008273789163814023),
    ],
    &[
        (0, 0.6241109587160757),
        (3, -3.3608926294469414),
        (4, -0.868219346841726),
        (5, 27.59209969944671),
        (6, 20.154067550477894),
        (7, -43.48988418106996),
    ],
    &[
        (0, 0.47766253643826434),
        (3, -2.4881146199716677),
        (4, -0.590290826836843),
        (5, 21.230051448181193),
        (6, 15.279233632882423),
        (7, -33.28821096898486),
        (8, -0.020331201708508627),
    ],
    &[
        (0, -0.9371424300859873),
        (3, 5.186372428844064),
        (4, 1.0914373489967295),
        (5, -8.149787010746927),
        (6, -18.52006565999696),
        (7, 22.739487099350505),
        (8, 2.4936055526796523),
        (9, -3.0467644718982196),
    ],
    &[
        (0, 2.273310147516538),
        (3, -10.53449546673725),
        (4, -2.0008720582248625),
        (5, -17.9589318631188),
        (6, 27.94888452941996),
        (7, -2.8589982771350235),
        (8, -8.87285693353063),
        (9, 12.360567175794303),
        (10, 0.6433927460157636),
    ],
    // Row 12 is the weights `B`; slope 12 is `f` at the accepted state.
    &[],
    &[
        (0, 0.056167502283047954),
        (6, 0.25350021021662483),
        (7, -0.2462390374708025),
        (8, -0.12419142326381637),
        (9, 0.15329179827876568),
        (10, 0.00820105229563469),
        (11, 0.007567897660545699),
        (12, -0.008298),
    ],
    &[
        (0, 0.03183464816350214),
        (5, 0.028300909672366776),
        (6, 0.053541988307438566),
        (7, -0.05492374857139099),
        (10, -0.00010834732869724932),
        (11, 0.0003825710908356584),
        (12, -0.00034046500868740456),
        (13, 0.1413124436746325),
    ],
    &[
        (0, -0.42889630158379194),
        (5, -4.697621415361164),
        (6, 7.683421196062599),
        (7, 4.06898981839711),
        (8, 0.3567271874552811),
        (12, -0.0013990241651590145),
        (13, 2.9475147891527724),
        (14, -9.15095847217987),
    ],
];

/// Weights `b_j` of the eighth-order solution.
const B: [(usize, f64); 8] = [
    (0, 0.054293734116568765),
    (5, 4.450312892752409),
    (6, 1.8915178993145003),
    (7, -5.801203960010585),
    (8, 0.3111643669578199),
    (9, -0.1521609496625161),
    (10, 0.20136540080403034),
    (11, 0.04471061572777259),
];

/// The fifth-order error estimate `e₅ = Σ er_j k_j` (`dop853.f`'s `ER1 … ER12`).
const E5: [(usize, f64); 8] = [
    (0, 0.01312004499419488),
    (5, -1.2251564463762044),
    (6, -0.4957589496572502),
    (7, 1.6643771824549864),
    (8, -0.35032884874997366),
    (9, 0.3341791187130175),
    (10, 0.08192320648511571),
    (11, -0.022355307863886294),
];

/// The third-order error estimate `e₃ = Σ (b_j − bhh_j) k_j` (`BHH1 … BHH3` subtracted).
const E3: [(usize, f64); 8] = [
    (0, -0.18980075407240762),
    (5, 4.450312892752409),
    (6, 1.8915178993145003),
    (7, -5.801203960010585),
    (8, -0.4226823213237919),
    (9, -0.1521609496625161),
    (10, 0.20136540080403034),
    (11, 0.02265179219836082),
];

/// Dense-output coefficients `d_4j … d_7j` (`dop853.f`'s `D41 … D716`), over the slopes 0–15.
const D: [[(usize, f64); 12]; 4] = [
    [
        (0, -8.428938276109013),
        (5, 0.5667149535193777),
        (6, -3.0689499459498917),
        (7, 2.38466765651207),
        (8, 2.117034582445028),
        (9, -0.871391583777973),
        (10, 2.2404374302607883),
        (11, 0.6315787787694688),
        (12, -0.08899033645133331),
        (13, 18.148505520854727),
        (14, -9.194632392478356),
        (15, -4.436036387594894),
    ],
    [
        (0, 10.427508642579134),
        (5, 242.28349177525817),
        (6, 165.20045171727028),
        (7, -374.5467547226902),
        (8, -22.113666853125306),
        (9, 7.733432668472264),
        (10, -30.674084731089398),
        (11, -9.332130526430229),
        (12, 15.697238121770845),
        (13, -31.139403219565178),
        (14, -9.35292435884448),
        (15, 35.81684148639408),
    ],
    [
        (0, 19.985053242002433),
        (5, -387.0373087493518),
        (6, -189.17813819516758),
        (7, 527.8081592054236),
        (8, -11.57390253995963),
        (9, 6.8812326946963),
        (10, -1.0006050966910838),
        (11, 0.7777137798053443),
        (12, -2.778205752353508),
        (13, -60.19669523126412),
        (14, 84.32040550667716),
        (15, 11.99229113618279),
    ],
    [
        (0, -25.69393346270375),
        (5, -154.18974869023643),
        (6, -231.5293791760455),
        (7, 357.6391179106141),
        (8, 93.40532418362432),
        (9, -37.45832313645163),
        (10, 104.0996495089623),
        (11, 29.8402934266605),
        (12, -43.53345659001114),
        (13, 96.32455395918828),
        (14, -39.17726167561544),
        (15, -149.72683625798564),
    ],
];

/// Hairer's stiffness threshold for DOP853: `h |λ|` beyond it on the negative real axis (also
/// `auto`'s bound on `ρ · sample interval` for choosing DOP853).
pub(crate) const HAIRER_STIFF: f64 = 6.1;
/// The spectral-radius bound `h ρ` beyond which a step counts as stability-limited.
const SPECTRAL_STIFF: f64 = 2.0;

/// Adaptive Dormand–Prince 8(5,3) integrator with seventh-order dense output; all buffers
/// owned, so [`Dop853::step`] allocates nothing.
#[derive(Clone, Debug)]
pub struct Dop853 {
    options: Dop853Options,
    t: f64,
    h: f64,
    y: Vec<f64>,
    /// Slopes: 0–11 the stages of the step, 12 `f` at the accepted (unprojected) state, 13–15
    /// the dense-output stages.
    k: [Vec<f64>; 16],
    /// `f` at the projected accepted state (the next step's first slope) when the projection
    /// moved it.
    k_projected: Vec<f64>,
    y_new: Vec<f64>,
    /// The accepted state after [`OdeSystem::project`].
    y_projected: Vec<f64>,
    stage: Vec<f64>,
    /// The twelfth stage's state (at `t + h`), for the stiffness test.
    stage12: Vec<f64>,
    sample: Vec<f64>,
    dense: [Vec<f64>; 8],
    t_old: f64,
    h_old: f64,
    last_rejected: bool,
    /// Why the last trial step failed, if it did (reported if the step then shrinks to nothing).
    trial_failure: Option<RuntimeError>,
    stiff_steps: usize,
    nonstiff_steps: usize,
    stiff_at: Option<f64>,
    /// The last `h |λ|` estimate (or `h ρ`, if larger).
    stiffness_ratio: f64,
    /// The state component with the largest weighted error in the last trial step.
    worst_component: Option<usize>,
    stats: Statistics,
}

impl Dop853 {
    /// Buffers for a state of length `n`.
    pub fn new(n: usize, options: Dop853Options) -> Self {
        let v = || vec![0.0; n];
        Dop853 {
            options,
            t: 0.0,
            h: 0.0,
            y: v(),
            k: std::array::from_fn(|_| v()),
            k_projected: v(),
            y_new: v(),
            y_projected: v(),
            stage: v(),
            stage12: v(),
            sample: v(),
            dense: std::array::from_fn(|_| v()),
            t_old: 0.0,
            h_old: 0.0,
            last_rejected: false,
            trial_failure: None,
            stiff_steps: 0,
            nonstiff_steps: 0,
            stiff_at: None,
            stiffness_ratio: 0.0,
            worst_component: None,
            stats: Statistics::default(),
        }
    }

    /// Current time (s).
    pub fn time(&self) -> f64 {
        self.t
    }

    /// Current state.
    pub fn state(&self) -> &[f64] {
        &self.y
    }

    /// Step size proposed for the next step (s).
    pub fn next_step(&self) -> f64 {
        self.h
    }

    /// When the stiffness test fired (see [`Dop853Options`]), with the `h |λ|` estimate then;
    /// `None` if it has not since the last start.
    pub fn stiffness_detected(&self) -> Option<(f64, f64)> {
        self.stiff_at.map(|t| (t, self.stiffness_ratio))
    }

    /// Work counters since the last [`Dop853::start`].
    pub fn statistics(&self) -> Statistics {
        self.stats
    }

    fn error_weight(&self, a: f64, b: f64) -> f64 {
        weight(&self.options, a, b)
    }

    /// Begin at `(t0, x0)`: project, evaluate the first slope, choose the first step.
    pub fn start<S: OdeSystem + ?Sized>(
        &mut self,
        system: &mut S,
        t0: f64,
        x0: &[f64],
    ) -> Result<(), RuntimeError> {
        let n = self.y.len();
        check_state(x0, n)?;
        let o = self.options;
        if !(o.relative_tolerance > 0.0) || !(o.absolute_tolerance >= 0.0) || !(o.max_step > 0.0) {
            return Err(RuntimeError::InvalidArgument {
                message:
                    "DOP853 needs relative_tolerance > 0, absolute_tolerance ≥ 0 and max_step > 0"
                        .into(),
            });
        }
        self.t = t0;
        self.y.copy_from_slice(x0);
        system.project(t0, &mut self.y)?;
        self.stats = Statistics::default();
        self.stiff_steps = 0;
        self.nonstiff_steps = 0;
        self.stiff_at = None;
        self.stiffness_ratio = 0.0;
        self.worst_component = None;
        self.trial_failure = None;
        system.derivative(t0, &self.y, &mut self.k[0])?;
        // The warm start of the system's iterations (a loop closure) at the accepted start.
        system.checkpoint();
        self.stats.evaluations += 1;
        self.last_rejected = false;
        self.h = match o.initial_step {
            Some(h) if h > 0.0 => h.min(o.max_step),
            _ => self.initial_step(system)?,
        };
        self.t_old = t0;
        self.h_old = 0.0;
        Ok(())
    }

    /// Hairer's starting-step heuristic (HNW I, II.4; `dop853.f`'s `HINIT` with order 8),
    /// shared with Dormand–Prince 5(4): [`first_step_probe`], one evaluation, [`first_step`].
    fn initial_step<S: OdeSystem + ?Sized>(&mut self, system: &mut S) -> Result<f64, RuntimeError> {
        let (h0, d1) = first_step_probe(&self.options, &self.y, &self.k[0]);
        for i in 0..self.y.len() {
            self.stage[i] = self.y[i] + h0 * self.k[0][i];
        }
        system.derivative(self.t + h0, &self.stage, &mut self.k[1])?;
        // The probe moved the warm start: back to the start's.
        system.restore_checkpoint();
        self.stats.evaluations += 1;
        Ok(first_step(
            &self.options,
            &self.y,
            &self.k[0],
            &self.k[1],
            h0,
            d1,
            8,
        ))
    }

    /// Stage `into` at `t + C[into] h`: `y + h Σ A[into] k`, its slope into `k[into]`.
    fn stage<S: OdeSystem + ?Sized>(
        &mut self,
        system: &mut S,
        t: f64,
        h: f64,
        into: usize,
    ) -> Result<(), RuntimeError> {
        // Σ_j a_j k_j accumulated in `stage` one slope at a time (contiguous rows, no index
        // checks inside), in the same order per component as a sum over j: the same numbers.
        self.stage.fill(0.0);
        for &(j, a) in A[into] {
            for (s, &k) in self.stage.iter_mut().zip(&self.k[j]) {
                *s += a * k;
            }
        }
        for (s, &y) in self.stage.iter_mut().zip(&self.y) {
            *s = y + h * *s;
        }
        system.derivative(t + C[into] * h, &self.stage, &mut self.k[into])?;
        self.stats.evaluations += 1;
        Ok(())
    }

    /// The stages 1–11 of one trial step of size `h` from `(t, y)` and the candidate `y_new`
    /// (the twelfth stage's state kept in `stage12`).
    fn trial<S: OdeSystem + ?Sized>(
        &mut self,
        system: &mut S,
        t: f64,
        h: f64,
    ) -> Result<(), RuntimeError> {
        for into in 1..12 {
            self.stage(system, t, h, into)?;
        }
        std::mem::swap(&mut self.stage, &mut self.stage12);
        self.y_new.fill(0.0);
        for &(j, b) in &B {
            for (s, &k) in self.y_new.iter_mut().zip(&self.k[j]) {
                *s += b * k;
            }
        }
        for (s, &y) in self.y_new.iter_mut().zip(&self.y) {
            *s = y + h * *s;
        }
        Ok(())
    }

    /// The weighted error norm of the trial step (`dop853.f`), ≤ 1 to accept.
    fn error(&mut self, h: f64) -> f64 {
        let n = self.y.len();
        let (mut err5, mut err3) = (0.0, 0.0);
        let (mut worst, mut worst_err) = (0, -1.0);
        for i in 0..n {
            let sk = self.error_weight(self.y[i], self.y_new[i]);
            let (mut e5, mut e3) = (0.0, 0.0);
            for (&(j, a), &(_, b)) in E5.iter().zip(&E3) {
                e5 += a * self.k[j][i];
                e3 += b * self.k[j][i];
            }
            let w5 = (e5 / sk).powi(2);
            // `!(≤)` so that a NaN error names its component.
            if !(w5 <= worst_err) {
                (worst, worst_err) = (i, w5);
            }
            err5 += w5;
            err3 += (e3 / sk).powi(2);
        }
        self.worst_component = Some(worst);
        let mut deno = err5 + 0.01 * err3;
        if !(deno > 0.0) && !deno.is_nan() {
            deno = 1.0;
        }
        h.abs() * err5 * (1.0 / (n.max(1) as f64 * deno)).sqrt()
    }

    /// Take one accepted step, not beyond `t_limit` (rejected trials are retried with smaller
    /// steps). Returns the new time.
    pub fn step<S: OdeSystem + ?Sized>(
        &mut self,
        system: &mut S,
        t_limit: f64,
    ) -> Result<f64, RuntimeError> {
        loop {
            let remaining = t_limit - self.t;
            // Hairer's rule: a step that would end within 1 % of it beyond the limit is
            // stretched to the limit, so that no sliver of a step is left.
            let h = if 1.01 * self.h >= remaining {
                remaining
            } else {
                self.h
            };
            let h_min = 1e-14 * self.t.abs().max(1.0);
            if !(h > h_min) {
                let worst = self.worst_component;
                return Err(self.trial_failure.take().unwrap_or_else(|| match worst {
                    Some(i) => RuntimeError::StepSizeCollapsed {
                        time: self.t,
                        step: h,
                        component: system.state_name(i),
                    },
                    None => RuntimeError::StepSizeTooSmall {
                        time: self.t,
                        step: h,
                    },
                }));
            }
            let t = self.t;
            match self.trial(system, t, h) {
                Ok(()) => {}
                // As in Dormand–Prince 5(4): a trial state that cannot be closed (or is not
                // finite) rejects the step and retries a quarter of it; here also one where a
                // matrix of the model is singular (see `recoverable_in_a_dop853_trial`).
                Err(e) if recoverable_in_a_dop853_trial(&e) => {
                    system.restore_checkpoint();
                    self.stats.rejected += 1;
                    self.last_rejected = true;
                    self.h = 0.25 * h;
                    self.trial_failure = Some(e);
                    continue;
                }
                Err(e) => return Err(e),
            }
            let err = self.error(h);
            // Step-size factor: safety 0.9, exponent 1/8, within [1/3, 6] (`dop853.f`).
            let raw = if err == 0.0 {
                6.0
            } else {
                0.9 * err.powf(-1.0 / 8.0)
            };
            if !(err <= 1.0) {
                system.restore_checkpoint();
                self.stats.rejected += 1;
                self.last_rejected = true;
                if self.options.stop_when_stiff {
                    // A trial rejected beyond the stability boundary is stiff evidence too;
                    // without the final slope only the spectral-radius bound can say so.
                    let bound = h * self.options.spectral_radius;
                    self.count_stiffness(bound > SPECTRAL_STIFF, t + h, false, bound);
                }
                // NaN (a non-finite error) shrinks by the largest factor.
                self.h = h * if raw.is_nan() {
                    1.0 / 3.0
                } else {
                    raw.clamp(1.0 / 3.0, 1.0)
                };
                continue;
            }
            self.accept(system, t, h, t_limit, remaining)?;
            let mut fac = raw.clamp(1.0 / 3.0, 6.0);
            if self.last_rejected {
                fac = fac.min(1.0);
            }
            self.last_rejected = false;
            self.h = (h * fac).min(self.options.max_step);
            return Ok(self.t);
        }
    }

    /// An accepted trial: the final slope, the stiffness test, the dense output, the move to
    /// the new state and the checkpoint there.
    fn accept<S: OdeSystem + ?Sized>(
        &mut self,
        system: &mut S,
        t: f64,
        h: f64,
        t_limit: f64,
        remaining: f64,
    ) -> Result<(), RuntimeError> {
        let n = self.y.len();
        let t_new = if h == remaining { t_limit } else { t + h };
        system.derivative(t_new, &self.y_new, &mut self.k[12])?;
        self.stats.evaluations += 1;
        self.stiffness_test(h, t_new);
        // The part of the dense output that needs no further stages (`dop853.f`'s CONT(1…4N)).
        for i in 0..n {
            let diff = self.y_new[i] - self.y[i];
            let bspl = h * self.k[0][i] - diff;
            self.dense[0][i] = self.y[i];
            self.dense[1][i] = diff;
            self.dense[2][i] = bspl;
            self.dense[3][i] = diff - h * self.k[12][i] - bspl;
        }
        // The new state, projected; its slope is the next step's first, and the warm start
        // after this last evaluation at the accepted state is the checkpoint.
        self.y_projected.copy_from_slice(&self.y_new);
        let projected = system.project(t_new, &mut self.y_projected)?;
        if projected {
            system.derivative(t_new, &self.y_projected, &mut self.k_projected)?;
            self.stats.evaluations += 1;
        }
        system.checkpoint();
        // The three dense-output stages (inside the step just taken, behind the checkpoint;
        // they use the old state `y`, which is still in place), then back to the checkpoint's
        // warm start for the next trial.
        for into in 13..16 {
            self.stage(system, t, h, into)?;
        }
        system.restore_checkpoint();
        for (d, coefficients) in self.dense[4..].iter_mut().zip(&D) {
            for (i, di) in d.iter_mut().enumerate() {
                let mut s = 0.0;
                for &(j, c) in coefficients {
                    s += c * self.k[j][i];
                }
                *di = h * s;
            }
        }
        self.t_old = t;
        self.h_old = h;
        self.t = t_new;
        if projected {
            std::mem::swap(&mut self.y, &mut self.y_projected);
            std::mem::swap(&mut self.k[0], &mut self.k_projected);
        } else {
            std::mem::swap(&mut self.y, &mut self.y_new);
            self.k.swap(0, 12);
        }
        self.stats.accepted += 1;
        self.trial_failure = None;
        Ok(())
    }

    /// Hairer's stiffness test on an accepted step (`dop853.f`): `h ‖k₁₃ − k₁₂‖ / ‖y_new −
    /// Y₁₂‖`, with `k₁₂` the twelfth stage's slope at `t + h` and `k₁₃` the slope at `y_new`.
    fn stiffness_test(&mut self, h: f64, t_new: f64) {
        let (mut num, mut den) = (0.0, 0.0);
        for i in 0..self.y.len() {
            num += (self.k[12][i] - self.k[11][i]).powi(2);
            den += (self.y_new[i] - self.stage12[i]).powi(2);
        }
        let bound = h * self.options.spectral_radius;
        let hairer = if den > 0.0 {
            h * (num / den).sqrt()
        } else {
            0.0
        };
        self.count_stiffness(
            hairer > HAIRER_STIFF || bound > SPECTRAL_STIFF,
            t_new,
            true,
            hairer.max(bound),
        );
    }

    /// Count a step as stiff or not: 15 stiff steps with fewer than 6 non-stiff ones in a row
    /// between them fire the test; a rejected trial only ever counts as stiff.
    fn count_stiffness(&mut self, stiff: bool, t_new: f64, accepted: bool, ratio: f64) {
        if stiff {
            self.stiffness_ratio = ratio;
            self.nonstiff_steps = 0;
            self.stiff_steps += 1;
            if self.stiff_steps >= 15 && self.stiff_at.is_none() {
                self.stiff_at = Some(t_new);
            }
        } else if accepted {
            self.stiffness_ratio = ratio;
            self.nonstiff_steps += 1;
            if self.nonstiff_steps == 6 {
                self.stiff_steps = 0;
            }
        }
    }

    /// The dense-output state at `t` within the last accepted step (`t_old ≤ t ≤ t_new`), of
    /// order 7 (`dop853.f`'s `CONTD8`).
    pub fn dense_output(&self, t: f64, out: &mut [f64]) {
        if self.h_old == 0.0 {
            out.copy_from_slice(&self.y);
            return;
        }
        let s = (t - self.t_old) / self.h_old;
        let s1 = 1.0 - s;
        let d = &self.dense;
        for (i, o) in out.iter_mut().enumerate() {
            let conpar = d[4][i] + s * (d[5][i] + s1 * (d[6][i] + s * d[7][i]));
            *o = d[0][i] + s * (d[1][i] + s1 * (d[2][i] + s * (d[3][i] + s1 * conpar)));
        }
    }

    /// Integrate from `t0` to `t_end`, calling `observer` at `t0 + i·sample_interval` (dense
    /// output, projected) for every such time up to `t_end`. `x` starts at `t0` and ends at
    /// `t_end` (or, with [`DormandPrinceOptions::stop_when_stiff`], where the stiffness test
    /// fired: [`Dop853::time`], every sample up to it written).
    ///
    /// # Example
    /// ```
    /// # use mbs_runtime::{Dop853, Dop853Options, OdeSystem, RuntimeError};
    /// /// `ẍ = −x`: the solution from (1, 0) is `cos t`.
    /// struct Oscillator;
    /// impl OdeSystem for Oscillator {
    ///     fn dimension(&self) -> usize { 2 }
    ///     fn derivative(&mut self, _t: f64, x: &[f64], dx: &mut [f64]) -> Result<(), RuntimeError> {
    ///         dx[0] = x[1];
    ///         dx[1] = -x[0];
    ///         Ok(())
    ///     }
    /// }
    /// let mut x = [1.0, 0.0];
    /// let mut dop = Dop853::new(2, Dop853Options::with_tolerances(1e-12, 1e-14));
    /// let stats = dop.integrate(&mut Oscillator, 0.0, &mut x, 10.0, 1.0, |_, _| Ok(()))?;
    /// assert!((x[0] - 10.0_f64.cos()).abs() < 1e-10);
    /// println!("{} steps, {} right-hand sides", stats.accepted, stats.evaluations);
    /// # Ok::<(), RuntimeError>(())
    /// ```
    pub fn integrate<S: OdeSystem + ?Sized>(
        &mut self,
        system: &mut S,
        t0: f64,
        x: &mut [f64],
        t_end: f64,
        sample_interval: f64,
        observer: impl Observer,
    ) -> Result<Statistics, RuntimeError> {
        let mut hook = super::no_step_hook::<S>;
        self.integrate_with_steps(system, t0, x, t_end, sample_interval, observer, &mut hook)
    }

    /// [`Dop853::integrate`], also calling `step_hook` after every accepted step with the
    /// step's dense output (see [`super::StepHook`]).
    #[allow(clippy::too_many_arguments)]
    pub fn integrate_with_steps<S: OdeSystem + ?Sized>(
        &mut self,
        system: &mut S,
        t0: f64,
        x: &mut [f64],
        t_end: f64,
        sample_interval: f64,
        mut observer: impl Observer,
        step_hook: &mut super::StepHook<'_, S>,
    ) -> Result<Statistics, RuntimeError> {
        if !(sample_interval > 0.0) || !(t_end >= t0) || !t_end.is_finite() {
            return Err(RuntimeError::InvalidArgument {
                message: format!(
                    "need t_end ≥ t0 and sample_interval > 0 (got t0 = {t0}, t_end = {t_end}, interval = {sample_interval})"
                ),
            });
        }
        self.start(system, t0, x)?;
        let mut sample = std::mem::take(&mut self.sample);
        let result = super::integrate_on_grid(
            self,
            system,
            t0,
            t_end,
            t0,
            sample_interval,
            true,
            &mut sample,
            &mut observer,
            step_hook,
        );
        self.sample = sample;
        result?;
        x.copy_from_slice(&self.y);
        Ok(self.stats)
    }
}

/// Errors of a trial stage that a smaller step can avoid: those of Dormand–Prince 5(4)
/// ([`recoverable_in_a_trial`]) and a mass matrix that cannot be factored (the augmented system
/// of the multiplier formulation, the reduced mass matrix) at the stage state. DOP853's stage
/// coefficients reach 43 (`a_98`) against Dormand–Prince 5(4)'s 12, so an oversized trial puts
/// its inner stages much farther from the solution: on the chapter-5 scenario with the
/// multiplier formulation at rtol 1e-9 a trial's stage reached an augmented matrix with entries
/// of 3e15 at t = 0.059 s and the run ended there; with the rejection it finishes. A model that
/// is singular on the solution itself still fails: the step shrinks to nothing and that error,
/// not a bare "step too small", is reported.
fn recoverable_in_a_dop853_trial(e: &RuntimeError) -> bool {
    recoverable_in_a_trial(e) || matches!(e, RuntimeError::MassMatrix { .. })
}

impl super::Stepper for Dop853 {
    fn time(&self) -> f64 {
        self.t
    }

    fn state(&self) -> &[f64] {
        &self.y
    }

    fn dense_output(&self, t: f64, out: &mut [f64]) {
        Dop853::dense_output(self, t, out);
    }

    fn accepted_steps(&self) -> usize {
        self.stats.accepted
    }

    fn max_steps(&self) -> usize {
        self.options.max_steps
    }

    fn advance<S: OdeSystem + ?Sized>(
        &mut self,
        system: &mut S,
        t_limit: f64,
    ) -> Result<(), RuntimeError> {
        self.step(system, t_limit).map(|_| ())
    }

    fn should_stop(&self) -> bool {
        self.options.stop_when_stiff && self.stiff_at.is_some()
    }
}
