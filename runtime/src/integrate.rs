//! Explicit Runge-Kutta integrators (feature `std`): fixed-step RK4 and the
//! embedded pairs DOPRI5 (Dormand-Prince 5(4)) and DOP853 (Dormand-Prince
//! 8(5,3)), with Hairer's coefficients and step-size control
//! (Hairer, Nørsett & Wanner, *Solving ODEs I*, 2nd ed., §II.4-II.5, and the
//! reference codes `dopri5.f` / `dop853.f`).
//!
//! Why not the `differential-equations` crate (0.7, evaluated):
//! its solver state is private (`y` can be read but not written), so renormalising
//! the quaternions after each accepted step would need a fresh `init` per step
//! (an extra derivative evaluation plus its initial-step heuristic); its
//! stage loop clones the state vector per stage and per step, which allocates
//! for run-time-sized states (`Vec<f64>`); `ODE::diff` takes `&self` while
//! [`System::derivative`](crate::System::derivative) takes `&mut self`; and it
//! brings `simba` and a proc-macro crate. The methods below allocate their work
//! buffers once in `new` and never during a step.

// Index loops read like the component formulas; `!(a > b)` is used on purpose
// so that NaN fails the check.
#![allow(clippy::needless_range_loop, clippy::neg_cmp_op_on_partial_ord)]

use core::fmt;

/// Right-hand side `ẋ = f(t, x)` of an ODE. Implemented for closures
/// `FnMut(t, &x, &mut dx)`.
pub trait Ode {
    /// Writes `f(t, x)` into `dx` (same length as `x`).
    fn rhs(&mut self, t: f64, x: &[f64], dx: &mut [f64]);
}

impl<F: FnMut(f64, &[f64], &mut [f64])> Ode for F {
    fn rhs(&mut self, t: f64, x: &[f64], dx: &mut [f64]) {
        self(t, x, dx)
    }
}

/// Why an integration stopped.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum IntegrationError {
    /// The step size fell below the resolution of `t` (error control could not be
    /// satisfied: the tolerance is too strict or the solution is singular).
    StepSizeTooSmall {
        /// Time reached.
        t: f64,
        /// The rejected step.
        h: f64,
    },
    /// The derivative or the state became NaN or infinite.
    NonFinite {
        /// Time at which it happened.
        t: f64,
    },
    /// A slice did not have the length the integrator was built for.
    DimensionMismatch {
        /// The integrator's dimension.
        expected: usize,
        /// The slice's length.
        got: usize,
    },
    /// Tolerances or step sizes that cannot work (negative, zero, NaN).
    InvalidOptions(&'static str),
}

impl fmt::Display for IntegrationError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            Self::StepSizeTooSmall { t, h } => {
                write!(
                    f,
                    "step size {h:e} too small at t = {t} (tolerance too strict or solution singular)"
                )
            }
            Self::NonFinite { t } => write!(f, "state or derivative is not finite at t = {t}"),
            Self::DimensionMismatch { expected, got } => {
                write!(f, "state has {got} entries, expected {expected}")
            }
            Self::InvalidOptions(why) => write!(f, "invalid integrator options: {why}"),
        }
    }
}

impl std::error::Error for IntegrationError {}

fn all_finite(x: &[f64]) -> bool {
    x.iter().all(|v| v.is_finite())
}

// ---------------------------------------------------------------------------
// Classical fixed-step RK4
// ---------------------------------------------------------------------------

/// Classical 4th-order Runge-Kutta (Hairer I, table II.1.1, "RK4").
#[derive(Debug, Clone)]
pub struct Rk4 {
    n: usize,
    k1: Vec<f64>,
    k2: Vec<f64>,
    k3: Vec<f64>,
    k4: Vec<f64>,
    stage: Vec<f64>,
    /// Derivative evaluations so far.
    pub evaluations: u64,
}

impl Rk4 {
    /// An integrator of `n`-dimensional states (buffers allocated here).
    pub fn new(n: usize) -> Self {
        let z = vec![0.0; n];
        Self {
            n,
            k1: z.clone(),
            k2: z.clone(),
            k3: z.clone(),
            k4: z.clone(),
            stage: z,
            evaluations: 0,
        }
    }

    /// Advances `x` from `t` to `t + h`:
    /// `x += h/6 (k1 + 2 k2 + 2 k3 + k4)`.
    pub fn step<F: Ode + ?Sized>(
        &mut self,
        f: &mut F,
        t: f64,
        h: f64,
        x: &mut [f64],
    ) -> Result<(), IntegrationError> {
        if x.len() != self.n {
            return Err(IntegrationError::DimensionMismatch {
                expected: self.n,
                got: x.len(),
            });
        }
        let n = self.n;
        f.rhs(t, x, &mut self.k1);
        for i in 0..n {
            self.stage[i] = x[i] + 0.5 * h * self.k1[i];
        }
        f.rhs(t + 0.5 * h, &self.stage, &mut self.k2);
        for i in 0..n {
            self.stage[i] = x[i] + 0.5 * h * self.k2[i];
        }
        f.rhs(t + 0.5 * h, &self.stage, &mut self.k3);
        for i in 0..n {
            self.stage[i] = x[i] + h * self.k3[i];
        }
        f.rhs(t + h, &self.stage, &mut self.k4);
        self.evaluations += 4;
        for i in 0..n {
            x[i] += h / 6.0 * (self.k1[i] + 2.0 * self.k2[i] + 2.0 * self.k3[i] + self.k4[i]);
        }
        if all_finite(x) {
            Ok(())
        } else {
            Err(IntegrationError::NonFinite { t: t + h })
        }
    }
}

// ---------------------------------------------------------------------------
// Butcher tableaus
// ---------------------------------------------------------------------------

#[allow(clippy::excessive_precision)] // coefficients verbatim from the published tables
/// Dormand & Prince (1980) 5(4), FSAL (Hairer I, table II.5.2; `dopri5.f`).
mod dopri5 {
    pub const C: [f64; 7] = [0.0, 1.0 / 5.0, 3.0 / 10.0, 4.0 / 5.0, 8.0 / 9.0, 1.0, 1.0];
    pub const A: [&[f64]; 7] = [
        &[],
        &[1.0 / 5.0],
        &[3.0 / 40.0, 9.0 / 40.0],
        &[44.0 / 45.0, -56.0 / 15.0, 32.0 / 9.0],
        &[
            19372.0 / 6561.0,
            -25360.0 / 2187.0,
            64448.0 / 6561.0,
            -212.0 / 729.0,
        ],
        &[
            9017.0 / 3168.0,
            -355.0 / 33.0,
            46732.0 / 5247.0,
            49.0 / 176.0,
            -5103.0 / 18656.0,
        ],
        &[
            35.0 / 384.0,
            0.0,
            500.0 / 1113.0,
            125.0 / 192.0,
            -2187.0 / 6784.0,
            11.0 / 84.0,
        ],
    ];
    /// 5th-order weights (= the last row of A: first same as last).
    pub const B: [f64; 7] = [
        35.0 / 384.0,
        0.0,
        500.0 / 1113.0,
        125.0 / 192.0,
        -2187.0 / 6784.0,
        11.0 / 84.0,
        0.0,
    ];
    /// Dense output (4th-order continuous extension, `dopri5.f` d1..d7).
    pub const D: [f64; 7] = [
        -12715105075.0 / 11282082432.0,
        0.0,
        87487479700.0 / 32700410799.0,
        -10690763975.0 / 1880347072.0,
        701980252875.0 / 199316789632.0,
        -1453857185.0 / 822651844.0,
        69997945.0 / 29380423.0,
    ];
    /// `b − b̂` (5th minus embedded 4th order), `dopri5.f` e1..e7.
    pub const E: [f64; 7] = [
        71.0 / 57600.0,
        0.0,
        -71.0 / 16695.0,
        71.0 / 1920.0,
        -17253.0 / 339200.0,
        22.0 / 525.0,
        -1.0 / 40.0,
    ];
}

#[allow(clippy::excessive_precision)] // coefficients verbatim from dop853.f
/// Dormand & Prince 8(5,3) (Hairer I, §II.5 and `dop853.f`, coefficient
/// values as published with the code).
mod dop853 {
    pub const C: [f64; 12] = [
        0.0,
        0.526001519587677318785587544488e-01,
        0.789002279381515978178381316732e-01,
        0.118350341907227396726757197510e+00,
        0.281649658092772603273242802490e+00,
        0.333333333333333333333333333333e+00,
        0.25e+00,
        0.307692307692307692307692307692e+00,
        0.651282051282051282051282051282e+00,
        0.6e+00,
        0.857142857142857142857142857142e+00,
        1.0,
    ];
    pub const A: [&[f64]; 12] = [
        &[],
        &[5.26001519587677318785587544488e-2],
        &[
            1.97250569845378994544595329183e-2,
            5.91751709536136983633785987549e-2,
        ],
        &[
            2.95875854768068491816892993775e-2,
            0.0,
            8.87627564304205475450678981324e-2,
        ],
        &[
            2.41365134159266685502369798665e-1,
            0.0,
            -8.84549479328286085344864962717e-1,
            9.24834003261792003115737966543e-1,
        ],
        &[
            3.7037037037037037037037037037e-2,
            0.0,
            0.0,
            1.70828608729473871279604482173e-1,
            1.25467687566822425016691814123e-1,
        ],
        &[
            3.7109375e-2,
            0.0,
            0.0,
            1.70252211019544039314978060272e-1,
            6.02165389804559606850219397283e-2,
            -1.7578125e-2,
        ],
        &[
            3.70920001185047927108779319836e-2,
            0.0,
            0.0,
            1.70383925712239993810214054705e-1,
            1.07262030446373284651809199168e-1,
            -1.53194377486244017527936158236e-2,
            8.27378916381402288758473766002e-3,
        ],
        &[
            6.24110958716075717114429577812e-1,
            0.0,
            0.0,
            -3.36089262944694129406857109825e0,
            -8.68219346841726006818189891453e-1,
            2.75920996994467083049415600797e1,
            2.01540675504778934086186788979e1,
            -4.34898841810699588477366255144e1,
        ],
        &[
            4.77662536438264365890433908527e-1,
            0.0,
            0.0,
            -2.48811461997166764192642586468e0,
            -5.90290826836842996371446475743e-1,
            2.12300514481811942347288949897e1,
            1.52792336328824235832596922938e1,
            -3.32882109689848629194453265587e1,
            -2.03312017085086261358222928593e-2,
        ],
        &[
            -9.3714243008598732571704021658e-1,
            0.0,
            0.0,
            5.18637242884406370830023853209e0,
            1.09143734899672957818500254654e0,
            -8.14978701074692612513997267357e0,
            -1.85200656599969598641566180701e1,
            2.27394870993505042818970056734e1,
            2.49360555267965238987089396762e0,
            -3.0467644718982195003823669022e0,
        ],
        &[
            2.27331014751653820792359768449e0,
            0.0,
            0.0,
            -1.05344954667372501984066689879e1,
            -2.00087205822486249909675718444e0,
            -1.79589318631187989172765950534e1,
            2.79488845294199600508499808837e1,
            -2.85899827713502369474065508674e0,
            -8.87285693353062954433549289258e0,
            1.23605671757943030647266201528e1,
            6.43392746015763530355970484046e-1,
        ],
    ];
    /// 8th-order weights.
    pub const B: [f64; 12] = [
        5.42937341165687622380535766363e-2,
        0.0,
        0.0,
        0.0,
        0.0,
        4.45031289275240888144113950566e0,
        1.89151789931450038304281599044e0,
        -5.8012039600105847814672114227e0,
        3.1116436695781989440891606237e-1,
        -1.52160949662516078556178806805e-1,
        2.01365400804030348374776537501e-1,
        4.47106157277725905176885569043e-2,
    ];
    /// 3rd-order embedded weights on stages 1, 9 and 12 (`bhh1..3`).
    pub const BHH: [(usize, f64); 3] = [
        (0, 0.244094488188976377952755905512e+00),
        (8, 0.733846688281611857341361741547e+00),
        (11, 0.220588235294117647058823529412e-01),
    ];
    /// Extra stages 14-16 of the 7th-order continuous extension (`dop853.f`
    /// `c14..c16`, `a141..a1615`); index j = stage j+1, stage 13 = f(x_new).
    pub const C_DENSE: [f64; 3] = [0.1, 0.2, 0.777777777777777777777777777778e+00];
    pub const A_DENSE: [[f64; 15]; 3] = [
        [
            5.61675022830479523392909219681e-2,
            0.0,
            0.0,
            0.0,
            0.0,
            0.0,
            2.53500210216624811088794765333e-1,
            -2.46239037470802489917441475441e-1,
            -1.24191423263816360469010140626e-1,
            1.5329179827876569731206322685e-1,
            8.20105229563468988491666602057e-3,
            7.56789766054569976138603589584e-3,
            -8.298e-3,
            0.0,
            0.0,
        ],
        [
            3.18346481635021405060768473261e-2,
            0.0,
            0.0,
            0.0,
            0.0,
            2.83009096723667755288322961402e-2,
            5.35419883074385676223797384372e-2,
            -5.49237485713909884646569340306e-2,
            0.0,
            0.0,
            -1.08347328697249322858509316994e-4,
            3.82571090835658412954920192323e-4,
            -3.40465008687404560802977114492e-4,
            1.41312443674632500278074618366e-1,
            0.0,
        ],
        [
            -4.28896301583791923408573538692e-1,
            0.0,
            0.0,
            0.0,
            0.0,
            -4.69762141536116384314449447206e0,
            7.68342119606259904184240953878e0,
            4.06898981839711007970213554331e0,
            3.56727187455281109270669543021e-1,
            0.0,
            0.0,
            0.0,
            -1.39902416515901462129418009734e-3,
            2.9475147891527723389556272149e0,
            -9.15095847217987001081870187138e0,
        ],
    ];
    /// Dense-output weights `d41..d716` (rows 4-7 of `dop853.f`), index j = stage j+1.
    pub const D: [[f64; 16]; 4] = [
        [
            -0.84289382761090128651353491142e+01,
            0.0,
            0.0,
            0.0,
            0.0,
            0.56671495351937776962531783590e+00,
            -0.30689499459498916912797304727e+01,
            0.23846676565120698287728149680e+01,
            0.21170345824450282767155149946e+01,
            -0.87139158377797299206789907490e+00,
            0.22404374302607882758541771650e+01,
            0.63157877876946881815570249290e+00,
            -0.88990336451333310820698117400e-01,
            0.18148505520854727256656404962e+02,
            -0.91946323924783554000451984436e+01,
            -0.44360363875948939664310572000e+01,
        ],
        [
            0.10427508642579134603413151009e+02,
            0.0,
            0.0,
            0.0,
            0.0,
            0.24228349177525818288430175319e+03,
            0.16520045171727028198505394887e+03,
            -0.37454675472269020279518312152e+03,
            -0.22113666853125306036270938578e+02,
            0.77334326684722638389603898808e+01,
            -0.30674084731089398182061213626e+02,
            -0.93321305264302278729567221706e+01,
            0.15697238121770843886131091075e+02,
            -0.31139403219565177677282850411e+02,
            -0.93529243588444783865713862664e+01,
            0.35816841486394083752465898540e+02,
        ],
        [
            0.19985053242002433820987653617e+02,
            0.0,
            0.0,
            0.0,
            0.0,
            -0.38703730874935176555105901742e+03,
            -0.18917813819516756882830838328e+03,
            0.52780815920542364900561016686e+03,
            -0.11573902539959630126141871134e+02,
            0.68812326946963000169666922661e+01,
            -0.10006050966910838403183860980e+01,
            0.77771377980534432092869265740e+00,
            -0.27782057523535084065932004339e+01,
            -0.60196695231264120758267380846e+02,
            0.84320405506677161018159903784e+02,
            0.11992291136182789328035130030e+02,
        ],
        [
            -0.25693933462703749003312586129e+02,
            0.0,
            0.0,
            0.0,
            0.0,
            -0.15418974869023643374053993627e+03,
            -0.23152937917604549567536039109e+03,
            0.35763911791061412378285349910e+03,
            0.93405324183624310003907691704e+02,
            -0.37458323136451633156875139351e+02,
            0.10409964950896230045147246184e+03,
            0.29840293426660503123344363579e+02,
            -0.43533456590011143754432175058e+02,
            0.96324553959188282948394950600e+02,
            -0.39177261675615439165231486172e+02,
            -0.14972683625798562581422125276e+03,
        ],
    ];
    /// 5th-order error estimate weights (`er1..er12`).
    pub const ER: [f64; 12] = [
        0.1312004499419488073250102996e-01,
        0.0,
        0.0,
        0.0,
        0.0,
        -0.1225156446376204440720569753e+01,
        -0.4957589496572501915214079952e+00,
        0.1664377182454986536961530415e+01,
        -0.3503288487499736816886487290e+00,
        0.3341791187130174790297318841e+00,
        0.8192320648511571246570742613e-01,
        -0.2235530786388629525884427845e-01,
    ];
}

// ---------------------------------------------------------------------------
// Adaptive embedded Runge-Kutta
// ---------------------------------------------------------------------------

/// Embedded Runge-Kutta pair for [`Adaptive`].
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum AdaptiveMethod {
    /// Dormand-Prince 5(4), 6 evaluations per step (FSAL).
    Dopri5,
    /// Dormand-Prince 8(5,3), 12 evaluations per step; the better choice at
    /// tight tolerances (≤ 1e-8).
    Dop853,
}

impl AdaptiveMethod {
    fn stages(self) -> usize {
        match self {
            Self::Dopri5 => 7,
            Self::Dop853 => 12,
        }
    }
    fn order(self) -> f64 {
        match self {
            Self::Dopri5 => 5.0,
            Self::Dop853 => 8.0,
        }
    }
    fn c(self) -> &'static [f64] {
        match self {
            Self::Dopri5 => &dopri5::C,
            Self::Dop853 => &dop853::C,
        }
    }
    fn a(self) -> &'static [&'static [f64]] {
        match self {
            Self::Dopri5 => &dopri5::A,
            Self::Dop853 => &dop853::A,
        }
    }
    fn b(self) -> &'static [f64] {
        match self {
            Self::Dopri5 => &dopri5::B,
            Self::Dop853 => &dop853::B,
        }
    }
    /// Step-size controller of the reference codes: exponent `α`, Lund
    /// stabilisation `β`, and the bounds `fac1 ≤ h_new/h ≤ fac2`.
    fn controller(self) -> (f64, f64, f64, f64) {
        match self {
            // dopri5.f: beta = 0.04, expo1 = 0.2 - beta * 0.75, fac1 = 0.2, fac2 = 10
            Self::Dopri5 => (0.2 - 0.04 * 0.75, 0.04, 0.2, 10.0),
            // dop853.f: beta = 0, expo1 = 1/8, fac1 = 0.333, fac2 = 6
            Self::Dop853 => (1.0 / 8.0, 0.0, 0.333, 6.0),
        }
    }
}

/// Tolerances and step limits for [`Adaptive`]. The error of a step is
/// measured per component of `x` with the weight `atol + rtol·max(|x|, |x_new|)`
/// and combined as an RMS norm (Hairer I, eq. II.4.11); a step is accepted when
/// that norm is ≤ 1.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct AdaptiveOptions {
    /// Relative tolerance.
    pub rtol: f64,
    /// Absolute tolerance.
    pub atol: f64,
    /// First step; `None` = Hairer's starting-step heuristic (`hinit`).
    pub initial_step: Option<f64>,
    /// Largest step allowed (default: unlimited).
    pub max_step: f64,
    /// Safety factor of the step-size controller (0.9 in the reference codes).
    pub safety: f64,
    /// Keep the continuous extension of every accepted step for
    /// [`Adaptive::interpolate`] (free for DOPRI5, 3 extra evaluations per step
    /// for DOP853).
    pub dense_output: bool,
}

impl AdaptiveOptions {
    /// The given tolerances, Hairer's starting step, no step limit, safety 0.9, no dense output.
    pub fn new(rtol: f64, atol: f64) -> Self {
        Self {
            rtol,
            atol,
            initial_step: None,
            max_step: f64::INFINITY,
            safety: 0.9,
            dense_output: false,
        }
    }

    /// Checks that the tolerances and step limits can work.
    pub fn validate(&self) -> Result<(), IntegrationError> {
        let ok = |v: f64| v.is_finite() && v >= 0.0;
        if !ok(self.rtol) || !ok(self.atol) {
            return Err(IntegrationError::InvalidOptions(
                "rtol and atol must be finite and >= 0",
            ));
        }
        if self.rtol == 0.0 && self.atol == 0.0 {
            return Err(IntegrationError::InvalidOptions(
                "rtol and atol cannot both be 0",
            ));
        }
        if !(self.max_step > 0.0) {
            return Err(IntegrationError::InvalidOptions("max_step must be > 0"));
        }
        if let Some(h) = self.initial_step
            && !(h > 0.0 && h.is_finite())
        {
            return Err(IntegrationError::InvalidOptions(
                "initial_step must be finite and > 0",
            ));
        }
        if !(self.safety > 0.0 && self.safety <= 1.0) {
            return Err(IntegrationError::InvalidOptions("safety must be in (0, 1]"));
        }
        Ok(())
    }
}

/// Counters of an [`Adaptive`] integrator.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq)]
pub struct AdaptiveStats {
    /// Accepted steps.
    pub accepted: u64,
    /// Rejected steps.
    pub rejected: u64,
    /// Derivative evaluations.
    pub evaluations: u64,
}

/// Result of one accepted [`Adaptive::step`].
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct StepOutcome {
    /// Step actually taken: `t_new = t + h`.
    pub h: f64,
    /// Steps rejected before this one was accepted.
    pub rejected: u32,
}

/// Adaptive embedded Runge-Kutta integrator with error control (DOPRI5 /
/// DOP853). Work buffers are allocated in [`Adaptive::new`]; stepping does not
/// allocate.
#[derive(Debug, Clone)]
pub struct Adaptive {
    method: AdaptiveMethod,
    options: AdaptiveOptions,
    n: usize,
    /// Stage derivatives, row `i` = `k_{i+1}` (DOP853: row 12 = f(x_new),
    /// rows 13-15 = dense-output stages).
    k: Vec<f64>,
    /// Coefficients of the continuous extension of the last accepted step
    /// (`rcont` of the reference codes), valid on `[dense_t, dense_t + dense_h]`.
    cont: Vec<f64>,
    dense_t: f64,
    dense_h: f64,
    dense_valid: bool,
    stage: Vec<f64>,
    x_new: Vec<f64>,
    /// `k[0..n]` holds `f(t, x)` of the current point (first same as last).
    derivative_valid: bool,
    /// Proposed next step size.
    h_next: Option<f64>,
    err_old: f64,
    last_rejected: bool,
    /// Counters since construction.
    pub stats: AdaptiveStats,
}

impl Adaptive {
    /// An integrator of `n`-dimensional states (buffers allocated here);
    /// fails if `options` cannot work.
    pub fn new(
        method: AdaptiveMethod,
        n: usize,
        options: AdaptiveOptions,
    ) -> Result<Self, IntegrationError> {
        options.validate()?;
        Ok(Self {
            method,
            options,
            n,
            k: vec![0.0; Self::stage_rows(method, options.dense_output) * n],
            cont: if options.dense_output {
                vec![0.0; Self::cont_rows(method) * n]
            } else {
                Vec::new()
            },
            dense_t: 0.0,
            dense_h: 0.0,
            dense_valid: false,
            stage: vec![0.0; n],
            x_new: vec![0.0; n],
            derivative_valid: false,
            h_next: options.initial_step,
            err_old: 1e-4,
            last_rejected: false,
            stats: AdaptiveStats::default(),
        })
    }

    fn stage_rows(method: AdaptiveMethod, dense: bool) -> usize {
        match (method, dense) {
            (AdaptiveMethod::Dopri5, _) => 7,
            (AdaptiveMethod::Dop853, false) => 13,
            (AdaptiveMethod::Dop853, true) => 16,
        }
    }

    fn cont_rows(method: AdaptiveMethod) -> usize {
        match method {
            AdaptiveMethod::Dopri5 => 5,
            AdaptiveMethod::Dop853 => 8,
        }
    }

    /// The method it was built with.
    pub fn method(&self) -> AdaptiveMethod {
        self.method
    }

    /// The interval `[t, t + h]` of the last accepted step, if dense output is on
    /// and a step has been taken.
    pub fn dense_interval(&self) -> Option<(f64, f64)> {
        self.dense_valid
            .then_some((self.dense_t, self.dense_t + self.dense_h))
    }

    /// Evaluates the continuous extension of the last accepted step at `t`
    /// (Hairer I, §II.6; `contd5` / `contd8`): 4th order for DOPRI5, 7th for
    /// DOP853. `t` must lie in [`Adaptive::dense_interval`] (a small
    /// extrapolation is tolerated: 1e-9 of the step).
    pub fn interpolate(&self, t: f64, out: &mut [f64]) -> Result<(), IntegrationError> {
        let n = self.n;
        if out.len() != n {
            return Err(IntegrationError::DimensionMismatch {
                expected: n,
                got: out.len(),
            });
        }
        if !self.dense_valid {
            return Err(IntegrationError::InvalidOptions(
                "no dense output: enable dense_output and take a step",
            ));
        }
        let s = (t - self.dense_t) / self.dense_h;
        if !(-1e-9..=1.0 + 1e-9).contains(&s) {
            return Err(IntegrationError::InvalidOptions(
                "interpolation time outside the last step",
            ));
        }
        let s1 = 1.0 - s;
        let r = |row: usize, m: usize| self.cont[row * n + m];
        for (m, o) in out.iter_mut().enumerate() {
            *o = match self.method {
                AdaptiveMethod::Dopri5 => {
                    r(0, m) + s * (r(1, m) + s1 * (r(2, m) + s * (r(3, m) + s1 * r(4, m))))
                }
                AdaptiveMethod::Dop853 => {
                    let conpar = r(4, m) + s * (r(5, m) + s1 * (r(6, m) + s * r(7, m)));
                    r(0, m) + s * (r(1, m) + s1 * (r(2, m) + s * (r(3, m) + s1 * conpar)))
                }
            };
        }
        Ok(())
    }

    /// Builds the continuous extension of the step `(t, x) → (t + h, x_new)`;
    /// `k` holds the stages and f(x_new) (DOPRI5 row 6, DOP853 row 12).
    fn build_dense<F: Ode + ?Sized>(&mut self, f: &mut F, t: f64, x: &[f64], h: f64) {
        let n = self.n;
        let fnew_row = match self.method {
            AdaptiveMethod::Dopri5 => 6,
            AdaptiveMethod::Dop853 => 12,
        };
        if self.method == AdaptiveMethod::Dop853 {
            // Stages 14-16 (dop853.f): rows 13, 14, 15.
            for (e, row) in (13..16).enumerate() {
                let (done, rest) = self.k.split_at_mut(row * n);
                for m in 0..n {
                    let mut acc = 0.0;
                    for (j, &a) in dop853::A_DENSE[e].iter().enumerate() {
                        if a != 0.0 {
                            acc += a * done[j * n + m];
                        }
                    }
                    self.stage[m] = x[m] + h * acc;
                }
                f.rhs(t + dop853::C_DENSE[e] * h, &self.stage, &mut rest[..n]);
                self.stats.evaluations += 1;
            }
        }
        let k = &self.k;
        let cont = &mut self.cont;
        for m in 0..n {
            let ydiff = self.x_new[m] - x[m];
            let bspl = h * k[m] - ydiff;
            cont[m] = x[m];
            cont[n + m] = ydiff;
            cont[2 * n + m] = bspl;
            cont[3 * n + m] = ydiff - h * k[fnew_row * n + m] - bspl;
            match self.method {
                AdaptiveMethod::Dopri5 => {
                    cont[4 * n + m] = h * (0..7).map(|j| dopri5::D[j] * k[j * n + m]).sum::<f64>();
                }
                AdaptiveMethod::Dop853 => {
                    for (row, d) in dop853::D.iter().enumerate() {
                        cont[(4 + row) * n + m] =
                            h * (0..16).map(|j| d[j] * k[j * n + m]).sum::<f64>();
                    }
                }
            }
        }
        self.dense_t = t;
        self.dense_h = h;
        self.dense_valid = true;
    }

    /// The step size the controller proposes next (after the first step).
    pub fn proposed_step(&self) -> Option<f64> {
        self.h_next
    }

    /// Forget the cached derivative `f(t, x)` (call after changing `x` or the
    /// right-hand side between steps, e.g. when a sampled input changes).
    /// Renormalising quaternions does not require it: the cached derivative is
    /// then off by the size of the correction, below the local error.
    pub fn invalidate_derivative(&mut self) {
        self.derivative_valid = false;
    }

    /// Advances `(t, x)` by one accepted step of at most `t_max − t`,
    /// rejecting and retrying with smaller steps as the error control demands.
    /// A step that would end just short of `t_max` (within 1 %) is stretched
    /// to end on it, so output times are hit exactly.
    pub fn step<F: Ode + ?Sized>(
        &mut self,
        f: &mut F,
        t: f64,
        x: &mut [f64],
        t_max: f64,
    ) -> Result<StepOutcome, IntegrationError> {
        let n = self.n;
        if x.len() != n {
            return Err(IntegrationError::DimensionMismatch {
                expected: n,
                got: x.len(),
            });
        }
        if !(t_max > t) {
            return Ok(StepOutcome {
                h: 0.0,
                rejected: 0,
            });
        }
        if !self.derivative_valid {
            f.rhs(t, x, &mut self.k[..n]);
            self.stats.evaluations += 1;
            self.derivative_valid = true;
        }
        if !all_finite(x) || !all_finite(&self.k[..n]) {
            self.derivative_valid = false;
            return Err(IntegrationError::NonFinite { t });
        }
        let mut h = match self.h_next {
            Some(h) => h,
            None => self.initial_step(f, t, x, t_max),
        }
        .min(self.options.max_step);
        let mut rejected = 0;
        loop {
            let remaining = t_max - t;
            let mut unclipped = None;
            if t + 1.01 * h >= t_max && remaining <= self.options.max_step {
                unclipped = Some(h);
                h = remaining;
            }
            if !(h > 16.0 * f64::EPSILON * t.abs().max(f64::MIN_POSITIVE)) || !h.is_finite() {
                return Err(IntegrationError::StepSizeTooSmall { t, h });
            }
            let err = self.attempt(f, t, x, h);
            if err <= 1.0 {
                self.accept(f, t, x, h, err, unclipped);
                return Ok(StepOutcome { h, rejected });
            }
            rejected += 1;
            self.stats.rejected += 1;
            self.last_rejected = true;
            h /= self.shrink_factor(err);
        }
    }

    /// Takes the attempted step of `h` (error norm `err`) into `x` and sets
    /// the next step (dopri5.f / dop853.f step-size update). `unclipped`: the
    /// step before it was shortened to land on `t_max`.
    fn accept<F: Ode + ?Sized>(&mut self, f: &mut F, t: f64, x: &mut [f64], h: f64, err: f64, unclipped: Option<f64>) {
        let n = self.n;
        let (alpha, beta, fac1, fac2) = self.method.controller();
        let fac11 = err.powf(alpha);
        let fac = (fac11 / self.err_old.powf(beta) / self.options.safety).clamp(1.0 / fac2, 1.0 / fac1);
        let mut h_new = h / fac;
        if self.last_rejected {
            h_new = h_new.min(h);
        }
        if let Some(before_clip) = unclipped {
            h_new = h_new.max(before_clip);
        }
        self.err_old = err.max(1e-4);
        self.last_rejected = false;
        self.h_next = Some(h_new.min(self.options.max_step));
        // f(x_new): DOPRI5's last stage (FSAL); DOP853 evaluates it (row 12).
        let fnew_row = match self.method {
            AdaptiveMethod::Dopri5 => 6,
            AdaptiveMethod::Dop853 => {
                f.rhs(t + h, &self.x_new, &mut self.k[12 * n..13 * n]);
                self.stats.evaluations += 1;
                12
            }
        };
        if self.options.dense_output {
            self.build_dense(f, t, x, h);
        }
        x.copy_from_slice(&self.x_new);
        self.k.copy_within(fnew_row * n..(fnew_row + 1) * n, 0);
        self.stats.accepted += 1;
    }

    /// What a rejected step of error norm `err` is divided by (a NaN error,
    /// e.g. a singular point inside the step, shrinks by the largest allowed factor).
    fn shrink_factor(&self, err: f64) -> f64 {
        let (alpha, _, fac1, _) = self.method.controller();
        if err.is_finite() { (err.powf(alpha) / self.options.safety).min(1.0 / fac1) } else { 1.0 / fac1 }
    }

    /// Hairer's starting step (`hinit` in dopri5.f / dop853.f; Hairer I, §II.4).
    fn initial_step<F: Ode + ?Sized>(&mut self, f: &mut F, t: f64, x: &[f64], t_max: f64) -> f64 {
        let n = self.n;
        let (rtol, atol) = (self.options.rtol, self.options.atol);
        let order = self.method.order();
        let h_max = self.options.max_step.min(t_max - t);
        let (mut dnf, mut dny) = (0.0, 0.0);
        for i in 0..n {
            let sk = atol + rtol * x[i].abs();
            dnf += (self.k[i] / sk).powi(2);
            dny += (x[i] / sk).powi(2);
        }
        let mut h = if dnf <= 1e-10 || dny <= 1e-10 {
            1e-6
        } else {
            (dny / dnf).sqrt() * 0.01
        };
        h = h.min(h_max);
        for i in 0..n {
            self.stage[i] = x[i] + h * self.k[i];
        }
        // x_new is free between steps: use it for f(t + h, x + h f0).
        f.rhs(t + h, &self.stage, &mut self.x_new);
        self.stats.evaluations += 1;
        let mut der2: f64 = 0.0;
        for i in 0..n {
            let sk = atol + rtol * x[i].abs();
            der2 += ((self.x_new[i] - self.k[i]) / sk).powi(2);
        }
        let der2 = der2.sqrt() / h;
        let der12 = der2.abs().max(dnf.sqrt());
        let h1 = if der12 <= 1e-15 || !der12.is_finite() {
            (h * 1e-3).max(1e-6)
        } else {
            (0.01 / der12).powf(1.0 / order)
        };
        (100.0 * h).min(h1).min(h_max)
    }

    /// One trial step of size `h` from `(t, x)`; leaves the candidate in
    /// `x_new` and returns the scaled error norm (NaN if anything is not finite).
    fn attempt<F: Ode + ?Sized>(&mut self, f: &mut F, t: f64, x: &[f64], h: f64) -> f64 {
        let n = self.n;
        let (a, b, c) = (self.method.a(), self.method.b(), self.method.c());
        let stages = self.method.stages();
        for i in 1..stages {
            let (done, rest) = self.k.split_at_mut(i * n);
            for m in 0..n {
                let mut s = 0.0;
                for (j, &aij) in a[i].iter().enumerate() {
                    if aij != 0.0 {
                        s += aij * done[j * n + m];
                    }
                }
                self.stage[m] = x[m] + h * s;
            }
            f.rhs(t + c[i] * h, &self.stage, &mut rest[..n]);
        }
        self.stats.evaluations += stages as u64 - 1;
        let k = &self.k;
        for m in 0..n {
            let mut s = 0.0;
            for (j, &bj) in b.iter().enumerate() {
                if bj != 0.0 {
                    s += bj * k[j * n + m];
                }
            }
            self.x_new[m] = x[m] + h * s;
        }
        let err = self.error_norm(x, h);
        if !all_finite(&self.x_new) || !all_finite(&self.k[..stages * n]) {
            f64::NAN
        } else {
            err
        }
    }

    /// The scaled norm of the embedded error estimate of the step just
    /// attempted (`k` filled, candidate in `x_new`).
    fn error_norm(&self, x: &[f64], h: f64) -> f64 {
        let (n, k) = (self.n, &self.k);
        let (rtol, atol) = (self.options.rtol, self.options.atol);
        match self.method {
            AdaptiveMethod::Dopri5 => {
                let mut sum = 0.0;
                for m in 0..n {
                    let e: f64 = (0..7).map(|j| dopri5::E[j] * k[j * n + m]).sum::<f64>() * h;
                    let sk = atol + rtol * x[m].abs().max(self.x_new[m].abs());
                    sum += (e / sk).powi(2);
                }
                (sum / n.max(1) as f64).sqrt()
            }
            AdaptiveMethod::Dop853 => {
                // dop853.f: err = |h| err5² / sqrt(n (err5² + 0.01 err3²)) (squared norms)
                let (mut err5, mut err3) = (0.0, 0.0);
                for m in 0..n {
                    let sk = atol + rtol * x[m].abs().max(self.x_new[m].abs());
                    let high: f64 = (0..12).map(|j| dop853::B[j] * k[j * n + m]).sum();
                    let low: f64 = dop853::BHH.iter().map(|&(j, w)| w * k[j * n + m]).sum();
                    err3 += ((high - low) / sk).powi(2);
                    let e5: f64 = (0..12).map(|j| dop853::ER[j] * k[j * n + m]).sum();
                    err5 += (e5 / sk).powi(2);
                }
                let mut deno = err5 + 0.01 * err3;
                if deno <= 0.0 {
                    deno = 1.0;
                }
                h.abs() * err5 * (1.0 / (n.max(1) as f64 * deno)).sqrt()
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn tableaus_satisfy_row_sum_and_low_order_conditions() {
        for method in [AdaptiveMethod::Dopri5, AdaptiveMethod::Dop853] {
            let (a, b, c) = (method.a(), method.b(), method.c());
            for i in 0..method.stages() {
                let row: f64 = a[i].iter().sum();
                assert!(
                    (row - c[i]).abs() < 1e-13,
                    "{method:?} row {i}: {row} vs c {}",
                    c[i]
                );
            }
            let sum_b: f64 = b.iter().sum();
            let sum_bc: f64 = b.iter().zip(c).map(|(b, c)| b * c).sum();
            let sum_bc2: f64 = b.iter().zip(c).map(|(b, c)| b * c * c).sum();
            assert!((sum_b - 1.0).abs() < 1e-13, "{method:?}");
            assert!((sum_bc - 0.5).abs() < 1e-13, "{method:?}");
            assert!((sum_bc2 - 1.0 / 3.0).abs() < 1e-13, "{method:?}");
        }
        // The error weights annihilate polynomials of low degree: sum(E) = 0.
        let e: f64 = dopri5::E.iter().sum();
        assert!(e.abs() < 1e-15);
        let er: f64 = dop853::ER.iter().sum();
        assert!(er.abs() < 1e-13);
        let bhh: f64 = dop853::BHH.iter().map(|p| p.1).sum();
        assert!((bhh - 1.0).abs() < 1e-13);
    }

    /// Circular Kepler orbit `r'' = −r/|r|³`, exact solution `(cos t, sin t)`.
    fn kepler(_t: f64, x: &[f64], dx: &mut [f64]) {
        let r3 = (x[0] * x[0] + x[1] * x[1]).powf(1.5);
        dx[0] = x[2];
        dx[1] = x[3];
        dx[2] = -x[0] / r3;
        dx[3] = -x[1] / r3;
    }

    fn fixed_step_error(method: Option<AdaptiveMethod>, steps: usize) -> f64 {
        let t_end = 2.0;
        let h = t_end / steps as f64;
        let mut x = [1.0, 0.0, 0.0, 1.0];
        let mut f = kepler;
        match method {
            None => {
                let mut rk4 = Rk4::new(4);
                for i in 0..steps {
                    rk4.step(&mut f, i as f64 * h, h, &mut x).unwrap();
                }
            }
            Some(m) => {
                let mut ark = Adaptive::new(m, 4, AdaptiveOptions::new(1e-3, 1e-3)).unwrap();
                for i in 0..steps {
                    f(i as f64 * h, &x, &mut ark.k[..4]);
                    ark.attempt(&mut f, i as f64 * h, &x, h);
                    x.copy_from_slice(&ark.x_new);
                }
            }
        }
        let exact = [t_end.cos(), t_end.sin(), -t_end.sin(), t_end.cos()];
        crate::linalg::max_abs(x.iter().zip(&exact).map(|(a, b)| a - b))
    }

    #[test]
    fn fixed_step_convergence_orders_are_4_5_and_8() {
        for (method, order, coarse) in [
            (None, 4.0, 40),
            (Some(AdaptiveMethod::Dopri5), 5.0, 80),
            (Some(AdaptiveMethod::Dop853), 8.0, 8),
        ] {
            let e1 = fixed_step_error(method, coarse);
            let e2 = fixed_step_error(method, 2 * coarse);
            let observed = (e1 / e2).log2();
            assert!(
                (observed - order).abs() < 0.4,
                "{method:?}: errors {e1:e} {e2:e}, order {observed}"
            );
            println!("{method:?}: observed order {observed:.2} (errors {e1:e}, {e2:e})");
        }
    }

    #[test]
    fn dense_stage_rows_sum_to_their_nodes() {
        for (e, row) in dop853::A_DENSE.iter().enumerate() {
            let sum: f64 = row.iter().sum();
            assert!(
                (sum - dop853::C_DENSE[e]).abs() < 1e-13,
                "stage {}: {sum}",
                e + 14
            );
        }
    }

    /// Error of the continuous extension at mid-step, one step from the exact
    /// circular orbit: O(h^(p+1)) with p = 4 (DOPRI5) and 7 (DOP853).
    fn dense_midpoint_error(method: AdaptiveMethod, h: f64) -> f64 {
        let mut options = AdaptiveOptions::new(1.0, 1.0); // accept any step
        options.dense_output = true;
        options.initial_step = Some(h);
        let mut ark = Adaptive::new(method, 4, options).unwrap();
        let mut x = [1.0, 0.0, 0.0, 1.0];
        let s = ark.step(&mut kepler, 0.0, &mut x, 10.0).unwrap();
        assert_eq!(s.h, h);
        assert_eq!(ark.dense_interval(), Some((0.0, h)));
        // End points reproduce the step exactly.
        let mut end = [0.0; 4];
        ark.interpolate(h, &mut end).unwrap();
        assert!(end.iter().zip(&x).all(|(a, b)| (a - b).abs() < 1e-15));
        let mut mid = [0.0; 4];
        ark.interpolate(0.5 * h, &mut mid).unwrap();
        let tm = 0.5 * h;
        let exact = [tm.cos(), tm.sin(), -tm.sin(), tm.cos()];
        crate::linalg::max_abs(mid.iter().zip(&exact).map(|(a, b)| a - b))
    }

    #[test]
    fn dense_output_has_orders_4_and_7() {
        for (method, order, h) in [
            (AdaptiveMethod::Dopri5, 4.0, 0.2),
            (AdaptiveMethod::Dop853, 7.0, 0.4),
        ] {
            let (e1, e2) = (
                dense_midpoint_error(method, h),
                dense_midpoint_error(method, h / 2.0),
            );
            let observed = (e1 / e2).log2() - 1.0;
            println!(
                "{method:?} dense output: observed order {observed:.2} (errors {e1:e}, {e2:e})"
            );
            assert!(
                (observed - order).abs() < 0.6,
                "{method:?}: {e1:e} {e2:e} order {observed}"
            );
        }
        let ark =
            Adaptive::new(AdaptiveMethod::Dopri5, 4, AdaptiveOptions::new(1e-6, 1e-6)).unwrap();
        assert!(
            ark.interpolate(0.0, &mut [0.0; 4]).is_err(),
            "no step taken yet"
        );
    }

    #[test]
    fn adaptive_meets_tolerance_and_hits_end_exactly() {
        for method in [AdaptiveMethod::Dopri5, AdaptiveMethod::Dop853] {
            for tol in [1e-6, 1e-10] {
                let mut ark = Adaptive::new(method, 4, AdaptiveOptions::new(tol, tol)).unwrap();
                let mut f = kepler;
                let (mut t, mut x) = (0.0, [1.0, 0.0, 0.0, 1.0]);
                let t_end = 10.0;
                while t < t_end {
                    let s = ark.step(&mut f, t, &mut x, t_end).unwrap();
                    t = if t + s.h >= t_end { t_end } else { t + s.h };
                }
                assert_eq!(t, t_end);
                let err = (x[0] - t_end.cos()).abs().max((x[1] - t_end.sin()).abs());
                // global error over ~1.6 orbits stays within a small multiple of tol
                assert!(err < 200.0 * tol, "{method:?} tol {tol}: err {err:e}");
                assert!(err > 1e-3 * tol, "suspiciously exact: {err:e}");
                assert!(ark.stats.accepted > 5);
            }
        }
    }

    #[test]
    fn nan_derivative_is_an_error_not_a_panic() {
        let mut ark =
            Adaptive::new(AdaptiveMethod::Dopri5, 1, AdaptiveOptions::new(1e-8, 1e-8)).unwrap();
        // ẋ = 1/(1 - t) blows up at t = 1; beyond it the derivative is NaN.
        let mut f = |t: f64, _x: &[f64], dx: &mut [f64]| {
            dx[0] = if t < 1.0 { 1.0 / (1.0 - t) } else { f64::NAN }
        };
        let (mut t, mut x) = (0.0, [0.0]);
        let result = loop {
            match ark.step(&mut f, t, &mut x, 2.0) {
                Ok(s) => t += s.h,
                Err(e) => break e,
            }
            assert!(t < 2.0, "integrated through a singularity");
        };
        assert!(matches!(
            result,
            IntegrationError::StepSizeTooSmall { .. } | IntegrationError::NonFinite { .. }
        ));
        assert!(t < 1.0);
        assert!(
            Adaptive::new(AdaptiveMethod::Dopri5, 1, AdaptiveOptions::new(-1.0, 1e-8)).is_err()
        );
        assert!(Adaptive::new(AdaptiveMethod::Dopri5, 1, AdaptiveOptions::new(0.0, 0.0)).is_err());
        assert!(
            Adaptive::new(
                AdaptiveMethod::Dopri5,
                1,
                AdaptiveOptions::new(f64::NAN, 1.0)
            )
            .is_err()
        );
    }
}
