//! Spatial vector algebra on expressions (Featherstone, *Rigid Body Dynamics
//! Algorithms*, ch. 2): motion and force 6-vectors `[angular; linear]` at a
//! body's mechanical-frame origin in its axes, Plücker transforms and
//! spatial inertias.

use crate::symbolic::{Ctx, Expr, M3, V3};

/// A spatial motion or force vector `[angular; linear]`.
pub type SV = [Expr; 6];
/// A 6x6 spatial matrix, row-major, blocks ordered like [`SV`].
pub type SM = [[Expr; 6]; 6];

/// `(angular, linear)` halves of a spatial vector.
pub fn split(x: SV) -> (V3, V3) {
    ([x[0], x[1], x[2]], [x[3], x[4], x[5]])
}

/// The spatial vector `[a; b]` (angular `a`, linear `b`).
pub fn join(a: V3, b: V3) -> SV {
    [a[0], a[1], a[2], b[0], b[1], b[2]]
}

/// Plücker transform from parent coordinates to child coordinates:
/// `E = R_{p,c}^T`, `r` = child origin in parent coordinates (RBDA eq. 2.24).
#[derive(Clone, Copy)]
pub struct Xform {
    /// `E = R_{p,c}^T`: rotates parent coordinates into child coordinates.
    pub e: M3,
    /// The child origin in parent coordinates (m).
    pub r: V3,
}

impl Ctx {
    /// The zero spatial vector.
    pub fn sv_zero(&self) -> SV {
        [self.zero(); 6]
    }

    /// `a + b`.
    pub fn sv_add(&mut self, a: SV, b: SV) -> SV {
        [0, 1, 2, 3, 4, 5].map(|i| self.add(a[i], b[i]))
    }

    /// `a - b`.
    pub fn sv_sub(&mut self, a: SV, b: SV) -> SV {
        [0, 1, 2, 3, 4, 5].map(|i| self.sub(a[i], b[i]))
    }

    /// `s a` for a scalar expression `s`.
    pub fn sv_scale(&mut self, s: Expr, a: SV) -> SV {
        a.map(|x| self.mul(s, x))
    }

    /// `a · b` over all six components (the power of a force on a motion).
    pub fn sv_dot(&mut self, a: SV, b: SV) -> Expr {
        let t = [0, 1, 2, 3, 4, 5].map(|i| self.mul(a[i], b[i]));
        self.sum(&t)
    }

    /// `X m`: motion vector from parent to child coordinates (RBDA eq. 2.24).
    pub fn x_motion(&mut self, x: &Xform, m: SV) -> SV {
        let (w, v) = split(m);
        let rw = self.cross(x.r, w);
        let v_at = self.v_sub(v, rw);
        let ew = self.mat_vec(&x.e, w);
        let ev = self.mat_vec(&x.e, v_at);
        join(ew, ev)
    }

    /// `X^T f`: force vector from child back to parent coordinates (RBDA eq. 2.25).
    pub fn x_force_back(&mut self, x: &Xform, f: SV) -> SV {
        let (n, fl) = split(f);
        let et_n = self.mat_t_vec(&x.e, n);
        let et_f = self.mat_t_vec(&x.e, fl);
        let moment = self.cross(x.r, et_f);
        let n_p = self.v_add(et_n, moment);
        join(n_p, et_f)
    }

    /// `v x m` (spatial cross product for motion vectors, RBDA eq. 2.31).
    pub fn cross_motion(&mut self, a: SV, m: SV) -> SV {
        let (w, v) = split(a);
        let (mw, mv) = split(m);
        let ang = self.cross(w, mw);
        let l1 = self.cross(w, mv);
        let l2 = self.cross(v, mw);
        let lin = self.v_add(l1, l2);
        join(ang, lin)
    }

    /// `v x* f` (spatial cross product for force vectors, RBDA eq. 2.32).
    pub fn cross_force(&mut self, a: SV, f: SV) -> SV {
        let (w, v) = split(a);
        let (n, fl) = split(f);
        let a1 = self.cross(w, n);
        let a2 = self.cross(v, fl);
        let ang = self.v_add(a1, a2);
        let lin = self.cross(w, fl);
        join(ang, lin)
    }

    /// Spatial inertia at the body origin from mass, CoM `c` and inertia
    /// about the CoM (RBDA eq. 2.63): `[[I_c + m [c]x [c]x^T, m [c]x], [m [c]x^T, m 1]]`.
    pub fn spatial_inertia(&mut self, m: Expr, c: V3, i_c: &M3) -> SM {
        let z = self.zero();
        let mc = self.v_scale(m, c);
        let skew_mc = [[z, self.neg(mc[2]), mc[1]], [mc[2], z, self.neg(mc[0])], [self.neg(mc[1]), mc[0], z]];
        let cc = self.dot(c, c);
        let mut out = [[z; 6]; 6];
        for i in 0..3 {
            for j in 0..3 {
                // m [c]x [c]x^T = m (|c|^2 1 - c c^T)
                let cij = self.mul(c[i], c[j]);
                let diag = if i == j { cc } else { z };
                let d = self.sub(diag, cij);
                let md = self.mul(m, d);
                out[i][j] = self.add(i_c[i][j], md);
                out[i][j + 3] = skew_mc[i][j];
                out[j + 3][i] = skew_mc[i][j];
                out[i + 3][j + 3] = if i == j { m } else { z };
            }
        }
        out
    }

    /// `A x`.
    pub fn sm_vec(&mut self, a: &SM, x: SV) -> SV {
        [0, 1, 2, 3, 4, 5].map(|i| self.sv_dot(a[i], x))
    }

    /// `X^T I X` for a spatial inertia in child coordinates (RBDA eq. 2.66).
    pub fn x_inertia_back(&mut self, x: &Xform, i: &SM) -> SM {
        // Columns of X^T I X = X^T (I (X e_k)); X e_k computed once per k.
        let z = self.zero();
        let o = self.one();
        let mut cols = [[z; 6]; 6];
        for (k, col) in cols.iter_mut().enumerate() {
            let mut e = [z; 6];
            e[k] = o;
            let xe = self.x_motion(x, e);
            let ixe = self.sm_vec(i, xe);
            *col = self.x_force_back(x, ixe);
        }
        [0, 1, 2, 3, 4, 5].map(|r| [0, 1, 2, 3, 4, 5].map(|c| cols[c][r]))
    }

    /// `A + B`.
    pub fn sm_add(&mut self, a: &SM, b: &SM) -> SM {
        [0, 1, 2, 3, 4, 5].map(|r| [0, 1, 2, 3, 4, 5].map(|c| self.add(a[r][c], b[r][c])))
    }

    /// `X m` for a joint transform `X = X_J X_T` (RBDA §4.4: `X_i = X_J(q) X_T`).
    pub fn jx_motion(&mut self, x: &JointXform, m: SV) -> SV {
        let inner = self.x_motion(&x.tree, m);
        self.x_motion(&x.joint, inner)
    }

    /// `X^T f` for a joint transform: child coordinates back to parent coordinates.
    pub fn jx_force_back(&mut self, x: &JointXform, f: SV) -> SV {
        let inner = self.x_force_back(&x.joint, f);
        self.x_force_back(&x.tree, inner)
    }

    /// `X^T I X` of a symmetric spatial matrix by blocks `[[A, B], [B^T, C]]`:
    /// rotate (`E^T A E`, `E^T B E`, `E^T C E`), then shift by `r`:
    /// `B' = B + [r]x C`, `A' = A + [r]x B^T + B' [r]x^T` (which is RBDA
    /// §2.13's `A + [r]x B^T + B [r]x^T - [r]x C [r]x`), `C` unchanged.
    /// Only the upper triangle is computed; the lower one shares its nodes.
    pub fn x_sym_back(&mut self, x: &Xform, i: &SM) -> SM {
        let blk = |r0: usize, c0: usize| [0, 1, 2].map(|r| [0, 1, 2].map(|c| i[r0 + r][c0 + c]));
        let (a, b, c) = (blk(0, 0), blk(0, 3), blk(3, 3));
        let et = self.transpose(&x.e);
        let a1 = self.congruence(&et, &a);
        let c1 = self.congruence(&et, &c);
        let b1 = self.rotate_back(&x.e, &b);
        let rx = self.skew(x.r);
        let rc = self.mat_mul(&rx, &c1);
        let mut b2 = b1;
        for r in 0..3 {
            for col in 0..3 {
                b2[r][col] = self.add(b1[r][col], rc[r][col]);
            }
        }
        let t = self.mat_mul(&rx, &self.transpose(&b1));
        let q = self.mat_mul(&b2, &self.transpose(&rx));
        let mut out = [[self.zero(); 6]; 6];
        for r in 0..3 {
            for col in 0..3 {
                if col >= r {
                    out[r][col] = self.sum(&[a1[r][col], t[r][col], q[r][col]]);
                    out[col][r] = out[r][col];
                    out[r + 3][col + 3] = c1[r][col];
                    out[col + 3][r + 3] = c1[r][col];
                }
                out[r][col + 3] = b2[r][col];
                out[col + 3][r] = out[r][col + 3];
            }
        }
        out
    }

    /// `X^T I X` for a joint transform, symmetric spatial matrix.
    pub fn jx_sym_back(&mut self, x: &JointXform, i: &SM) -> SM {
        let inner = self.x_sym_back(&x.joint, i);
        self.x_sym_back(&x.tree, &inner)
    }

    /// `M^T S M` for symmetric `S`: upper triangle computed, lower shared.
    /// A plane rotation (`PlaneRotation`) takes the cheap path.
    pub fn congruence(&mut self, m_t: &M3, s: &M3) -> M3 {
        let m = self.transpose(m_t);
        if let Some(p) = self.plane_rotation(&m) {
            return self.plane_rotate(&p, s, true);
        }
        let sm = self.mat_mul(s, &m);
        let mut out = [[self.zero(); 3]; 3];
        for r in 0..3 {
            for c in r..3 {
                let col = [sm[0][c], sm[1][c], sm[2][c]];
                out[r][c] = self.dot(m_t[r], col);
                out[c][r] = out[r][c];
            }
        }
        out
    }

    /// `E^T B E` for any 3x3 `B` (the cheap path for a plane rotation `E`).
    pub fn rotate_back(&mut self, e: &M3, b: &M3) -> M3 {
        if let Some(p) = self.plane_rotation(e) {
            return self.plane_rotate(&p, b, false);
        }
        let be = self.mat_mul(b, e);
        let et = self.transpose(e);
        self.mat_mul(&et, &be)
    }

    /// `E` as a rotation in the plane `(i, j)` about frame axis `k`, if it is one:
    /// `E_kk = 1`, `E_ii = E_jj = c`, `E_ij = -E_ji = s`, the rest 0
    /// (a revolute joint about a frame axis, Rodrigues' formula with a unit axis).
    pub(super) fn plane_rotation(&mut self, e: &M3) -> Option<PlaneRotation> {
        let (one, zero) = (self.one(), self.zero());
        let k = (0..3).find(|&k| e[k][k] == one && (0..3).all(|m| m == k || (e[k][m] == zero && e[m][k] == zero)))?;
        let (i, j) = ((k + 1) % 3, (k + 2) % 3);
        let (c, s) = (e[i][i], e[i][j]);
        if e[j][j] != c || self.neg(s) != e[j][i] || self.is_zero(s) {
            return None;
        }
        let cs = self.mul_whole(c, s);
        let ss = self.mul_whole(s, s);
        let s2 = self.scale(2.0, cs);
        let t2 = self.scale(2.0, ss);
        Some(PlaneRotation { i, j, k, c, s, cs, ss, s2: self.whole(s2), t2: self.whole(t2) })
    }

    /// `P^T B P` with `P` the plane rotation: row and column `k` rotate as
    /// vectors; the `(i, j)` block `[[p, q], [r, t]]` is its antisymmetric part
    /// (invariant) plus its symmetric part, which needs only `cs` and `s^2`
    /// (`c^2 + s^2 = 1`): with `e = p - t`, `f = q + r`, `k = e s^2 + f cs`,
    /// `l = e cs - f s^2`: `p' = p - k`, `t' = t + k`, `q' = q + l`, `r' = r + l`.
    fn plane_rotate(&mut self, p: &PlaneRotation, b: &M3, symmetric: bool) -> M3 {
        let (i, j, k) = (p.i, p.j, p.k);
        // The entries stay whole terms: sums shared by several outputs.
        let b = &b.map(|row| row.map(|x| self.whole(x)));
        let mut out = *b;
        let rot = |ctx: &mut Ctx, x: Expr, y: Expr| {
            // P^T [x; y] = [c x - s y; s x + c y]
            let (cx, sy, sx, cy) = (ctx.mul(p.c, x), ctx.mul(p.s, y), ctx.mul(p.s, x), ctx.mul(p.c, y));
            (ctx.sub(cx, sy), ctx.add(sx, cy))
        };
        (out[i][k], out[j][k]) = rot(self, b[i][k], b[j][k]);
        (out[k][i], out[k][j]) = if symmetric { (out[i][k], out[j][k]) } else { rot(self, b[k][i], b[k][j]) };
        let e = self.sub(b[i][i], b[j][j]);
        // symmetric: f = 2 q, so f cs = q (2 cs) and f s^2 = q (2 s^2);
        // a constant q takes the 2 itself (one multiplication, not two)
        let (fcs, fss) = if let (true, Some(q)) = (symmetric, self.as_num(b[i][j])) {
            let q2 = self.num(2.0 * q);
            (self.mul(q2, p.cs), self.mul(q2, p.ss))
        } else if symmetric {
            (self.mul(b[i][j], p.s2), self.mul(b[i][j], p.t2))
        } else {
            let f = self.add(b[i][j], b[j][i]);
            (self.mul(f, p.cs), self.mul(f, p.ss))
        };
        let ess = self.mul(e, p.ss);
        let kk = self.add(ess, fcs);
        let kk = self.whole(kk);
        let ecs = self.mul(e, p.cs);
        let l = self.sub(ecs, fss);
        let l = self.whole(l);
        out[i][i] = self.sub(b[i][i], kk);
        out[j][j] = self.add(b[j][j], kk);
        out[i][j] = self.add(b[i][j], l);
        out[j][i] = if symmetric { out[i][j] } else { self.add(b[j][i], l) };
        out
    }

    /// `[a]x`, the cross-product matrix.
    pub fn skew(&mut self, a: V3) -> M3 {
        let z = self.zero();
        let n = a.map(|x| self.neg(x));
        [[z, n[2], a[1]], [a[2], z, n[0]], [n[1], a[0], z]]
    }

    /// `X^T I X` for a rigid-body inertia (RBDA eq. 2.66 in `(m, h, I)` form):
    /// `h' = E^T h`, `I' = E^T I E`, then `h = h' + m r` and
    /// `I = I' + 2 (h'.r) 1 - (r h'^T + h' r^T) + m (|r|^2 1 - r r^T)`.
    pub fn rbi_back(&mut self, x: &Xform, b: &Rbi) -> Rbi {
        let et = self.transpose(&x.e);
        let h1 = self.mat_vec(&et, b.h);
        let i1 = self.congruence(&et, &b.i);
        let r = x.r;
        let mr = self.v_scale(b.m, r);
        let h = self.v_add(h1, mr);
        let hr = self.dot(h1, r);
        let hr2 = self.scale(2.0, hr);
        let rr = self.dot(r, r);
        let mrr = self.mul(b.m, rr);
        let mut i = [[self.zero(); 3]; 3];
        for row in 0..3 {
            for col in row..3 {
                let outer = self.mul(r[row], h1[col]);
                let outer_t = self.mul(h1[row], r[col]);
                let rrt = self.mul(r[row], r[col]);
                let m_rrt = self.mul(b.m, rrt);
                let mut terms = vec![i1[row][col], self.neg(outer), self.neg(outer_t), self.neg(m_rrt)];
                if row == col {
                    terms.push(hr2);
                    terms.push(mrr);
                }
                i[row][col] = self.sum(&terms);
                i[col][row] = i[row][col];
            }
        }
        Rbi { m: b.m, h, i }
    }

    /// Rigid-body inertia through a joint transform.
    pub fn jx_rbi_back(&mut self, x: &JointXform, b: &Rbi) -> Rbi {
        let inner = self.rbi_back(&x.joint, b);
        self.rbi_back(&x.tree, &inner)
    }

    /// `v x* I - I v x`: the rate of change of the inertia `b` of a body
    /// moving with velocity `v = [w; u]` (RBDA §2.15), again of rigid-body
    /// form: `m' = 0`, `h' = w x h + m u`,
    /// `I' = [w]x I + ([w]x I)^T + 2 (h.u) 1 - u h^T - h u^T`.
    pub fn rbi_rate(&mut self, b: &Rbi, v: SV) -> Rbi {
        let (w, u) = split(v);
        let wh = self.cross(w, b.h);
        let mu = self.v_scale(b.m, u);
        let h = self.v_add(wh, mu);
        let wx = self.skew(w);
        let wi = self.mat_mul(&wx, &b.i);
        let hu = self.dot(b.h, u);
        let hu2 = self.scale(2.0, hu);
        let mut i = [[self.zero(); 3]; 3];
        for row in 0..3 {
            for col in row..3 {
                let uh = self.mul(u[row], b.h[col]);
                let hu_t = self.mul(b.h[row], u[col]);
                let mut terms = vec![wi[row][col], wi[col][row], self.neg(uh), self.neg(hu_t)];
                if row == col {
                    terms.push(hu2);
                }
                i[row][col] = self.sum(&terms);
                i[col][row] = i[row][col];
            }
        }
        Rbi { m: self.zero(), h, i }
    }

    /// `a + b` of two inertias at the same origin, in the same axes.
    pub fn rbi_add(&mut self, a: &Rbi, b: &Rbi) -> Rbi {
        let i = [0, 1, 2].map(|r| [0, 1, 2].map(|c| self.add(a.i[r][c], b.i[r][c])));
        Rbi { m: self.add(a.m, b.m), h: self.v_add(a.h, b.h), i }
    }

    /// `I [w; v] = [I w + h x v; m v - h x w]` (RBDA eq. 2.63 with `h = m c`).
    pub fn rbi_mul(&mut self, b: &Rbi, x: SV) -> SV {
        let (w, v) = split(x);
        let iw = self.mat_vec(&b.i, w);
        let hv = self.cross(b.h, v);
        let ang = self.v_add(iw, hv);
        let mv = self.v_scale(b.m, v);
        let hw = self.cross(b.h, w);
        let lin = self.v_sub(mv, hw);
        join(ang, lin)
    }

    /// `v x* I v`, the velocity-product force of a rigid body (RBDA table 5.1),
    /// by the Jacobi identity as `[w x I w + h x (w x u); m (w x u) + w x (w x h)]`
    /// with `v = [w; u]`: for a full inertia 42 mul and 27 add against 42 and
    /// 30 for `cross_force(v, rbi_mul(b, v))`, and far fewer where `h` is
    /// sparse or `I` diagonal (`w x I w` of equal moments cancels; 32 ops
    /// instead of 48 for a link with its centre of mass on an axis).
    ///
    /// With at most one non-zero component of `w` (a body turning about one
    /// axis, or not at all) the direct form is kept: most cross products
    /// vanish in both, and the Jacobi form's whole products would keep its
    /// terms from merging with those of `I a` (gantry_telescope: 13 more ops).
    pub fn rbi_gyroscopic(&mut self, b: &Rbi, v: SV) -> SV {
        let (w, u) = split(v);
        if w.iter().filter(|&&x| !self.is_zero(x)).count() <= 1 {
            let iv = self.rbi_mul(b, v);
            return self.cross_force(v, iv);
        }
        let wu = self.cross(w, u);
        let wu = wu.map(|x| self.whole(x));
        let iw = self.mat_vec(&b.i, w);
        let w_iw = self.cross(w, iw);
        let h_wu = self.cross(b.h, wu);
        let ang = self.v_add(w_iw, h_wu);
        let m_wu = self.v_scale(b.m, wu);
        let wh = self.cross(w, b.h);
        let wh = wh.map(|x| self.whole(x));
        let w_wh = self.cross(w, wh);
        let lin = self.v_add(m_wu, w_wh);
        join(ang, lin)
    }

    /// The 6x6 matrix `[[I, [h]x], [[h]x^T, m 1]]` (symmetric, shared nodes).
    pub fn rbi_matrix(&mut self, b: &Rbi) -> SM {
        let hx = self.skew(b.h);
        let z = self.zero();
        let mut out = [[z; 6]; 6];
        for r in 0..3 {
            for c in 0..3 {
                out[r][c] = b.i[r][c];
                out[r][c + 3] = hx[r][c];
                out[c + 3][r] = hx[r][c];
            }
            out[r + 3][r + 3] = b.m;
        }
        out
    }
}

/// A joint's Plücker transform from its parent's frame to its child's
/// `F_JO`, in two stages: the constant `X_T` to `F_JI`, then the joint's
/// motion `X_J(q)` (RBDA §4.4: `X = X_J X_T`); constants fold in `X_T`.
#[derive(Clone, Copy)]
pub struct JointXform {
    /// `X_T`: the constant transform from the parent's frame to `F_JI`.
    pub tree: Xform,
    /// `X_J(q)`: the joint's motion from `F_JI` to `F_JO`.
    pub joint: Xform,
}

/// A rotation in the plane `(i, j)` about frame axis `k` by the angle with
/// cosine `c` and sine `s` (see [`Ctx::congruence`]), with the products
/// `cs`, `s^2`, `2 cs`, `2 s^2` shared by every block it rotates.
pub(super) struct PlaneRotation {
    pub(super) i: usize,
    pub(super) j: usize,
    pub(super) k: usize,
    pub(super) c: Expr,
    pub(super) s: Expr,
    cs: Expr,
    ss: Expr,
    s2: Expr,
    t2: Expr,
}

/// A rigid-body spatial inertia at a frame's origin: mass, first moment
/// `h = m c` and the rotational inertia `I` about the origin (symmetric).
#[derive(Clone, Copy)]
pub struct Rbi {
    /// Mass (kg).
    pub m: Expr,
    /// First moment `m c` (kg m), `c` the centre of mass from the origin.
    pub h: V3,
    /// Rotational inertia about the origin (kg m²).
    pub i: M3,
}
