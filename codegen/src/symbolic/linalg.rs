//! 3-vectors and 3x3 matrices of expressions, for derivations that read like
//! the equations (`ctx.cross(w, r)`, `ctx.mat_vec(&r, x)`).

use super::expr::{Ctx, Expr};

/// A 3-vector of expressions (components in the frame the caller states).
pub type V3 = [Expr; 3];
/// A 3x3 matrix of expressions, row-major (`m[row][col]`).
pub type M3 = [[Expr; 3]; 3];

impl Ctx {
    /// A constant vector.
    pub fn v3(&mut self, x: [f64; 3]) -> V3 {
        x.map(|c| self.num(c))
    }

    /// The zero vector.
    pub fn v3_zero(&self) -> V3 {
        [self.zero(); 3]
    }

    /// A constant matrix (row-major).
    pub fn m3(&mut self, m: [[f64; 3]; 3]) -> M3 {
        m.map(|row| row.map(|c| self.num(c)))
    }

    /// The identity matrix.
    pub fn m3_identity(&self) -> M3 {
        let (z, o) = (self.zero(), self.one());
        [[o, z, z], [z, o, z], [z, z, o]]
    }

    /// `a + b`.
    pub fn v_add(&mut self, a: V3, b: V3) -> V3 {
        [0, 1, 2].map(|i| self.add(a[i], b[i]))
    }

    /// `a + b + c`, one three-term sum per component.
    pub fn v_add3(&mut self, a: V3, b: V3, c: V3) -> V3 {
        [0, 1, 2].map(|i| self.sum(&[a[i], b[i], c[i]]))
    }

    /// `a - b`.
    pub fn v_sub(&mut self, a: V3, b: V3) -> V3 {
        [0, 1, 2].map(|i| self.sub(a[i], b[i]))
    }

    /// `-a`.
    pub fn v_neg(&mut self, a: V3) -> V3 {
        a.map(|x| self.neg(x))
    }

    /// `s a` for a scalar expression `s`.
    pub fn v_scale(&mut self, s: Expr, a: V3) -> V3 {
        a.map(|x| self.mul(s, x))
    }

    /// `a · b`.
    pub fn dot(&mut self, a: V3, b: V3) -> Expr {
        let t = [0, 1, 2].map(|i| self.mul(a[i], b[i]));
        self.sum(&t)
    }

    /// `a × b` (right-handed).
    pub fn cross(&mut self, a: V3, b: V3) -> V3 {
        let c = |ctx: &mut Ctx, i: usize, j: usize| {
            let p = ctx.mul(a[i], b[j]);
            let q = ctx.mul(a[j], b[i]);
            ctx.sub(p, q)
        };
        [c(self, 1, 2), c(self, 2, 0), c(self, 0, 1)]
    }

    /// `m x`.
    pub fn mat_vec(&mut self, m: &M3, x: V3) -> V3 {
        [0, 1, 2].map(|i| self.dot(m[i], x))
    }

    /// `m^T x`.
    pub fn mat_t_vec(&mut self, m: &M3, x: V3) -> V3 {
        [0, 1, 2].map(|i| {
            let col = [m[0][i], m[1][i], m[2][i]];
            self.dot(col, x)
        })
    }

    /// `a b`.
    pub fn mat_mul(&mut self, a: &M3, b: &M3) -> M3 {
        [0, 1, 2].map(|i| {
            [0, 1, 2].map(|j| {
                let col = [b[0][j], b[1][j], b[2][j]];
                self.dot(a[i], col)
            })
        })
    }

    /// `m^T`.
    pub fn transpose(&self, m: &M3) -> M3 {
        [0, 1, 2].map(|i| [0, 1, 2].map(|j| m[j][i]))
    }

    /// `R(q)` of a scalar-last unit quaternion `[qx, qy, qz, qs]` (Hamilton):
    /// `R_{parent,child}` of the contract (thesis eq. 3.36 gives `A = R^T`).
    pub fn quat_matrix(&mut self, q: [Expr; 4]) -> M3 {
        let [x, y, z, s] = q;
        let two = self.num(2.0);
        let one = self.one();
        let p = |ctx: &mut Ctx, a: Expr, b: Expr| ctx.product(&[two, a, b]);
        let (xx, yy, zz) = (p(self, x, x), p(self, y, y), p(self, z, z));
        let (xy, xz, yz) = (p(self, x, y), p(self, x, z), p(self, y, z));
        let (xs, ys, zs) = (p(self, x, s), p(self, y, s), p(self, z, s));
        let d = |ctx: &mut Ctx, a: Expr, b: Expr| {
            let ab = ctx.add(a, b);
            ctx.sub(one, ab)
        };
        [
            [d(self, yy, zz), self.sub(xy, zs), self.add(xz, ys)],
            [self.add(xy, zs), d(self, xx, zz), self.sub(yz, xs)],
            [self.sub(xz, ys), self.add(yz, xs), d(self, xx, yy)],
        ]
    }

    /// Rotation by `angle` about the constant unit `axis` (Rodrigues), as
    /// `R_ij = k_i k_j + cos(a) (δ_ij - k_i k_j) + sin(a) [k]x_ij`: linear in
    /// `cos` and `sin` with numeric coefficients, so an axis with zeros gives
    /// exact 0, 1, `c`, `±s` entries (no `1 - (1 - c)`).
    pub fn axis_angle_matrix(&mut self, axis: [f64; 3], angle: Expr) -> M3 {
        let s = self.sin(angle);
        let c = self.cos(angle);
        let k = axis;
        let skew = [[0.0, -k[2], k[1]], [k[2], 0.0, -k[0]], [-k[1], k[0], 0.0]];
        [0, 1, 2].map(|i| {
            [0, 1, 2].map(|j| {
                // Snap residues of a normalised axis (relative 1e-15) to exact 0 or 1.
                let kk = snap_unit(k[i] * k[j]);
                let delta = if i == j { 1.0 } else { 0.0 };
                let a = self.num(kk);
                let cterm = self.scale(snap_unit(delta - kk), c);
                let sterm = self.scale(skew[i][j], s);
                self.sum(&[a, cterm, sterm])
            })
        })
    }
}

/// `x` snapped to exact 0 or ±1 when within 1e-15 of them.
pub fn snap_unit(x: f64) -> f64 {
    if x.abs() < 1e-15 {
        0.0
    } else if (x.abs() - 1.0).abs() < 1e-15 {
        x.signum()
    } else {
        x
    }
}
