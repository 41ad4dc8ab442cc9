//! Joint reactions: the spatial force each parent transmits to its child
//! (constraint plus actuation), from RNEA with the applied loads once the
//! accelerations are known (thesis §2.4: why Newton-Euler).

use super::motion::Motion;
use super::rnea::rnea;
use super::spatial::SV;
use crate::model::Model;
use crate::symbolic::{Ctx, Expr};

/// Per joint `[fx, fy, fz, tx, ty, tz]` at the origin of `F_JO`, in its axes,
/// for contract accelerations `vdot` (`Sym::A`).
pub fn joint_reactions(ctx: &mut Ctx, model: &Model, motion: &Motion, vdot: &[Expr], f_ext: &[SV]) -> Vec<[Expr; 6]> {
    let nu_dot = motion.local_acceleration(ctx, vdot);
    let (_, transmitted) = rnea(ctx, motion, &nu_dot, Some(f_ext));
    motion
        .links
        .iter()
        .map(|link| {
            let f = transmitted[link.joint];
            let out = [f[3], f[4], f[5], f[0], f[1], f[2]];
            let joint = &model.joints[link.joint].name;
            for (e, axis) in out.iter().zip(["fx", "fy", "fz", "tx", "ty", "tz"]) {
                ctx.name(*e, format!("reaction_{joint}_{axis}"));
            }
            out
        })
        .collect()
}
